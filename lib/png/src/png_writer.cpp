#include "hierface/png/png_writer.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"

#include <png.h>
#include <zlib.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>

namespace hf::png {

namespace {

// libpng reports errors by calling a handler that must not return; it
// jumps back to the setjmp in encode() with the message kept here.
struct ErrorSink {
    char message[200] = "unknown libpng error";
};

void onPngError(png_structp png, png_const_charp message)
{
    auto* sink = static_cast<ErrorSink*>(png_get_error_ptr(png));
    std::snprintf(sink->message, sizeof sink->message, "%s", message);
    png_longjmp(png, 1);
}

void onPngWarning(png_structp, png_const_charp) {}  // nothing a caller could act on

int colourType(int channels)
{
    switch (channels) {
    case 1: return PNG_COLOR_TYPE_GRAY;
    case 3: return PNG_COLOR_TYPE_RGB;
    default: return PNG_COLOR_TYPE_RGB_ALPHA;
    }
}

// Encodes `image` into `file`. Only trivially destructible locals live
// here, because an error longjmps out of libpng back to the setjmp below.
// Returns false with sink.message set on failure.
bool encode(std::FILE* file, const cv::Mat& image, int level, ErrorSink& sink)
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, onPngError, onPngWarning);
    if (!png) {
        std::snprintf(sink.message, sizeof sink.message, "libpng could not allocate its writer");
        return false;
    }
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, nullptr);
        std::snprintf(sink.message, sizeof sink.message, "libpng could not allocate its header");
        return false;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return false;
    }
    png_init_io(png, file);
    // cv::imwrite's settings (run-length zlib strategy, the Sub filter on
    // every row): as fast, and the same size, as the frames were before;
    // libpng's adaptive filter choice costs a third more time.
    png_set_compression_level(png, level);
    png_set_compression_strategy(png, Z_RLE);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_IHDR(png, info, static_cast<png_uint_32>(image.cols), static_cast<png_uint_32>(image.rows), 8,
                 colourType(image.channels()), PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    if (image.channels() > 1) png_set_bgr(png);  // OpenCV's order; PNG stores RGB(A)
    for (int y = 0; y < image.rows; ++y) png_write_row(png, image.ptr<png_byte>(y));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return true;
}

}  // namespace

void writePng(const std::string& path, const cv::Mat& image, const PngOptions& options)
{
    if (image.empty()) throw InvalidArgument(withPath(path, "cannot write an empty image as PNG."));
    if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
        throw InvalidArgument(withPath(path, "PNG images must be 8-bit grey, BGR or BGRA (CV_8UC1/3/4), got " +
                                                 cv::typeToString(image.type()) + "."));
    if (options.compressionLevel < 0 || options.compressionLevel > 9)
        throw InvalidArgument(withPath(path, "PNG compression level must be 0..9, got " +
                                                 std::to_string(options.compressionLevel) + "."));
    writeAtomically(path, [&](const std::string& tmp) {
        std::FILE* file = std::fopen(tmp.c_str(), "wb");
        if (!file) throw IoError(withPath(path, std::string("cannot write: ") + std::strerror(errno) + "."));
        ErrorSink sink;
        const bool encoded = encode(file, image, options.compressionLevel, sink);
        const bool closed = std::fclose(file) == 0;
        if (!encoded) throw IoError(withPath(path, std::string("cannot write the PNG: ") + sink.message + "."));
        if (!closed) throw IoError(withPath(path, std::string("write failed: ") + std::strerror(errno) + "."));
    });
}

}  // namespace hf::png
