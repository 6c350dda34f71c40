#include "hierface/core/json_lines.hpp"

namespace hf {

namespace {

// RFC 6901 escaping of one reference token.
std::string escapeToken(const std::string& key)
{
    std::string out;
    for (char c : key) {
        if (c == '~')
            out += "~0";
        else if (c == '/')
            out += "~1";
        else
            out += c;
    }
    return out;
}

}  // namespace

int lineOfOffset(const std::string& text, size_t pos)
{
    int line = 1;
    for (size_t i = 0; i < pos && i < text.size(); ++i)
        if (text[i] == '\n') ++line;
    return line;
}

JsonLines::JsonLines(const std::string& text) : s_(text)
{
    if (s_.compare(0, 3, "\xEF\xBB\xBF") == 0) i_ = 3;  // UTF-8 BOM, which nlohmann skips too
    skipSpace();
    if (i_ < s_.size()) value("", 0);
}

int JsonLines::line(const std::string& pointer) const
{
    const auto it = lines_.find(pointer);
    return it == lines_.end() ? 0 : it->second;
}

void JsonLines::skipSpace()
{
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) {
        if (s_[i_] == '\n') ++line_;
        ++i_;
    }
}

// Reads a string token starting at '"'. Only the escapes that can change
// a key's meaning are decoded; \u escapes are kept verbatim, so keys using
// them simply get no line (they are never field names we look up).
std::string JsonLines::readString()
{
    std::string out;
    ++i_;  // opening quote
    while (i_ < s_.size() && s_[i_] != '"') {
        if (s_[i_] == '\\' && i_ + 1 < s_.size()) {
            const char e = s_[i_ + 1];
            switch (e) {
            case 'n': out += '\n'; break;
            case 't': out += '\t'; break;
            case 'r': out += '\r'; break;
            case 'b': out += '\b'; break;
            case 'f': out += '\f'; break;
            case 'u': out += "\\u"; break;
            default: out += e; break;
            }
            i_ += 2;
        } else {
            out += s_[i_++];
        }
    }
    ++i_;  // closing quote
    return out;
}

void JsonLines::value(const std::string& pointer, int depth)
{
    if (depth > 256) {
        // Too deep to be a keyframe file: stop mapping (the caller falls back to paths).
        i_ = s_.size();
        return;
    }
    lines_[pointer] = line_;
    if (i_ >= s_.size()) return;
    const char c = s_[i_];
    if (c == '{') {
        ++i_;
        skipSpace();
        if (i_ < s_.size() && s_[i_] == '}') {
            ++i_;
            return;
        }
        while (i_ < s_.size()) {
            skipSpace();
            const std::string key = readString();
            skipSpace();
            ++i_;  // ':'
            skipSpace();
            value(pointer + "/" + escapeToken(key), depth + 1);
            skipSpace();
            if (i_ < s_.size() && s_[i_] == ',') {
                ++i_;
                continue;
            }
            ++i_;  // '}'
            return;
        }
    } else if (c == '[') {
        ++i_;
        skipSpace();
        if (i_ < s_.size() && s_[i_] == ']') {
            ++i_;
            return;
        }
        for (int index = 0; i_ < s_.size(); ++index) {
            skipSpace();
            value(pointer + "/" + std::to_string(index), depth + 1);
            skipSpace();
            if (i_ < s_.size() && s_[i_] == ',') {
                ++i_;
                continue;
            }
            ++i_;  // ']'
            return;
        }
    } else if (c == '"') {
        readString();
    } else {
        // number, true, false, null: up to the next delimiter
        while (i_ < s_.size() && s_[i_] != ',' && s_[i_] != '}' && s_[i_] != ']' && s_[i_] != ' ' &&
               s_[i_] != '\n' && s_[i_] != '\t' && s_[i_] != '\r')
            ++i_;
    }
}

}  // namespace hf
