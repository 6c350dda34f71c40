// Helpers shared by all hierface tests: where the real corpora and the
// checked-in test data are, and a scratch folder per test.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace hf::test {

// ../shared/data beside the source tree (or $HIERFACE_DATA), "" if absent.
std::string sharedDataDir();
// ../shared/data/grid/s1, "" if absent.
std::string gridDir();
// tests/data in the source tree.
std::string testDataDir();
// A fresh, empty, writable folder for this test (under the build dir).
std::string scratchDir(const std::string& name);
// Writes `text` to a file `name` in a fresh scratchDir(prefix + "-" + name)
// and returns its path (keyframe files, layouts and the like for one test).
std::string writeScratchFile(const std::string& prefix, const std::string& name, const std::string& text);
// The built `hierface` command line tool.
std::string toolPath();
// True when running under CI (CI=true): data-dependent tests must not skip.
bool underCi();
// What HF_REQUIRE_* ask about the machine.
bool fileExists(const std::string& path);
bool haveProgram(const std::string& name);     // on PATH
bool havePythonModule(const std::string& name);  // importable by /usr/bin/python3

// Overwrites bytes in the middle of the first stored chunk of a chunked
// (deflate-compressed) dataset of an HDF5 file in place, leaving its header
// intact: the values can then no longer be read. Found with h5py (callers
// check HF_REQUIRE_PYTHON_MODULE("h5py")); false if the dataset is not
// chunked or h5py fails.
bool damageFirstChunk(const std::string& file, const std::string& dataset);

// Runs `hierface ARGS` through the shell, capturing stdout and stderr
// separately in files under `dir`.
struct ToolResult {
    int status = -1;  // exit status, -1 if killed by a signal
    std::string out, err;
};
ToolResult runTool(const std::string& args, const std::string& dir);

// A small speaker model made as a user would: `hierface synthetic` (`clips`
// clips) then `hierface build --layout LAYOUT BUILD_ARGS` on the corpus's
// ground-truth landmarks, in scratchDir(name). `path` is the model, or
// `error` says which step failed (with its stderr). The default builds the
// appearance model only (--no-synth).
struct ToolModel {
    std::string dir, path, error;
};
ToolModel buildToolModel(const std::string& name, const std::string& layout, int clips = 3,
                         const std::string& buildArgs = "--no-synth");
// `hierface build` with its synthesis training at small settings (8 HMM
// states and SAM clusters, one restart of 5 iterations): a model with
// /speech and /synth for the speech-driven stages.
ToolModel buildSynthToolModel(const std::string& name, const std::string& layout, int clips = 3);
// The clips of a tool model's corpus (dir/corpus/video), sorted, and the
// exact landmark file of one of them (dir/corpus/truth/<id>.landmarks).
std::vector<std::string> toolModelClips(const ToolModel& m);
std::string toolModelTruth(const ToolModel& m, const std::string& clip);

}  // namespace hf::test

// Skips the test when something it needs from the machine (a corpus, a
// program, a Python module, a file) is absent, except under CI=true where
// the absence is a failure: CI installs everything (scripts/install-deps.sh)
// and has ../shared/data, so a skip there would hide a lost test.
// `available` is evaluated once; `what` names the missing thing.
#define HF_REQUIRE(available, what)                                                          \
    do {                                                                                     \
        if (!(available)) {                                                                  \
            if (::hf::test::underCi()) FAIL() << what << " is missing but CI=true";           \
            GTEST_SKIP() << what << " is missing (skipping; scripts/install-deps.sh, README)"; \
        }                                                                                    \
    } while (0)

#define HF_REQUIRE_GRID() \
    HF_REQUIRE(!::hf::test::gridDir().empty(), "the GRID corpus ../shared/data/grid/s1 (README 'Getting GRID')")
// A file of the corpus or the machine (e.g. one GRID clip).
#define HF_REQUIRE_FILE(path) HF_REQUIRE(::hf::test::fileExists(path), "the file " << (path))
// A program on PATH (e.g. "gst-launch-1.0").
#define HF_REQUIRE_PROGRAM(name) HF_REQUIRE(::hf::test::haveProgram(name), "the program " << (name))
// A module of Debian's /usr/bin/python3 (e.g. "h5py").
#define HF_REQUIRE_PYTHON_MODULE(name) \
    HF_REQUIRE(::hf::test::havePythonModule(name), "the python3 module " << (name))
