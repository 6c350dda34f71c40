#include "cli.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace hf::cli {

namespace {

// "-o FILE", "--cmn MODE", "MODEL": how the usage names an option.
std::string shownName(const CLI::Option& o)
{
    if (o.get_positional()) return o.get_name();
    const std::string name = o.get_snames().empty() ? "--" + o.get_lnames().front() : "-" + o.get_snames().front();
    return o.get_type_size_max() == 0 ? name : name + " " + o.get_type_name();
}

// A number as a person writes it: 0.98, 50, 1e-05.
std::string number(double x)
{
    std::ostringstream s;
    s << x;
    return s.str();
}

// CLI11's message of a parse error as one sentence naming the option.
std::string sentence(const CLI::ParseError& e, const CLI::App& app)
{
    std::string what = e.what();
    const auto option = [&](const std::string& name) { return app.get_option_no_throw(name); };
    if (dynamic_cast<const CLI::RequiredError*>(&e)) {
        const std::string name = what.substr(0, what.find(" is required"));
        if (const CLI::Option* o = option(name)) return shownName(*o) + " is required";
        return what;
    }
    if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {
        const std::string name = what.substr(0, what.find(':'));
        if (const CLI::Option* o = option(name)) {
            if (o->get_positional()) return "missing argument " + o->get_name();
            return o->get_type_size_max() == 0 ? name + " takes no value" : name + " needs a value (" + o->get_type_name() + ")";
        }
        return what;
    }
    if (dynamic_cast<const CLI::ValidationError*>(&e)) {  // "NAME: MESSAGE" of our checks
        const auto colon = what.find(": ");
        if (colon == std::string::npos) return what;
        std::string message = what.substr(colon + 2);
        if (message.compare(0, 1, kLibMessage) != 0) return what.substr(0, colon) + " " + message;
        message.erase(0, 1);  // the lib's sentence: "--cmn: unknown CMN mode 'x' (...)"
        if (!message.empty()) message[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(message[0])));
        if (!message.empty() && message.back() == '.') message.pop_back();
        return what.substr(0, colon) + ": " + message;
    }
    if (dynamic_cast<const CLI::ConversionError*>(&e)) {
        const std::string prefix = "Could not convert: ";
        if (what.compare(0, prefix.size(), prefix) == 0) {
            const std::string rest = what.substr(prefix.size());
            const auto eq = rest.find(" = ");
            if (eq != std::string::npos) return rest.substr(0, eq) + " cannot take '" + rest.substr(eq + 3) + "'";
        }
        return what;
    }
    return what;
}

}  // namespace

Parser::Parser(std::string command, std::string usage, std::string description)
    : app(description, "hierface " + command), command_(std::move(command)), usage_(std::move(usage)),
      description_(std::move(description))
{
    app.allow_extras();  // checked after parsing, to name them in one sentence
    app.set_help_flag("-h,--help", "print this help and exit");
    app.option_defaults()->always_capture_default()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
}

bool Parser::parse(int argc, char** argv)
{
    std::vector<std::string> args(argv, argv + argc);
    std::reverse(args.begin(), args.end());  // CLI11 takes them last first
    try {
        app.parse(args);
    } catch (const CLI::CallForHelp&) {
        std::fputs(help().c_str(), stdout);
        return false;
    } catch (const CLI::ParseError& e) {
        throw UsageError(sentence(e, app));
    }
    const std::vector<std::string> extra = app.remaining();
    for (const auto& a : extra)
        if (a.size() > 1 && a[0] == '-') throw UsageError("unknown option " + a.substr(0, a.find('=')));
    if (!extra.empty()) throw UsageError("too many arguments ('" + extra.front() + "')");
    return true;
}

std::string Parser::help() const
{
    std::ostringstream s;
    s << "usage: hierface " << command_ << ' ' << usage_ << "\n\n" << description_ << "\n";
    const auto options = app.get_options([](const CLI::Option* o) { return !o->get_positional(); });
    if (options.size() > 1) s << "\noptions:\n";
    for (const CLI::Option* o : options) {
        if (o == app.get_help_ptr()) continue;
        std::string left = "  " + (o->get_snames().empty() ? "" : "-" + o->get_snames().front() + ", ") + "--" +
                           o->get_lnames().front() + (o->get_type_size_max() == 0 ? "" : " " + o->get_type_name());
        if (left.size() < 28) left.resize(28, ' ');
        else left += "\n" + std::string(28, ' ');
        s << left << o->get_description();
        if (o->get_type_size_max() != 0 && !o->get_default_str().empty())
            s << " (default " << o->get_default_str() << ")";
        s << '\n';
    }
    return s.str();
}

CLI::Validator numberCheck(const char* wanted)
{
    const bool whole = std::string(wanted) == "a whole number";
    return CLI::Validator(
        [wanted, whole](std::string& v) {
            char* end = nullptr;
            if (whole) (void)std::strtoll(v.c_str(), &end, 10);
            else (void)std::strtod(v.c_str(), &end);
            if (v.empty() || *end != '\0') return std::string("needs ") + wanted + ", not '" + v + "'";
            return std::string();
        },
        "");
}

std::string roundTrip(double x)
{
    char text[32];
    for (int digits = 6; digits <= 17; ++digits) {
        std::snprintf(text, sizeof text, "%.*g", digits, x);
        if (std::strtod(text, nullptr) == x) break;
    }
    return text;
}

CLI::Option* flag(CLI::App& app, const std::string& names, bool& value, const std::string& help)
{
    return app.add_flag(names, value, help);
}

CLI::Validator between(double lo, double hi)
{
    return CLI::Validator(
        [lo, hi](std::string& v) {
            const double x = std::strtod(v.c_str(), nullptr);
            if (x >= lo && x <= hi) return std::string();
            return "must be between " + number(lo) + " and " + number(hi) + ", not " + v;
        },
        "");
}

CLI::Validator atLeast(double lo)
{
    return CLI::Validator(
        [lo](std::string& v) {
            const double x = std::strtod(v.c_str(), nullptr);
            if (x >= lo) return std::string();
            return "must be at least " + number(lo) + ", not " + v;
        },
        "");
}

CLI::Validator fraction()
{
    return CLI::Validator(
        [](std::string& v) {
            const double x = std::strtod(v.c_str(), nullptr);
            if (x > 0 && x <= 1) return std::string();
            return "must be within (0, 1], not " + v;
        },
        "");
}

CLI::Validator oneOf(const std::vector<std::string>& names)
{
    return CLI::Validator(
        [names](std::string& v) {
            if (std::find(names.begin(), names.end(), v) != names.end()) return std::string();
            std::string list;
            for (size_t i = 0; i < names.size(); ++i)
                list += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
            return "must be " + list + ", not '" + v + "'";
        },
        "");
}

bool ParsedArgs::has(const std::string& name) const
{
    const CLI::Option* o = app_.get_option_no_throw("--" + name);
    if (!o || o->count() == 0) return false;
    if (o->get_type_size_max() != 0) return true;
    const std::string last = o->results().back();
    return last != "false" && last != "0" && last != "off";
}

std::string ParsedArgs::get(const std::string& name) const
{
    const CLI::Option* o = app_.get_option_no_throw("--" + name);
    if (!o) return {};
    if (o->count() == 0) return o->get_default_str();
    return o->results().back();
}

int ParsedArgs::getInt(const std::string& name) const
{
    return static_cast<int>(std::strtol(get(name).c_str(), nullptr, 10));  // checked when parsed
}

double ParsedArgs::getDouble(const std::string& name) const
{
    return std::strtod(get(name).c_str(), nullptr);
}

}  // namespace hf::cli
