#include "cli.hpp"

#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace hf::cli {

ArgParser::ArgParser(std::string command, std::string usage, std::string description)
    : command_(std::move(command)), usage_(std::move(usage)), description_(std::move(description))
{
}

void ArgParser::option(const std::string& name, const std::string& metavar, const std::string& help,
                       const std::string& defaultValue)
{
    order_.push_back(name);
    specs_[name] = Spec{metavar, help, defaultValue, false};
}

void ArgParser::flag(const std::string& name, const std::string& help)
{
    order_.push_back(name);
    specs_[name] = Spec{{}, help, {}, true};
}

void ArgParser::positionals(int min, int max)
{
    minPos_ = min;
    maxPos_ = max;
}

bool ArgParser::parse(int argc, char** argv)
{
    for (int i = 0; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "-h" || a == "--help") {
            std::fputs(help().c_str(), stdout);
            return false;
        }
        if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
            std::string name = a.substr(2), value;
            bool inlineValue = false;
            if (auto eq = name.find('='); eq != std::string::npos) {
                value = name.substr(eq + 1);
                name = name.substr(0, eq);
                inlineValue = true;
            }
            auto it = specs_.find(name);
            if (it == specs_.end()) throw UsageError("unknown option --" + name);
            if (it->second.isFlag) {
                if (inlineValue) throw UsageError("--" + name + " takes no value");
                values_[name] = "1";
                continue;
            }
            if (!inlineValue) {
                if (i + 1 >= argc) throw UsageError("--" + name + " needs a value (" + it->second.metavar + ")");
                value = argv[++i];
            }
            values_[name] = value;
            continue;
        }
        if (a == "-o" && specs_.count("out")) {
            if (i + 1 >= argc) throw UsageError("-o needs a value");
            values_["out"] = argv[++i];
            continue;
        }
        positional_.push_back(a);
    }
    const int n = static_cast<int>(positional_.size());
    if (n < minPos_) throw UsageError("missing argument");
    if (maxPos_ >= 0 && n > maxPos_) throw UsageError("too many arguments ('" + positional_.back() + "')");
    return true;
}

bool ArgParser::has(const std::string& name) const
{
    return values_.count(name) > 0;
}

std::string ArgParser::get(const std::string& name) const
{
    if (auto it = values_.find(name); it != values_.end()) return it->second;
    if (auto it = specs_.find(name); it != specs_.end()) return it->second.defaultValue;
    return {};
}

int ArgParser::getInt(const std::string& name) const
{
    const std::string v = get(name);
    char* end = nullptr;
    const long x = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0') throw UsageError("--" + name + " needs a whole number, not '" + v + "'");
    return static_cast<int>(x);
}

double ArgParser::getDouble(const std::string& name) const
{
    const std::string v = get(name);
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0') throw UsageError("--" + name + " needs a number, not '" + v + "'");
    return x;
}

std::string ArgParser::help() const
{
    std::ostringstream s;
    s << "usage: hierface " << command_ << ' ' << usage_ << "\n\n" << description_ << "\n";
    if (!order_.empty()) s << "\noptions:\n";
    for (const auto& name : order_) {
        const Spec& sp = specs_.at(name);
        std::string left = "  --" + name + (sp.isFlag ? "" : " " + sp.metavar);
        if (name == "out") left = "  -o, --out " + sp.metavar;
        if (left.size() < 28) left.resize(28, ' ');
        else left += "\n" + std::string(28, ' ');
        s << left << sp.help;
        if (!sp.defaultValue.empty()) s << " (default " << sp.defaultValue << ")";
        s << '\n';
    }
    return s.str();
}

}  // namespace hf::cli
