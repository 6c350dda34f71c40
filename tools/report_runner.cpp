#include "report_runner.hpp"

#include "resources.hpp"
#include "subprocess.hpp"

#include "hierface/core/error.hpp"

#include <unistd.h>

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

}  // namespace hf::cli
