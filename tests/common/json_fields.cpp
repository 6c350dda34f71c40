#include "json_fields.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hf::test {

nlohmann::json firstJsonLine(const std::string& text)
{
    const std::string line = text.substr(0, text.find('\n'));
    try {
        return nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception& e) {
        ADD_FAILURE() << "not a JSON line (" << e.what() << "): " << line;
        return nullptr;
    }
}

double jsonField(const std::string& text, const std::string& name)
{
    const nlohmann::json j = firstJsonLine(text);
    if (!j.is_object()) return std::nan("");
    const auto it = j.find(name);
    return it != j.end() && it->is_number() ? it->get<double>() : std::nan("");
}

}  // namespace hf::test
