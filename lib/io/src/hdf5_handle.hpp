// Internal: RAII ownership of HDF5 identifiers and the error policy shared
// by the model reader and writer. Not a public header.
#pragma once

#include <hdf5.h>

#include <string>
#include <utility>

namespace hf::io::detail {

// Owns one hid_t and closes it with the matching H5*close.
class Handle {
public:
    using Closer = herr_t (*)(hid_t);
    Handle() = default;
    Handle(hid_t id, Closer close) : id_(id), close_(close) {}
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), close_(o.close_) {}
    Handle& operator=(Handle&& o) noexcept
    {
        if (this != &o) {
            reset();
            id_ = std::exchange(o.id_, H5I_INVALID_HID);
            close_ = o.close_;
        }
        return *this;
    }
    ~Handle() { reset(); }

    void reset()
    {
        if (id_ >= 0 && close_) close_(id_);
        id_ = H5I_INVALID_HID;
    }
    hid_t get() const { return id_; }
    bool valid() const { return id_ >= 0; }
    operator hid_t() const { return id_; }

private:
    hid_t id_ = H5I_INVALID_HID;
    Closer close_ = nullptr;
};

// Turns HDF5's default error-stack printing off once per process; errors are
// reported through our own exceptions instead (docs/platform.md).
void silenceHdf5Errors();

// Checks an identifier or status; throws hf::FormatError "<file>: <what>".
hid_t check(hid_t id, const std::string& file, const std::string& what);

// True if an object (group or dataset) exists at an absolute path, checking
// each link on the way so that missing parents are not an error.
bool objectExists(hid_t file, const std::string& path);

// IEEE 754 binary16, little-endian (HDF5 1.10 has no predefined half
// type; h5py reads this one as numpy float16).
Handle float16Type();
// Whether a stored float type is exactly that layout.
bool isFloat16(hid_t type);

// Attribute helpers on an object path.
void writeStringAttribute(hid_t file, const std::string& object, const std::string& name,
                          const std::string& value, const std::string& fileName);
std::string readStringAttribute(hid_t file, const std::string& object, const std::string& name,
                                const std::string& fileName);

}  // namespace hf::io::detail
