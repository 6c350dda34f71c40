#include "json_reader.hpp"


namespace hf::eval::detail {

namespace {

nlohmann::json parseOrThrow(const std::string& text, const std::string& name)
{
    try {
        return nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        // e.byte counts from 1 and points at (or just past) the offending
        // character; nlohmann's own message keeps the detail after its prefix.
        const std::size_t at = e.byte > 0 ? e.byte - 1 : 0;
        std::string detail = e.what();
        if (const auto colon = detail.find(": "); colon != std::string::npos) detail = detail.substr(colon + 2);
        throw FormatError(name + ":" + std::to_string(::hf::lineOfOffset(text, at)) + ": not valid JSON (" + detail + ").");
    }
}

std::string typeName(const nlohmann::json& v)
{
    return v.type_name();
}

}  // namespace

JsonReader::JsonReader(const std::string& text, std::string name)
    : name_(std::move(name)), root_(parseOrThrow(text, name_)), lines_(text)
{
}

int JsonReader::line(const std::string& pointer) const
{
    // A missing field is reported at the nearest value that exists: its object.
    for (std::string p = pointer;; p = p.substr(0, p.rfind('/'))) {
        if (const int l = lines_.line(p); l > 0) return l;
        if (p.empty()) return 1;
    }
}

FormatError JsonReader::error(const std::string& pointer, const std::string& message) const
{
    return FormatError(name_ + ":" + std::to_string(line(pointer)) + ": " + message);
}

const nlohmann::json& JsonReader::object(const std::string& pointer) const
{
    const nlohmann::json& v = root_.at(nlohmann::json::json_pointer(pointer));
    if (!v.is_object()) throw error(pointer, "expected an object, found " + typeName(v) + ".");
    return v;
}

const nlohmann::json* JsonReader::at(const std::string& pointer, const char* key) const
{
    const nlohmann::json& obj = object(pointer);
    const auto it = obj.find(key);
    if (it == obj.end() || it->is_null()) return nullptr;
    return &*it;
}

bool JsonReader::has(const std::string& pointer, const char* key) const
{
    return at(pointer, key) != nullptr;
}

const nlohmann::json& JsonReader::array(const std::string& pointer, bool required) const
{
    static const nlohmann::json empty = nlohmann::json::array();
    const auto slash = pointer.rfind('/');
    const std::string parent = pointer.substr(0, slash);
    const std::string key = pointer.substr(slash + 1);
    const nlohmann::json* v = at(parent, key.c_str());
    if (!v) {
        if (required) throw error(parent, "missing \"" + key + "\" (an array).");
        return empty;
    }
    if (!v->is_array()) throw error(pointer, "\"" + key + "\" must be an array, found " + typeName(*v) + ".");
    return *v;
}

std::string JsonReader::string(const std::string& pointer, const char* key, bool required, const std::string& fallback) const
{
    const nlohmann::json* v = at(pointer, key);
    if (!v) {
        if (required) throw error(pointer, std::string("missing \"") + key + "\" (a string).");
        return fallback;
    }
    if (!v->is_string()) throw error(pointer + "/" + key, std::string("\"") + key + "\" must be a string, found " + typeName(*v) + ".");
    return v->get<std::string>();
}

int JsonReader::integer(const std::string& pointer, const char* key, bool required, int fallback, int min, int max) const
{
    const nlohmann::json* v = at(pointer, key);
    if (!v) {
        if (required) throw error(pointer, std::string("missing \"") + key + "\" (a whole number).");
        return fallback;
    }
    const std::string where = pointer + "/" + key;
    const auto range = std::to_string(min) + ".." + std::to_string(max);
    if (v->is_number_integer()) {
        const auto n = v->get<long long>();
        if (n >= min && n <= max) return int(n);
    } else if (v->is_number_float()) {
        const double d = v->get<double>();
        if (d >= min && d <= max && d == double((long long)d)) return int(d);
    }
    throw error(where, std::string("\"") + key + "\" must be a whole number in " + range + ", found " + v->dump() + ".");
}

bool JsonReader::boolean(const std::string& pointer, const char* key, bool required, bool fallback) const
{
    const nlohmann::json* v = at(pointer, key);
    if (!v) {
        if (required) throw error(pointer, std::string("missing \"") + key + "\" (true or false).");
        return fallback;
    }
    if (!v->is_boolean()) throw error(pointer + "/" + key, std::string("\"") + key + "\" must be true or false, found " + v->dump() + ".");
    return v->get<bool>();
}

}  // namespace hf::eval::detail
