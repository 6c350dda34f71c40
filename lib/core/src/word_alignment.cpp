#include "hierface/core/word_alignment.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"

#include <sstream>

namespace hf {

std::vector<WordSegment> parseWordAlignment(const std::string& text, const std::string& name)
{
    std::vector<WordSegment> out;
    std::istringstream in(text);
    std::string line;
    for (int no = 1; std::getline(in, line); ++no) {
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        std::istringstream fields(line);
        long long a = 0, b = 0;
        std::string word, extra;
        const auto bad = [&](const std::string& why) {
            return FormatError(name + ":" + std::to_string(no) + ": " + why);
        };
        if (!(fields >> a >> b >> word) || (fields >> extra))
            throw bad("expected \"start end word\" with integer times in 1/25000 s.");
        if (b <= a) throw bad("the segment ends (" + std::to_string(b) + ") before it starts (" + std::to_string(a) + ").");
        const double start = a / kAlignTicksPerSecond, end = b / kAlignTicksPerSecond;
        if (!out.empty() && start < out.back().end - 1e-9)
            throw bad("the segment starts before the previous one ends (segments must be in time order).");
        out.push_back({start, end, word});
    }
    return out;
}

std::vector<WordSegment> readWordAlignment(const std::string& path)
{
    return parseWordAlignment(readTextFile(path), path);
}

}  // namespace hf
