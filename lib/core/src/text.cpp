#include "hierface/core/text.hpp"

#include <cstdio>

namespace hf {

std::vector<std::string> splitCommas(const std::string& text, EmptyFields empty)
{
    std::vector<std::string> out;
    std::size_t from = 0;
    while (true) {
        const std::size_t comma = text.find(',', from);
        const std::size_t end = comma == std::string::npos ? text.size() : comma;
        if (end > from || empty == EmptyFields::Keep) out.push_back(text.substr(from, end - from));
        if (comma == std::string::npos) return out;
        from = comma + 1;
    }
}

std::string shortNumber(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

}  // namespace hf
