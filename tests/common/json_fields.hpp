// Reading the JSON lines the tools print (judge, resynth --psnr) in tests,
// with nlohmann::json rather than regexes.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace hf::test {

// The first line of `text` as a JSON value; a test failure naming the line
// and a null value when it does not parse.
nlohmann::json firstJsonLine(const std::string& text);

// The number `name` of the object on the first line of `text`; NaN when the
// field is null, absent or not a number (or the line is not JSON).
double jsonField(const std::string& text, const std::string& name);

}  // namespace hf::test
