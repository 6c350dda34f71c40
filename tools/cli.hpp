// A small argument parser for the hierface subcommands: positional
// arguments, "--name VALUE" options and "--flag" switches, generated --help.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace hf::cli {

// Wrong command line: printed with the usage line, exit status 2.
class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class ArgParser {
public:
    ArgParser(std::string command, std::string usage, std::string description);

    // An option taking a value ("--out FILE"); `defaultValue` empty = none.
    void option(const std::string& name, const std::string& metavar, const std::string& help,
                const std::string& defaultValue = {});
    // A switch without a value ("--overlay").
    void flag(const std::string& name, const std::string& help);
    // Positional arguments allowed: at least `min`, at most `max` (-1 = any).
    void positionals(int min, int max);

    // Returns false when --help was asked for (help already printed).
    // Throws UsageError on unknown options, missing values, wrong counts.
    bool parse(int argc, char** argv);

    bool has(const std::string& name) const;          // option given or flag set
    std::string get(const std::string& name) const;   // value or default
    int getInt(const std::string& name) const;        // throws UsageError if not an integer
    double getDouble(const std::string& name) const;  // throws UsageError if not a number
    const std::vector<std::string>& args() const { return positional_; }

    std::string help() const;
    const std::string& usage() const { return usage_; }

private:
    struct Spec {
        std::string metavar, help, defaultValue;
        bool isFlag = false;
    };
    std::string command_, usage_, description_;
    std::vector<std::string> order_;
    std::map<std::string, Spec> specs_;
    std::map<std::string, std::string> values_;
    std::vector<std::string> positional_;
    int minPos_ = 0, maxPos_ = 0;
};

}  // namespace hf::cli
