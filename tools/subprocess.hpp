// Running a helper program (Python report scripts, a static HTTP server)
// without a shell, so that paths with spaces or quotes need no escaping.
#pragma once

#include <string>
#include <vector>

namespace hf::cli {

// Runs argv[0] (a full path) with its arguments, inheriting stdin, stdout
// and stderr, and waits for it. Returns its exit status, 128 + the signal
// when a signal ended it, or -1 when it could not be started.
int runProgram(const std::vector<std::string>& argv);

}  // namespace hf::cli
