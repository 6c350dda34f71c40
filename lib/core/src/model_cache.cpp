#include "hierface/core/model_cache.hpp"

#include <filesystem>

namespace hf {

FileIdentity fileIdentity(const std::string& path)
{
    namespace fs = std::filesystem;
    FileIdentity id;
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(path, ec);
    id.path = ec || canonical.empty() ? path : canonical.string();
    id.size = fs::file_size(id.path, ec);
    if (ec) return id;
    const fs::file_time_type t = fs::last_write_time(id.path, ec);
    if (ec) return id;
    id.mtime = std::int64_t(t.time_since_epoch().count());
    id.known = true;
    return id;
}

}  // namespace hf
