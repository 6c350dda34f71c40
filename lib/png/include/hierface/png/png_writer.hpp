// Writing 8-bit images as PNG files through libpng.
//
// Why not cv::imwrite: OpenCV's imgcodecs module on Debian links GDAL and
// with it about a hundred libraries (poppler, database clients, Kerberos,
// NSS...) that every process loading it pays for at start-up. Only the
// programs that write images (the command line's figures, the synthetic
// speaker's frames) link this small library; libhierface and the GStreamer
// plugin do not.
//
// Thread safety: reentrant (no shared state).
#pragma once

#include <opencv2/core.hpp>

#include <string>

namespace hf::png {

struct PngOptions {
    // zlib level 0 (store) .. 9 (smallest). 1 is what cv::imwrite uses by
    // default: frames of a synthetic corpus are written by the thousand,
    // so speed matters more than the last 10 % of size.
    int compressionLevel = 1;
};

// Writes `image` to `path` as a PNG, atomically (a temporary beside `path`
// renamed over it, so a reader never sees half a file).
// Requires: `image` non-empty and CV_8UC1 (grey), CV_8UC3 (BGR) or CV_8UC4
// (BGRA), any row stride; options.compressionLevel in 0..9. Else throws
// hf::InvalidArgument naming `path`.
// Ensures: the file decodes to exactly `image` (lossless), channel order
// as in OpenCV (so cv::imread gives back the same matrix).
// Throws hf::IoError naming `path` when the file cannot be written.
void writePng(const std::string& path, const cv::Mat& image, const PngOptions& options = {});

}  // namespace hf::png
