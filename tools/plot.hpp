// A small line-plot helper for the command-line tools (hierface analyse):
// one set of axes with lines, markers, horizontal reference lines, ticks,
// axis labels and a legend, drawn with OpenCV into a BGR image. Enough for
// diagnostic figures; not a general plotting library.
//
// Thread safety: free functions on caller-owned data; reentrant.
#pragma once

#include "hierface/png/png_writer.hpp"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace hf::cli::plot {

// A polyline through (x[k], y[k]); non-finite y values break the line, so a
// gap in the data is not drawn as a straight segment.
struct Line {
    std::string label;   // legend entry; empty = not in the legend
    std::vector<double> x, y;
    cv::Scalar colour{0, 0, 0};
    int thickness = 1;
};

enum class MarkerShape { Circle, Triangle, InvertedTriangle, Cross };

struct Markers {
    std::string label;
    std::vector<double> x, y;
    cv::Scalar colour{0, 0, 255};
    MarkerShape shape = MarkerShape::Circle;
    int size = 4;  // pixels (half width)
};

// A horizontal line across the whole axes, dashed, e.g. a threshold.
struct HLine {
    std::string label;
    double y = 0.0;
    cv::Scalar colour{128, 128, 128};
};

struct Axes {
    std::string title, xLabel, yLabel;
    std::vector<Line> lines;
    std::vector<Markers> markers;
    std::vector<HLine> hlines;
    // Data ranges; when lo >= hi the range is taken from the data (padded
    // and rounded to ticks).
    double xMin = 0, xMax = 0, yMin = 0, yMax = 0;
};

// The i-th of a fixed palette of distinguishable colours (BGR).
cv::Scalar paletteColour(int i);

// Tick positions for [lo, hi]: about `target` steps of 1, 2 or 5 × 10^n,
// every tick within the range. Requires finite lo < hi, target >= 1.
std::vector<double> niceTicks(double lo, double hi, int target = 6);

// Draws the axes into a white CV_8UC3 image of `size`.
// Requires size at least 160 × 120 (else hf::InvalidArgument).
cv::Mat draw(const Axes& axes, cv::Size size);

// Images stacked top to bottom, padded white on the right to the widest.
// Requires at least one image, all CV_8UC3.
cv::Mat stack(const std::vector<cv::Mat>& images);

// Figure output shared by the commands that write image folders.
// PNG, written atomically (temporary + rename) so a browser reloading
// index.html never sees half a file: lib/png's writer (libpng, not OpenCV's
// imgcodecs, see png_writer.hpp). Throws hf::IoError.
using hf::png::writePng;
// Creates `dir` when missing; throws hf::IoError naming it when it cannot
// be created or written.
void prepareOutputDir(const std::string& dir);
// Text with &, <, >, " escaped for HTML.
std::string htmlEscape(const std::string& text);

}  // namespace hf::cli::plot
