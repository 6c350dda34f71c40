// Exceptions thrown by the hierface core library.
//
// Every failure the user can cause (bad file, bad option, bad data) is
// reported by throwing one of these with a message that is a complete
// sentence naming the offending file or value; the GStreamer glue and the
// CLI turn them into GST_ELEMENT_ERROR / one line on stderr.
#pragma once

#include <stdexcept>
#include <string>

namespace hf {

// Base of all hierface errors.
class Error : public std::runtime_error {
public:
    explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// A file could not be opened, read or written (missing, permissions, I/O).
class IoError : public Error {
public:
    using Error::Error;
};

// A file was opened but its content is not what we expect (corrupt,
// foreign, truncated, wrong version, wrong dimensions).
class FormatError : public Error {
public:
    using Error::Error;
};

// An argument or option value is out of its valid range.
class InvalidArgument : public Error {
public:
    using Error::Error;
};

// Data is valid but unusable for the requested computation (too few
// samples for the requested energy, silent audio, ...).
class DataError : public Error {
public:
    using Error::Error;
};

// Formats "msg" with the path in front: "<path>: <msg>".
std::string withPath(const std::string& path, const std::string& msg);

}  // namespace hf
