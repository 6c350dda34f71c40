// Internal: a read-only memory mapping of a whole model file, shared by the
// tables that point into it (table.hpp). Not a public header.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

namespace hf::io::detail {

class FileMapping {
public:
    // Maps the open file `fd` read-only (the descriptor libhdf5 reads, so
    // the mapping is of the same file even if its name has been given to
    // another since). Throws hf::IoError naming `path` when it cannot.
    static std::shared_ptr<const FileMapping> map(int fd, const std::string& path);
    ~FileMapping();
    FileMapping(const FileMapping&) = delete;
    FileMapping& operator=(const FileMapping&) = delete;

    const unsigned char* data() const { return data_; }
    std::size_t size() const { return size_; }  // the file's length when mapped

private:
    FileMapping(const unsigned char* data, std::size_t size) : data_(data), size_(size) {}
    const unsigned char* data_;
    std::size_t size_;
};

}  // namespace hf::io::detail
