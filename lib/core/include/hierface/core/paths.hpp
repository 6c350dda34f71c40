// File-system helpers shared by every writer of user files.
#pragma once

#include <functional>
#include <string>

namespace hf {

// Writes a file so that readers never see it half-written: `write` fills a
// temporary file in the same directory, which is then renamed over `path`.
// On any exception the temporary file is removed and the error rethrown.
void writeAtomically(const std::string& path,
                     const std::function<void(const std::string& tmpPath)>& write);

// Convenience: atomically writes `content` to `path`. Throws hf::IoError.
void writeTextAtomically(const std::string& path, const std::string& content);

// Reads a whole file. Throws hf::IoError naming the path.
std::string readTextFile(const std::string& path);

// The per-user cache folder for hierface ($XDG_CACHE_HOME/hierface or
// ~/.cache/hierface), created when missing.
std::string userCacheDir();

// True when the folder exists, this process may create files in it and it
// has at least one write permission bit (so root also leaves read-only
// folders alone).
bool isWritableDir(const std::string& dir);

}  // namespace hf
