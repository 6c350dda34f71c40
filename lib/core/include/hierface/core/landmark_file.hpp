// Per-clip landmark files: the plain-text, human-editable record of where
// the 68 points are in every frame of a clip (docs/file-formats.md).
//
//   hierface-landmarks 1
//   scheme ibug68
//   clip bbaf2n.mpg
//   size 360 288
//   fps 25/1
//   frames 75
//   # frame time confidence method x0 y0 ... x67 y67
//   0 0.000000 0.9812 dlib 101.25 140.50 ...
//   1 0.040000 0 none nan nan ...
//
// One line per frame; method "none" marks a frame without a face. Lines
// starting with '#' are comments. A person may edit coordinates and set
// the method to "manual"; readers keep whatever method a line names.
#pragma once

#include "hierface/core/landmark_scheme.hpp"

#include <limits>
#include <string>
#include <vector>

namespace hf {

constexpr int kLandmarkFileVersion = 1;

struct LandmarkFrame {
    int index = 0;             // frame number in the clip, 0-based
    double time = 0.0;         // presentation time in seconds
    double confidence = 0.0;   // 0 (no face / lost) .. 1 (certain)
    std::string method = "none";  // dlib, dsm, hybrid, manual, truth, none
    Landmarks points = Landmarks::Constant(std::numeric_limits<double>::quiet_NaN());

    bool hasFace() const { return method != "none"; }
};

struct LandmarkTrack {
    std::string clip;          // clip file name the landmarks belong to
    std::string scheme = "ibug68";
    int width = 0;             // frame size in pixels
    int height = 0;
    int fpsNum = 25;           // frame rate as a fraction
    int fpsDen = 1;
    std::vector<LandmarkFrame> frames;

    int facesFound() const;
};

// Writes atomically (temp file + rename). Throws hf::IoError.
void writeLandmarkFile(const std::string& path, const LandmarkTrack& track);

// Throws hf::IoError (cannot open) or hf::FormatError naming the path and
// line (foreign file, unknown version, truncated, bad numbers, frame count
// that disagrees with the header, non-increasing frames).
LandmarkTrack readLandmarkFile(const std::string& path);

// Parses the text of a landmark file; `name` is used in messages.
LandmarkTrack parseLandmarkText(const std::string& text, const std::string& name);
std::string formatLandmarkText(const LandmarkTrack& track);

}  // namespace hf
