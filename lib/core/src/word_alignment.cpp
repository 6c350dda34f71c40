#include "hierface/core/word_alignment.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"

#include <cmath>
#include <sstream>

namespace hf {

std::vector<AlignedWord> readWordAlignment(const std::string& path)
{
    std::istringstream in(readTextFile(path));
    std::vector<AlignedWord> out;
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        std::istringstream fields(line);
        long start = 0, end = 0;
        AlignedWord w;
        if (!(fields >> start >> end >> w.word) || end < start || start < 0)
            throw FormatError(path + ":" + std::to_string(n) + ": expected \"start end word\" with 0 <= start <= end.");
        w.start = double(start) / kGridAlignUnitsPerSecond;
        w.end = double(end) / kGridAlignUnitsPerSecond;
        out.push_back(std::move(w));
    }
    return out;
}

std::vector<int> framesOfWord(const std::vector<AlignedWord>& words, const std::string& word, double fps, int frames,
                              int margin)
{
    std::vector<int> out;
    for (const auto& w : words) {
        if (w.word != word) continue;
        // Frames whose start time lies in [start, end), then `margin` in.
        const int first = static_cast<int>(std::ceil(w.start * fps - 1e-9)) + margin;
        const int last = static_cast<int>(std::ceil(w.end * fps - 1e-9)) - 1 - margin;
        for (int k = std::max(first, 0); k <= std::min(last, frames - 1); ++k) out.push_back(k);
    }
    return out;
}

}  // namespace hf
