// Small text helpers shared by the command line, the stream caps and the
// model files.
//
// Thread safety: pure functions.
#pragma once

#include <string>
#include <vector>

namespace hf {

enum class EmptyFields {
    Keep,  // every field, so n commas give n + 1 fields ("" is one empty field)
    Skip,  // fields that are empty are dropped ("" and ",," give none)
};

// The fields of `text` between commas, in order, without trimming blanks.
std::vector<std::string> splitCommas(const std::string& text, EmptyFields empty = EmptyFields::Keep);

// A number in its shortest printf "%g" form (6 significant digits), for
// messages and generated option text.
std::string shortNumber(double v);

}  // namespace hf
