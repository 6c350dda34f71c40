// A scratch file of fixed-size byte records (a node's shape-free BGR
// patches, one per training frame) so that texture PCA can stream over the
// training set several times without holding frames × pixels in memory.
// The file is unlinked as soon as it is created: nothing is left behind,
// even when the build is killed.
//
// Thread safety: append() from one thread while building; read() may then
// be called from several threads at once (positional reads).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hf::model::detail {

class PatchSpill {
public:
    // Creates the file in `dir` ("" = TMPDIR or /tmp). Throws hf::IoError.
    PatchSpill(const std::string& dir, std::size_t recordBytes);
    ~PatchSpill();
    PatchSpill(const PatchSpill&) = delete;
    PatchSpill& operator=(const PatchSpill&) = delete;

    std::size_t recordBytes() const { return recordBytes_; }
    std::int64_t records() const { return records_; }

    // Appends one record of recordBytes() bytes. Throws hf::IoError (disk full).
    void append(const std::uint8_t* record);
    // Makes appended records visible to read().
    void flush();
    // Reads `count` records starting at `first` into dst (count × recordBytes()).
    void read(std::int64_t first, std::int64_t count, std::uint8_t* dst) const;

private:
    int fd_ = -1;
    std::size_t recordBytes_;
    std::int64_t records_ = 0;
    std::vector<std::uint8_t> buffer_;
    std::string dir_;
};

}  // namespace hf::model::detail
