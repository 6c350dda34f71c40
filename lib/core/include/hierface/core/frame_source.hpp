// Decoded frames of a clip handed to library code that reads footage
// (tracking, fit checks): the caller decodes (the command line with the
// GStreamer media reader, which lib/ must not include; tests with images).
#pragma once

#include <opencv2/core.hpp>

namespace hf {

class FrameSource {
public:
    virtual ~FrameSource() = default;
    // The next frame (8-bit BGR) and its presentation time in seconds (any
    // value outside [0, 1e7) means "none"); false at the end. `corrupted`:
    // the decoder concealed the frame (grey garbage before a clip's first
    // key frame), so it holds no face.
    virtual bool next(cv::Mat& bgr, double& pts, bool& corrupted) = 0;
};

}  // namespace hf
