#include "patch_spill.hpp"

#include "hierface/core/error.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>

namespace hf::model::detail {

namespace {

constexpr std::size_t kWriteBuffer = 8 << 20;

std::string scratchFolder(const std::string& dir)
{
    if (!dir.empty()) return dir;
    const char* t = std::getenv("TMPDIR");
    return t && *t ? t : "/tmp";
}

}  // namespace

PatchSpill::PatchSpill(const std::string& dir, std::size_t recordBytes)
    : recordBytes_(recordBytes), dir_(scratchFolder(dir))
{
    if (recordBytes == 0) throw InvalidArgument("a patch spill needs records of at least one byte.");
    std::string tmpl = dir_ + "/hierface-build-XXXXXX";
    fd_ = mkstemp(tmpl.data());
    if (fd_ < 0)
        throw IoError("cannot create a scratch file in " + dir_ + ": " + std::strerror(errno) + ".");
    unlink(tmpl.c_str());
    buffer_.reserve(kWriteBuffer + recordBytes);
}

PatchSpill::~PatchSpill()
{
    if (fd_ >= 0) close(fd_);
}

void PatchSpill::append(const std::uint8_t* record)
{
    buffer_.insert(buffer_.end(), record, record + recordBytes_);
    ++records_;
    if (buffer_.size() >= kWriteBuffer) flush();
}

void PatchSpill::flush()
{
    std::size_t done = 0;
    while (done < buffer_.size()) {
        const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0)
            throw IoError("cannot write the build's scratch file in " + dir_ + ": " + std::strerror(errno) +
                          " (is the disk full? --scratch DIR picks another folder).");
        done += static_cast<std::size_t>(n);
    }
    buffer_.clear();
}

void PatchSpill::read(std::int64_t first, std::int64_t count, std::uint8_t* dst) const
{
    if (first < 0 || count < 0 || first + count > records_)
        throw InvalidArgument("patch spill read beyond its records.");
    const std::size_t total = static_cast<std::size_t>(count) * recordBytes_;
    const off_t offset = static_cast<off_t>(first) * static_cast<off_t>(recordBytes_);
    std::size_t done = 0;
    while (done < total) {
        const ssize_t n = ::pread(fd_, dst + done, total - done, offset + static_cast<off_t>(done));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw IoError("cannot read the build's scratch file back: " + std::string(std::strerror(errno)) + ".");
        done += static_cast<std::size_t>(n);
    }
}

}  // namespace hf::model::detail
