// Where the command line finds the files it ships beside itself (report
// scripts, the web runner, tuple tables): an environment variable naming the
// folder, else the source tree the binary was built from (a compile-time
// path, so a build tree runs without installing), else the installed
// share/hierface.
#pragma once

#include <string>

namespace hf::cli {

// The folder `sourceRel` of the source tree (e.g. "web/mcgurk") or
// `installRel` of share/hierface (e.g. "web/mcgurk"); `envVar` (optional)
// names a variable that overrides both. Throws hf::IoError naming every
// place looked in when none exists.
std::string findResourceDir(const std::string& sourceRel, const std::string& installRel, const char* envVar = nullptr);

}  // namespace hf::cli
