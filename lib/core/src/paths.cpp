#include "hierface/core/paths.hpp"

#include "hierface/core/error.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace fsys = std::filesystem;

namespace hf {

namespace {

std::string tempNameBeside(const std::string& path)
{
    // pid + random suffix: two processes writing the same file never share
    // a temporary, and a stale temporary from a crash is never reused.
    std::random_device rd;
    std::ostringstream s;
    s << path << ".tmp-" << ::getpid() << '-' << std::hex << rd();
    return s.str();
}

}  // namespace

void writeAtomically(const std::string& path,
                     const std::function<void(const std::string& tmpPath)>& write)
{
    const std::string tmp = tempNameBeside(path);
    try {
        write(tmp);
    } catch (...) {
        std::error_code ec;
        fsys::remove(tmp, ec);
        throw;
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const std::string why = std::strerror(errno);
        std::error_code ec;
        fsys::remove(tmp, ec);
        throw IoError(withPath(path, "cannot replace file: " + why));
    }
}

void writeTextAtomically(const std::string& path, const std::string& content)
{
    writeAtomically(path, [&](const std::string& tmp) {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw IoError(withPath(path, std::string("cannot write: ") + std::strerror(errno)));
        out << content;
        out.flush();
        if (!out) throw IoError(withPath(path, "write failed (disk full?)"));
    });
}

std::string readTextFile(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(withPath(path, std::string("cannot open: ") + std::strerror(errno)));
    std::ostringstream s;
    s << in.rdbuf();
    if (in.bad()) throw IoError(withPath(path, "read failed"));
    return s.str();
}

std::string userCacheDir()
{
    std::string base;
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
        base = x;
    else if (const char* h = std::getenv("HOME"); h && *h)
        base = std::string(h) + "/.cache";
    else
        base = fsys::temp_directory_path().string();
    const std::string dir = base + "/hierface";
    std::error_code ec;
    fsys::create_directories(dir, ec);
    if (ec) throw IoError(withPath(dir, "cannot create cache folder: " + ec.message()));
    return dir;
}

bool isWritableDir(const std::string& dir)
{
    std::error_code ec;
    if (!fsys::is_directory(dir, ec) || ::access(dir.c_str(), W_OK) != 0) return false;
    // access() says yes to root for any folder; a folder without a single
    // write bit was made read-only on purpose (e.g. the shared corpora in
    // CI), so respect that even as root.
    struct stat st{};
    return ::stat(dir.c_str(), &st) == 0 && (st.st_mode & 0222) != 0;
}

}  // namespace hf
