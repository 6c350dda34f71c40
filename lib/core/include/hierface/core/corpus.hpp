// A corpus on disk: a folder of clips with audio (*.mpg|mp4|mkv|avi|mov,
// directly inside or in a video/ subfolder), optional GRID word alignments
// (<id>.align beside the clip or in a sibling align/ folder) and id lists
// that select a split (one id per line, e.g. splits/train.txt).
#pragma once

#include <string>
#include <vector>

namespace hf {

struct ClipEntry {
    std::string id;         // file name without extension, e.g. "bbaf2n"
    std::string videoPath;  // the clip
    std::string alignPath;  // "" when no alignment was found
};

// True for the clip extensions above (case-insensitive).
bool isClipFile(const std::string& path);

// The clips of `dir`, sorted by id. With a non-empty `idListPath`, only the
// listed ids, in list order; an id without a clip throws hf::DataError
// naming it. Throws hf::IoError when the folder or list cannot be read and
// hf::DataError when no clip is found.
std::vector<ClipEntry> findClips(const std::string& dir, const std::string& idListPath = {});

// Inputs given on a command line: each argument is a clip file or a corpus
// folder (expanded with findClips and the id list).
std::vector<ClipEntry> resolveClips(const std::vector<std::string>& args, const std::string& idListPath = {});

// Reads an id list: blank lines and '#' comments are skipped.
std::vector<std::string> readIdList(const std::string& path);

}  // namespace hf
