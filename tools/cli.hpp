// The hierface subcommands' command line, on CLI11 (Debian libcli11-dev):
// each command keeps its option values in one struct, declares them on the
// CLI::App of a Parser, and gets hierface's usage line, help layout (every
// option with its metavar and default) and one-sentence usage errors.
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace hf::cli {

// Wrong command line: printed with the usage line, exit status 2.
class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// One command's parser: declare on `app`, then parse.
class Parser {
public:
    Parser(std::string command, std::string usage, std::string description);
    // Returns false when --help was asked for (help already printed).
    // Throws UsageError naming the option on unknown options, missing or
    // invalid values, out-of-range values and wrong positional counts.
    bool parse(int argc, char** argv);
    // The same after declare(app, options) (the command's own declare).
    template <typename Options>
    bool parse(int argc, char** argv, Options& options)
    {
        declare(app, options);
        return parse(argc, argv);
    }
    std::string help() const;

    CLI::App app;

private:
    std::string command_, usage_, description_;
};

// What a bound value's text must be, for the sentence of a bad value:
// numbers (also inside std::optional and lists) are checked, text is not.
template <typename T, typename = void>
struct ValueKind {
    static constexpr const char* wanted = nullptr;
};
template <typename T>
struct ValueKind<T, std::enable_if_t<std::is_arithmetic_v<T> && !std::is_same_v<T, bool>>> {
    static constexpr const char* wanted = std::is_integral_v<T> ? "a whole number" : "a number";
};
template <typename T>
struct ValueKind<std::optional<T>> : ValueKind<T> {};
template <typename T>
struct ValueKind<std::vector<T>> : ValueKind<T> {};

CLI::Validator numberCheck(const char* wanted);
std::string roundTrip(double x);  // the shortest text that reads back as x

// "--name METAVAR" (names "-o,--out" for a short form too): a value of type
// T, its default the value's initial one (shown in the help).
template <typename T>
CLI::Option* option(CLI::App& app, const std::string& names, T& value, const std::string& metavar,
                    const std::string& help)
{
    CLI::Option* o = app.add_option(names, value, help)->type_name(metavar);
    if (ValueKind<T>::wanted) o->check(numberCheck(ValueKind<T>::wanted));
    if constexpr (std::is_floating_point_v<T>) o->default_str(roundTrip(value));
    return o;
}
// "--name": a switch.
CLI::Option* flag(CLI::App& app, const std::string& names, bool& value, const std::string& help);

// Checks with a sentence naming the allowed values.
CLI::Validator between(double lo, double hi);  // lo <= x <= hi
CLI::Validator atLeast(double lo);
CLI::Validator fraction();  // 0 < x <= 1
CLI::Validator oneOf(const std::vector<std::string>& names);
inline constexpr const char* kLibMessage = "\x01";  // marks a lib's sentence (parsedBy)
// The lib's own parser of a name (parseCmnMode, parseMethod...): its error
// message is the sentence.
template <typename Parse>
CLI::Validator parsedBy(Parse parse)
{
    return CLI::Validator(
        [parse](std::string& s) {
            try {
                (void)parse(s);
                return std::string();
            } catch (const std::exception& e) {
                return std::string(kLibMessage) + e.what();
            }
        },
        "");
}

// Name lookups into a parsed command line (has/get/getInt/getDouble, args()
// the positionals) for the command bodies that still read options by name
// (eval, analyse, modes, select, resynth) until their report code has moved
// (issue 18 follow-up); every other command reads its Options struct.
class ParsedArgs {
public:
    ParsedArgs(const CLI::App& app, std::vector<std::string> positionals)
        : app_(app), args_(std::move(positionals)) {}
    bool has(const std::string& name) const;
    std::string get(const std::string& name) const;  // value or default
    int getInt(const std::string& name) const;
    double getDouble(const std::string& name) const;
    const std::vector<std::string>& args() const { return args_; }

private:
    const CLI::App& app_;
    std::vector<std::string> args_;
};
using ArgParser = ParsedArgs;  // the name the bodies' helpers take

}  // namespace hf::cli
