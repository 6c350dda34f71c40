#include "hierface/core/landmark_file.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace hf {

namespace {

constexpr const char* kMagic = "hierface-landmarks";

// Splits on blanks; the format never quotes.
std::vector<std::string> tokens(const std::string& line)
{
    std::vector<std::string> out;
    std::istringstream s(line);
    std::string t;
    while (s >> t) out.push_back(t);
    return out;
}

class LineError {
public:
    LineError(const std::string& name) : name_(name) {}
    [[noreturn]] void fail(int line, const std::string& msg) const
    {
        throw FormatError(name_ + ":" + std::to_string(line) + ": " + msg);
    }

private:
    std::string name_;
};

double parseNumber(const std::string& t, const LineError& err, int line, const char* what,
                   bool allowNan)
{
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || *end != '\0') err.fail(line, std::string("bad ") + what + " '" + t + "'");
    if (std::isnan(v) && !allowNan) err.fail(line, std::string(what) + " must be a number");
    if (std::isinf(v)) err.fail(line, std::string(what) + " is infinite");
    return v;
}

long parseInt(const std::string& t, const LineError& err, int line, const char* what)
{
    char* end = nullptr;
    const long v = std::strtol(t.c_str(), &end, 10);
    if (t.empty() || *end != '\0') err.fail(line, std::string("bad ") + what + " '" + t + "'");
    return v;
}

bool isKnownMethod(const std::string& m)
{
    return m == "dlib" || m == "dsm" || m == "hybrid" || m == "manual" || m == "truth" ||
           m == "none" || m == "interpolated";
}

}  // namespace

int LandmarkTrack::facesFound() const
{
    int n = 0;
    for (const auto& f : frames) n += f.hasFace() ? 1 : 0;
    return n;
}

std::string formatLandmarkText(const LandmarkTrack& track)
{
    std::string out;
    out.reserve(200 + track.frames.size() * 68 * 2 * 8);
    char buf[64];
    out += std::string(kMagic) + " " + std::to_string(kLandmarkFileVersion) + "\n";
    out += "scheme " + track.scheme + "\n";
    out += "clip " + (track.clip.empty() ? std::string("-") : track.clip) + "\n";
    out += "size " + std::to_string(track.width) + " " + std::to_string(track.height) + "\n";
    out += "fps " + std::to_string(track.fpsNum) + "/" + std::to_string(track.fpsDen) + "\n";
    out += "frames " + std::to_string(track.frames.size()) + "\n";
    out += "# frame time confidence method x0 y0 ... x67 y67 (pixels; method none = no face)\n";
    for (const auto& f : track.frames) {
        std::snprintf(buf, sizeof buf, "%d %.6f %.4f ", f.index, f.time, f.confidence);
        out += buf;
        out += f.method;
        for (int i = 0; i < kNumLandmarks; ++i) {
            for (int c = 0; c < 2; ++c) {
                const double v = f.points(i, c);
                if (std::isnan(v))
                    out += " nan";
                else {
                    std::snprintf(buf, sizeof buf, " %.3f", v);
                    out += buf;
                }
            }
        }
        out += '\n';
    }
    return out;
}

void writeLandmarkFile(const std::string& path, const LandmarkTrack& track)
{
    writeTextAtomically(path, formatLandmarkText(track));
}

