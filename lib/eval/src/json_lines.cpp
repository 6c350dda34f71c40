#include "json_lines.hpp"

#include <algorithm>

namespace hf::eval::detail {

int lineOfOffset(const std::string& text, std::size_t offset)
{
    offset = std::min(offset, text.size());
    return 1 + int(std::count(text.begin(), text.begin() + std::ptrdiff_t(offset), '\n'));
}

namespace {

// A recursive walk over valid JSON recording where each value starts. It
// does not validate: on unexpected input it stops (returns false).
class Walker {
public:
    Walker(const std::string& text, std::map<std::string, int>& lines) : text_(text), lines_(lines) {}

    bool value(const std::string& pointer, int depth)
    {
        skipBlanks();
        if (pos_ >= text_.size() || depth > 512) return false;
        lines_[pointer] = line_;
        const char c = text_[pos_];
        if (c == '{') return object(pointer, depth);
        if (c == '[') return array(pointer, depth);
        if (c == '"') return string(nullptr);
        // number, true, false, null: up to the next delimiter
        while (pos_ < text_.size() && std::string(",]} \t\r\n").find(text_[pos_]) == std::string::npos) ++pos_;
        return true;
    }

private:
    void skipBlanks()
    {
        while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\r' || text_[pos_] == '\n')) {
            if (text_[pos_] == '\n') ++line_;
            ++pos_;
        }
    }

    bool expect(char c)
    {
        skipBlanks();
        if (pos_ >= text_.size() || text_[pos_] != c) return false;
        ++pos_;
        return true;
    }

    bool string(std::string* out)
    {
        ++pos_;  // opening quote
        while (pos_ < text_.size() && text_[pos_] != '"') {
            if (text_[pos_] == '\\' && pos_ + 1 < text_.size()) {
                if (out) out->append(text_, pos_, 2);
                pos_ += 2;
                continue;
            }
            if (out) out->push_back(text_[pos_]);
            ++pos_;
        }
        if (pos_ >= text_.size()) return false;
        ++pos_;  // closing quote
        return true;
    }

    bool object(const std::string& pointer, int depth)
    {
        ++pos_;
        skipBlanks();
        if (pos_ < text_.size() && text_[pos_] == '}') return ++pos_, true;
        for (;;) {
            skipBlanks();
            if (pos_ >= text_.size() || text_[pos_] != '"') return false;
            std::string key;
            if (!string(&key) || !expect(':') || !value(pointer + "/" + key, depth + 1)) return false;
            skipBlanks();
            if (pos_ < text_.size() && text_[pos_] == ',') {
                ++pos_;
                continue;
            }
            return expect('}');
        }
    }

    bool array(const std::string& pointer, int depth)
    {
        ++pos_;
        skipBlanks();
        if (pos_ < text_.size() && text_[pos_] == ']') return ++pos_, true;
        for (int index = 0;; ++index) {
            if (!value(pointer + "/" + std::to_string(index), depth + 1)) return false;
            skipBlanks();
            if (pos_ < text_.size() && text_[pos_] == ',') {
                ++pos_;
                continue;
            }
            return expect(']');
        }
    }

    const std::string& text_;
    std::map<std::string, int>& lines_;
    std::size_t pos_ = 0;
    int line_ = 1;
};

}  // namespace

JsonLines::JsonLines(const std::string& text)
{
    Walker(text, lines_).value("", 0);
}

int JsonLines::line(const std::string& pointer) const
{
    for (std::string p = pointer;; p = p.rfind('/') == std::string::npos ? std::string() : p.substr(0, p.rfind('/'))) {
        const auto it = lines_.find(p);
        if (it != lines_.end()) return it->second;
        if (p.empty()) return 1;
    }
}

}  // namespace hf::eval::detail
