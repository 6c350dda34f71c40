// One process-wide cache of models read from files, shared by every stage
// that loads one (the GStreamer elements through plugins/common's
// model_element.hpp, the dlib shape predictor and the DSM tracker model in
// lib/track): a model is loaded once while anyone holds it and loaded again
// when its file changed.
//
// A model is identified by its file: the canonical path, the size and the
// modification time (FileIdentity). get() returns the model loaded for the
// file as it is now, loading it when no one holds one; an older load of a
// rewritten file is never returned (its holders keep it until they let go).
// The cache holds its models weakly, except the `keep` most recently loaded,
// which it holds strongly so that pipelines built one after another
// (`hierface redub --pairs`, applications) do not load the same file again.
//
// Thread safety: every member may be called from any thread. Loading runs
// under the cache's lock, so two threads asking for the same file load it
// once; a loader may call get() of another cache (never of its own).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>

namespace hf {

// What identifies a file's contents for caching.
struct FileIdentity {
    std::string path;       // canonical (std::filesystem::weakly_canonical), else as given
    std::uintmax_t size = 0;
    std::int64_t mtime = 0;  // modification time in the file clock's ticks
    bool known = false;      // false: the file could not be examined (it is never cached)

    bool operator<(const FileIdentity& o) const
    {
        return std::tie(path, size, mtime) < std::tie(o.path, o.size, o.mtime);
    }
    bool operator==(const FileIdentity& o) const
    {
        return path == o.path && size == o.size && mtime == o.mtime;
    }
};

// The identity of `path` now; never throws (known = false when the file
// cannot be examined).
FileIdentity fileIdentity(const std::string& path);

template <class T>
class ModelCache {
public:
    using Loader = std::function<std::shared_ptr<const T>(const std::string& path)>;

    struct Result {
        std::shared_ptr<const T> model;
        bool loaded = false;  // true: `load` ran for this call (else shared)
    };

    // Requires keep >= 0: how many of the latest loads the cache holds itself.
    explicit ModelCache(int keep = 1) : keep_(keep) {}
    ModelCache(const ModelCache&) = delete;
    ModelCache& operator=(const ModelCache&) = delete;

    // The model of `path` as the file is now: one that is still held, else
    // load(path) (its exceptions propagate, nothing is cached). A file that
    // cannot be examined is loaded every time (load names the error).
    Result get(const std::string& path, const Loader& load)
    {
        const FileIdentity id = fileIdentity(path);
        if (!id.known) return {load(path), true};
        std::lock_guard<std::mutex> g(lock_);
        for (auto it = models_.begin(); it != models_.end();)
            it = it->second.expired() ? models_.erase(it) : std::next(it);
        const auto it = models_.find(id);
        if (it != models_.end())
            if (std::shared_ptr<const T> m = it->second.lock()) return {std::move(m), false};
        std::shared_ptr<const T> m = load(path);
        models_[id] = m;
        if (keep_ > 0) {
            kept_.push_back(m);
            while (int(kept_.size()) > keep_) kept_.pop_front();
        }
        return {std::move(m), true};
    }

private:
    std::mutex lock_;  // guards models_ and kept_
    const int keep_;
    std::map<FileIdentity, std::weak_ptr<const T>> models_;
    std::deque<std::shared_ptr<const T>> kept_;  // the latest `keep_` loads
};

}  // namespace hf
