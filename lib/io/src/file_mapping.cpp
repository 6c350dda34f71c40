// Read-only mappings of model files (file_mapping.hpp).
#include "file_mapping.hpp"

#include "hierface/core/error.hpp"

#include <cerrno>
#include <cstring>

#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace hf::io::detail {

std::shared_ptr<const FileMapping> FileMapping::map(int fd, const std::string& path)
{
    struct stat st {};
    if (::fstat(fd, &st) != 0 || st.st_size <= 0) throw IoError(withPath(path, "cannot map the model file (empty or unreadable)"));
    const auto size = static_cast<std::size_t>(st.st_size);
    // hierface's writers never change a model in place (they rename a new
    // file over it), so the mapped file stays as it was.
    void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
    const int err = errno;
    if (p == MAP_FAILED) throw IoError(withPath(path, std::string("cannot map the model file: ") + std::strerror(err)));
    return std::shared_ptr<const FileMapping>(new FileMapping(static_cast<const unsigned char*>(p), size));
}

FileMapping::~FileMapping() { ::munmap(const_cast<unsigned char*>(data_), size_); }

}  // namespace hf::io::detail
