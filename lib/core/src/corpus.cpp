#include "hierface/core/corpus.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <sstream>

namespace fsys = std::filesystem;

namespace hf {

namespace {

std::string lower(std::string s)
{
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

std::string findAlignment(const fsys::path& clip)
{
    const std::string id = clip.stem().string();
    const fsys::path beside = clip.parent_path() / (id + ".align");
    const fsys::path sibling = clip.parent_path().parent_path() / "align" / (id + ".align");
    std::error_code ec;
    if (fsys::is_regular_file(beside, ec)) return beside.string();
    if (fsys::is_regular_file(sibling, ec)) return sibling.string();
    return {};
}

}  // namespace

bool isClipFile(const std::string& path)
{
    const std::string ext = lower(fsys::path(path).extension().string());
    return ext == ".mpg" || ext == ".mpeg" || ext == ".mp4" || ext == ".mkv" || ext == ".avi" || ext == ".mov";
}

std::vector<std::string> readIdList(const std::string& path)
{
    std::istringstream in(readTextFile(path));
    std::vector<std::string> ids;
    std::string line;
    while (std::getline(in, line)) {
        const auto b = line.find_first_not_of(" \t\r");
        if (b == std::string::npos || line[b] == '#') continue;
        const auto e = line.find_last_not_of(" \t\r");
        ids.push_back(line.substr(b, e - b + 1));
    }
    return ids;
}

std::vector<ClipEntry> findClips(const std::string& dir, const std::string& idListPath)
{
    std::error_code ec;
    if (!fsys::is_directory(dir, ec)) throw IoError(withPath(dir, "corpus folder not found"));
    fsys::path videoDir = dir;
    if (fsys::is_directory(videoDir / "video", ec)) videoDir /= "video";

    std::map<std::string, ClipEntry> byId;
    for (const auto& e : fsys::directory_iterator(videoDir, ec)) {
        if (!e.is_regular_file() || !isClipFile(e.path().string())) continue;
        ClipEntry c;
        c.id = e.path().stem().string();
        c.videoPath = e.path().string();
        c.alignPath = findAlignment(e.path());
        byId[c.id] = c;
    }
    if (ec) throw IoError(withPath(videoDir.string(), "cannot list folder: " + ec.message()));

    std::vector<ClipEntry> out;
    if (idListPath.empty()) {
        for (auto& [id, c] : byId) out.push_back(c);
    } else {
        for (const auto& id : readIdList(idListPath)) {
            auto it = byId.find(id);
            if (it == byId.end())
                throw DataError(withPath(idListPath, "lists clip '" + id + "' but " + videoDir.string() +
                                                         " has no clip of that name"));
            out.push_back(it->second);
        }
    }
    if (out.empty()) throw DataError(withPath(videoDir.string(), "no clips (*.mpg, *.mp4, *.mkv, *.avi, *.mov) found"));
    return out;
}

std::vector<ClipEntry> resolveClips(const std::vector<std::string>& args, const std::string& idListPath)
{
    std::vector<ClipEntry> out;
    std::error_code ec;
    for (const auto& a : args) {
        if (fsys::is_directory(a, ec)) {
            auto more = findClips(a, idListPath);
            out.insert(out.end(), more.begin(), more.end());
        } else if (fsys::exists(a, ec)) {
            ClipEntry c;
            c.id = fsys::path(a).stem().string();
            c.videoPath = a;
            c.alignPath = findAlignment(fsys::path(a));
            out.push_back(c);
        } else {
            throw IoError(withPath(a, "no such clip or corpus folder"));
        }
    }
    return out;
}

}  // namespace hf
