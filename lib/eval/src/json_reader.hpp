// Typed field access to a parsed JSON document whose every error names the
// file and the line of the offending value (hierface/core/json_lines.hpp), shared by the
// McGurk manifest and results readers.
//
// Internal to lib/eval (not installed). Thread safety: none needed (a
// reader is used by one parse).
#pragma once

#include "hierface/core/error.hpp"
#include "hierface/core/json_lines.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace hf::eval::detail {

class JsonReader {
public:
    // Parses `text`; invalid JSON throws hf::FormatError "<name>:<line>: not
    // valid JSON (...)" with the line of the parser's byte position.
    JsonReader(const std::string& text, std::string name);

    const nlohmann::json& root() const { return root_; }

    // "<name>:<line of pointer>: <message>"
    FormatError error(const std::string& pointer, const std::string& message) const;

    // The object at `pointer` (throws unless it is one).
    const nlohmann::json& object(const std::string& pointer) const;
    // The array at `pointer`; an absent optional array is empty.
    const nlohmann::json& array(const std::string& pointer, bool required) const;
    // A string field of the object at `pointer`; `fallback` when absent and
    // not required. Null counts as absent.
    std::string string(const std::string& pointer, const char* key, bool required, const std::string& fallback = {}) const;
    // An integer field in min..max.
    int integer(const std::string& pointer, const char* key, bool required, int fallback, int min, int max) const;
    bool boolean(const std::string& pointer, const char* key, bool required, bool fallback) const;
    // True when the field is present and not null.
    bool has(const std::string& pointer, const char* key) const;
    // The line of `pointer`'s value (or its nearest ancestor's).
    int line(const std::string& pointer) const;

private:
    const nlohmann::json* at(const std::string& pointer, const char* key) const;

    std::string name_;
    nlohmann::json root_;
    ::hf::JsonLines lines_;
};

}  // namespace hf::eval::detail
