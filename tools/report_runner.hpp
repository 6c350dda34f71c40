// The reports of the command line are Python scripts (reports/<name>.py,
// docs/architecture.md): the command writes its figures' data as JSON into
// a folder, then the script reads it and writes index.html and PNG plots
// there with matplotlib (reports/hfreport.py has the shared page, tables
// and figure code).
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hf::cli {

// The report script reports/<name>.py: in $HIERFACE_REPORTS_DIR, else the
// source tree's reports/ (build trees), else the installed
// share/hierface/reports. Throws hf::IoError when none exists.
std::string reportScript(const std::string& name);

// Runs `/usr/bin/python3 reports/<name>.py DIR`. Throws hf::Error with one
// sentence when python3 or matplotlib is missing (saying what to install;
// the JSON in DIR is left as written) or when the script fails.
void makeReport(const std::string& name, const std::string& dir);

// Creates the report folder `dir` when missing; throws hf::IoError naming
// it when it cannot be created or written.
void prepareReportDir(const std::string& dir);

// A number of a report's JSON: null when not finite (JSON has no NaN).
nlohmann::json jsonNumber(double v);
// A series for a figure, each value rounded to `digits` significant digits
// (a plot needs no more; the file stays small), non-finite ones as null.
nlohmann::json jsonSeries(const std::vector<double>& v, int digits = 6);

}  // namespace hf::cli
