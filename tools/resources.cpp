#include "resources.hpp"

#include "hierface/core/error.hpp"

#include <cstdlib>
#include <filesystem>
#include <vector>

namespace hf::cli {

std::string findResourceDir(const std::string& sourceRel, const std::string& installRel, const char* envVar)
{
    std::vector<std::string> places;
    if (envVar) {
        const char* v = std::getenv(envVar);
        // A set variable is a decision: never fall back behind the user's back.
        if (v && *v) {
            if (std::filesystem::is_directory(v)) return v;
            throw IoError(std::string("$") + envVar + " = " + v + " is not a folder.");
        }
    }
    places.push_back(std::string(HIERFACE_SOURCE_DIR) + "/" + sourceRel);
    places.push_back(std::string(HIERFACE_SHARE_DIR) + "/" + installRel);
    for (const std::string& p : places)
        if (std::filesystem::is_directory(p)) return p;
    std::string list;
    for (const std::string& p : places) list += (list.empty() ? "" : " or ") + p;
    throw IoError("cannot find " + installRel + ": neither " + list + " exists" +
                  (envVar ? std::string(" (set $") + envVar + ")" : std::string()) + ".");
}

}  // namespace hf::cli
