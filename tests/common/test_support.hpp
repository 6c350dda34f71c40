// Helpers shared by all hierface tests: where the real corpora and the
// checked-in test data are, and a scratch folder per test.
#pragma once

#include <gtest/gtest.h>

#include <string>

namespace hf::test {

// ../shared/data beside the source tree (or $HIERFACE_DATA), "" if absent.
std::string sharedDataDir();
// ../shared/data/grid/s1, "" if absent.
std::string gridDir();
// tests/data in the source tree.
std::string testDataDir();
// A fresh, empty, writable folder for this test (under the build dir).
std::string scratchDir(const std::string& name);
// The built `hierface` command line tool.
std::string toolPath();
// True when running under CI (CI=true): data-dependent tests must not skip.
bool underCi();

// Runs `hierface ARGS` through the shell, capturing stdout and stderr
// separately in files under `dir`.
struct ToolResult {
    int status = -1;  // exit status, -1 if killed by a signal
    std::string out, err;
};
ToolResult runTool(const std::string& args, const std::string& dir);

// A small speaker model made as a user would: `hierface synthetic` (`clips`
// clips) then `hierface build --layout LAYOUT` on the corpus's ground-truth
// landmarks, in scratchDir(name). `path` is the model, or `error` says which
// step failed (with its stderr).
struct ToolModel {
    std::string dir, path, error;
};
ToolModel buildToolModel(const std::string& name, const std::string& layout, int clips = 3);

}  // namespace hf::test

// Skips the test when the GRID corpus is absent, except under CI=true where
// its absence is a failure (the README promises the data is used there).
#define HF_REQUIRE_GRID()                                                              \
    do {                                                                               \
        if (::hf::test::gridDir().empty()) {                                           \
            if (::hf::test::underCi())                                                 \
                FAIL() << "GRID corpus ../shared/data/grid/s1 is absent but CI=true"; \
            GTEST_SKIP() << "GRID corpus ../shared/data/grid/s1 not found; see README "  \
                            "'Getting GRID' (skipping)";                               \
        }                                                                              \
    } while (0)
