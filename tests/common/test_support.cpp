#include "test_support.hpp"

#include "hierface/core/paths.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace fsys = std::filesystem;

namespace hf::test {

namespace {

// Removes this process's scratch folders when it exits normally (a crashed
// test leaves its folder for inspection).
struct ScratchCleanup {
    std::vector<fsys::path> dirs;
    ~ScratchCleanup()
    {
        for (const auto& d : dirs) {
            std::error_code ec;
            fsys::remove_all(d, ec);
        }
    }
};
std::string env(const char* name)
{
    const char* v = std::getenv(name);
    return v ? std::string(v) : std::string();
}
}  // namespace

std::string sharedDataDir()
{
    std::string dir = env("HIERFACE_DATA");
    if (dir.empty()) {
        const std::string root = env("HIERFACE_SOURCE_ROOT");
        if (root.empty()) return {};
        dir = root + "/../shared/data";
    }
    std::error_code ec;
    return fsys::is_directory(dir, ec) ? fsys::weakly_canonical(dir).string() : std::string();
}

std::string gridDir()
{
    const std::string data = sharedDataDir();
    if (data.empty()) return {};
    const std::string dir = data + "/grid/s1";
    std::error_code ec;
    return fsys::is_directory(dir + "/video", ec) ? dir : std::string();
}

std::string testDataDir()
{
    const std::string d = env("HIERFACE_TEST_DATA");
    return d.empty() ? std::string("tests/data") : d;
}

std::string scratchDir(const std::string& name)
{
    std::string base = env("HIERFACE_BUILD_ROOT");
    if (base.empty()) base = fsys::temp_directory_path().string();
    // One folder per process: meson runs tests in parallel, and a test
    // executable can run twice at once (its plain and valgrind runs).
    const fsys::path dir = fsys::path(base) / "tests" / "scratch" / (name + "." + std::to_string(::getpid()));
    fsys::remove_all(dir);
    fsys::create_directories(dir);
    static ScratchCleanup cleanup;
    cleanup.dirs.push_back(dir);
    return dir.string();
}

std::string writeScratchFile(const std::string& prefix, const std::string& name, const std::string& text)
{
    const std::string path = scratchDir(prefix + "-" + name) + "/" + name;
    writeTextAtomically(path, text);
    return path;
}

std::string toolPath()
{
    const std::string t = env("HIERFACE_TOOL");
    return t.empty() ? std::string("hierface") : t;
}

bool underCi()
{
    return env("CI") == "true";
}

bool fileExists(const std::string& path)
{
    std::error_code ec;
    return fsys::exists(path, ec);
}

bool haveProgram(const std::string& name)
{
    return std::system(("command -v '" + name + "' >/dev/null 2>&1").c_str()) == 0;
}

bool havePythonModule(const std::string& name)
{
    // Debian's python3: a pyenv python3 earlier on PATH would not see python3-* packages.
    return std::system(("/usr/bin/python3 -c 'import " + name + "' >/dev/null 2>&1").c_str()) == 0;
}

bool damageFirstChunk(const std::string& file, const std::string& dataset)
{
    const std::string where = file + ".chunk";
    const std::string cmd = "/usr/bin/python3 -c \"import h5py, sys; d = h5py.File(sys.argv[1], 'r')[sys.argv[2]]; "
                            "c = d.id.get_chunk_info(0) if d.chunks else sys.exit(3); print(c.byte_offset, c.size)\" '" +
                            file + "' '" + dataset + "' >'" + where + "'";
    if (std::system(cmd.c_str()) != 0) return false;
    std::istringstream in(readTextFile(where));
    long long offset = -1, size = -1;
    in >> offset >> size;
    if (offset < 0 || size < 64) return false;
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(offset + size / 2 - 16);
    const std::string junk(32, '\xa5');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
    return static_cast<bool>(f);
}

ToolResult runTool(const std::string& args, const std::string& dir)
{
    const std::string outFile = dir + "/stdout.txt", errFile = dir + "/stderr.txt";
    const std::string cmd = toolPath() + " " + args + " >" + outFile + " 2>" + errFile;
    ToolResult r;
    const int raw = std::system(cmd.c_str());
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = readTextFile(outFile);
    r.err = readTextFile(errFile);
    return r;
}

ToolModel buildToolModel(const std::string& name, const std::string& layout, int clips, const std::string& buildArgs)
{
    ToolModel m;
    m.dir = scratchDir(name);
    ToolResult r = runTool("synthetic " + m.dir + "/corpus --clips " + std::to_string(clips), m.dir);
    if (r.status != 0) {
        m.error = "hierface synthetic failed: " + r.err;
        return m;
    }
    r = runTool("build " + m.dir + "/corpus -o " + m.dir + "/m.hface --layout " + layout + " --landmarks " + m.dir +
                    "/corpus/truth " + buildArgs,
                m.dir);
    if (r.status != 0) {
        m.error = "hierface build failed: " + r.err;
        return m;
    }
    m.path = m.dir + "/m.hface";
    return m;
}

ToolModel buildSynthToolModel(const std::string& name, const std::string& layout, int clips)
{
    // One command, as a user makes a complete model (hierface build trains /synth too).
    return buildToolModel(name, layout, clips, "--states 8 --clusters 8 --restarts 1 --iterations 5");
}

std::vector<std::string> toolModelClips(const ToolModel& m)
{
    std::vector<std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(m.dir + "/corpus/video")) out.push_back(e.path().string());
    std::sort(out.begin(), out.end());
    return out;
}

std::string toolModelTruth(const ToolModel& m, const std::string& clip)
{
    return m.dir + "/corpus/truth/" + std::filesystem::path(clip).stem().string() + ".landmarks";
}

}  // namespace hf::test
