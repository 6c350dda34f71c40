// Line numbers for JSON values, so that errors in a file nlohmann::json has
// parsed (which keeps no positions) can name the line a person would edit.
//
// Internal to lib/eval (not installed). Thread safety: a JsonLines is
// immutable after construction.
#pragma once

#include <cstddef>
#include <map>
#include <string>

namespace hf::eval::detail {

// The 1-based line of byte `offset` of `text` (offsets past the end give the
// last line).
int lineOfOffset(const std::string& text, std::size_t offset);

// The line of every value in a JSON text, keyed by its JSON pointer
// ("" = the root, "/trials/3/answer"; object keys as written between their
// quotes, escapes not decoded). Requires syntactically valid JSON (parse it
// first); on anything else it stops and knows the values seen so far.
class JsonLines {
public:
    explicit JsonLines(const std::string& text);
    // The line of `pointer`'s value; the line of its nearest known ancestor
    // when the value is absent (a missing field is reported at its object);
    // 1 when nothing is known.
    int line(const std::string& pointer) const;

private:
    std::map<std::string, int> lines_;
};

}  // namespace hf::eval::detail
