#include "report_runner.hpp"

#include "resources.hpp"
#include "subprocess.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace hf::cli {

namespace {

// Debian's interpreter, not whatever python3 is first on PATH: its
// python3-matplotlib is the one scripts/install-deps.sh installs.
constexpr const char* kPython = "/usr/bin/python3";
// hfreport.py exits with this status when matplotlib cannot be imported.
constexpr int kNoMatplotlib = 3;

}  // namespace

std::string reportScript(const std::string& name)
{
    const std::string dir = findResourceDir("reports", "reports", "HIERFACE_REPORTS_DIR");
    const std::string script = dir + "/" + name + ".py";
    if (!std::filesystem::is_regular_file(script)) throw IoError(script + ": the report script is missing.");
    return script;
}

void makeReport(const std::string& name, const std::string& dir)
{
    const std::string script = reportScript(name);
    const std::string missing = " (install python3-matplotlib, scripts/install-deps.sh; " + dir +
                                " holds the report's JSON: write the report later with /usr/bin/python3 " + script +
                                " " + dir + ").";
    if (access(kPython, X_OK) != 0) throw IoError(std::string("cannot write the report: ") + kPython + " is missing" + missing);
    const int rc = runProgram({kPython, script, dir});
    if (rc == kNoMatplotlib) throw IoError("cannot write the report: python3 cannot import matplotlib" + missing);
    if (rc != 0)
        throw IoError(script + " failed (exit status " + std::to_string(rc) + ", its messages are above); " + dir +
                      " holds the report's JSON.");
}

void prepareReportDir(const std::string& dir)
{
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !isWritableDir(dir))
        throw IoError(dir + ": cannot create or write the output folder" + (ec ? " (" + ec.message() + ")" : "") + ".");
}

nlohmann::json jsonNumber(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json jsonSeries(const std::vector<double>& v, int digits)
{
    nlohmann::json out = nlohmann::json::array();
    char buf[40];
    for (const double x : v) {
        if (!std::isfinite(x)) {
            out.push_back(nullptr);
            continue;
        }
        std::snprintf(buf, sizeof buf, "%.*g", digits, x);
        out.push_back(std::strtod(buf, nullptr));  // dumped as its shortest form, "0.123457"
    }
    return out;
}

}  // namespace hf::cli