LandmarkTrack parseLandmarkText(const std::string& text, const std::string& name)
{
    const LineError err(name);
    LandmarkTrack track;
    std::istringstream in(text);
    std::string line;
    int lineNo = 0;
    bool sawMagic = false;
    long declaredFrames = -1;
    while (std::getline(in, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        const auto t = tokens(line);
        if (t.empty() || t[0][0] == '#') continue;
        if (!sawMagic) {
            if (t[0] != kMagic) err.fail(lineNo, "not a hierface landmark file (first line must be '" +
                                                      std::string(kMagic) + " <version>')");
            if (t.size() != 2) err.fail(lineNo, "the header line needs a version number");
            const long v = parseInt(t[1], err, lineNo, "version");
            if (v != kLandmarkFileVersion)
                err.fail(lineNo, "landmark file version " + t[1] + " is not supported (this build reads version " +
                                     std::to_string(kLandmarkFileVersion) + ")");
            sawMagic = true;
            continue;
        }
        const std::string& key = t[0];
        const bool isFrame = (key[0] >= '0' && key[0] <= '9') || key[0] == '-';
        if (!isFrame) {
            if (key == "scheme") {
                if (t.size() != 2 || t[1] != "ibug68")
                    err.fail(lineNo, "only the ibug68 landmark scheme is supported");
                track.scheme = t[1];
            } else if (key == "clip") {
                if (t.size() < 2) err.fail(lineNo, "clip needs a name");
                track.clip = line.substr(line.find(t[1]));
            } else if (key == "size") {
                if (t.size() != 3) err.fail(lineNo, "size needs width and height");
                track.width = static_cast<int>(parseInt(t[1], err, lineNo, "width"));
                track.height = static_cast<int>(parseInt(t[2], err, lineNo, "height"));
                if (track.width < 0 || track.height < 0) err.fail(lineNo, "size must not be negative");
            } else if (key == "fps") {
                if (t.size() != 2 || t[1].find('/') == std::string::npos)
                    err.fail(lineNo, "fps needs a fraction such as 25/1");
                const auto slash = t[1].find('/');
                track.fpsNum = static_cast<int>(parseInt(t[1].substr(0, slash), err, lineNo, "fps"));
                track.fpsDen = static_cast<int>(parseInt(t[1].substr(slash + 1), err, lineNo, "fps"));
                if (track.fpsNum <= 0 || track.fpsDen <= 0) err.fail(lineNo, "fps must be positive");
            } else if (key == "frames") {
                if (t.size() != 2) err.fail(lineNo, "frames needs a count");
                declaredFrames = parseInt(t[1], err, lineNo, "frame count");
                if (declaredFrames < 0) err.fail(lineNo, "frame count must not be negative");
            } else {
                err.fail(lineNo, "unknown header key '" + key + "'");
            }
            continue;
        }
        const size_t expected = 4 + 2 * kNumLandmarks;
        if (t.size() != expected)
            err.fail(lineNo, "a frame line needs " + std::to_string(expected) + " fields, found " +
                                 std::to_string(t.size()));
        LandmarkFrame f;
        const long index = parseInt(t[0], err, lineNo, "frame number");
        if (index < 0) err.fail(lineNo, "frame numbers start at 0");
        if (!track.frames.empty() && index <= track.frames.back().index)
            err.fail(lineNo, "frame numbers must increase");
        f.index = static_cast<int>(index);
        f.time = parseNumber(t[1], err, lineNo, "time", false);
        if (!track.frames.empty() && f.time < track.frames.back().time)
            err.fail(lineNo, "times must not decrease");
        f.confidence = parseNumber(t[2], err, lineNo, "confidence", false);
        if (f.confidence < 0.0 || f.confidence > 1.0) err.fail(lineNo, "confidence must be within 0..1");
        f.method = t[3];
        if (!isKnownMethod(f.method)) err.fail(lineNo, "unknown method '" + f.method + "'");
        for (int i = 0; i < kNumLandmarks; ++i)
            for (int c = 0; c < 2; ++c)
                f.points(i, c) = parseNumber(t[4 + 2 * i + c], err, lineNo, "coordinate", true);
        if (f.hasFace() && !f.points.allFinite())
            err.fail(lineNo, "a frame with a face needs all 68 points (nan only with method none)");
        track.frames.push_back(std::move(f));
    }
    if (!sawMagic) throw FormatError(name + ": empty file, not a hierface landmark file");
    if (declaredFrames < 0) throw FormatError(name + ": the header has no 'frames' line");
    if (static_cast<long>(track.frames.size()) != declaredFrames)
        throw FormatError(name + ": the header announces " + std::to_string(declaredFrames) +
                          " frames but the file has " + std::to_string(track.frames.size()) +
                          " (truncated?)");
    return track;
}

LandmarkTrack readLandmarkFile(const std::string& path)
{
    return parseLandmarkText(readTextFile(path), path);
}

}  // namespace hf
