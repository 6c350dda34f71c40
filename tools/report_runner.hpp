// The reports of the command line are Python scripts (reports/<name>.py,
// docs/architecture.md): the command writes its figures' data as JSON into
// a folder, then the script reads it and writes index.html and PNG plots
// there with matplotlib (reports/hfreport.py has the shared page, tables
// and figure code).
#pragma once

#include <string>

namespace hf::cli {

// The report script reports/<name>.py: in $HIERFACE_REPORTS_DIR, else the
// source tree's reports/ (build trees), else the installed
// share/hierface/reports. Throws hf::IoError when none exists.
std::string reportScript(const std::string& name);

// Runs `/usr/bin/python3 reports/<name>.py DIR`. Throws hf::Error with one
// sentence when python3 or matplotlib is missing (saying what to install;
// the JSON in DIR is left as written) or when the script fails.
void makeReport(const std::string& name, const std::string& dir);

}  // namespace hf::cli
