// Line numbers of the values in a JSON text, keyed by JSON pointer
// ("/tracks/0/keys/3"), so that validation errors found after parsing can
// name FILE:LINE (nlohmann::json 3.11 keeps no positions in its values):
// keyframe files (lib/animation) and the McGurk files (lib/eval).
//
// Thread safety: immutable after construction; reentrant.
#pragma once

#include <string>
#include <unordered_map>

namespace hf {

class JsonLines {
public:
    // Requires `text` to be valid JSON (parse it with nlohmann first);
    // values nested deeper than 256 levels are not mapped.
    explicit JsonLines(const std::string& text);
    // 1-based line where the value at `pointer` starts; 0 when unknown.
    int line(const std::string& pointer) const;

private:
    void skipSpace();
    std::string readString();
    void value(const std::string& pointer, int depth);

    const std::string& s_;
    size_t i_ = 0;
    int line_ = 1;
    std::unordered_map<std::string, int> lines_;
};

// Line (1-based) of byte offset `pos` in `text`.
int lineOfOffset(const std::string& text, size_t pos);

}  // namespace hf
