// What `hierface render` and `hierface resynth` share: one clip's landmarks
// per frame, and the MP4 they write (video in
// step with the clip's audio, at a quality that survives viewing).
//
// Thread safety: free functions and a writer helper used by one thread.
#pragma once

#include "hierface/core/corpus.hpp"
#include "hierface/core/landmark_scheme.hpp"
#include "hierface/gst/media_writer.hpp"
#include "hierface/model/speaker_model.hpp"

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

namespace hf::cli {

using gst::kDefaultVideoQuantizer;
using gst::FrameRate;
using gst::frameRateOf;

// The landmarks of every frame of `clip` (NaN rows = no face): from
// DIR/<id>.landmarks when `dir` is given (hf::IoError when absent), else the
// up-to-date cached file of `hierface track` (any method), else tracked now
// with dlib (`predictor`) and cached for next time.
std::vector<Landmarks> clipLandmarks(const ClipEntry& clip, const std::string& dir, const std::string& predictor);

// "WxH" with both positive and even (x264's 4:2:0 needs even sides); throws
// UsageError naming `option` otherwise.
cv::Size parseFrameSize(const std::string& text, const std::string& option);

// An MP4 (H.264 at constant quantiser `quantizer`, AAC) of `size` at `fps`
// frames/s, with a mono audio track at `sampleRate` when `audio` is not
// empty. Audio is fed as frames go out, so the muxer's queues stay short.
// Throws hf::IoError (unwritable path, missing encoder) like MediaWriter,
// hf::InvalidArgument for a quantiser outside 0..50.
class Mp4Output {
public:
    Mp4Output(const std::string& path, cv::Size size, FrameRate fps, int quantizer, std::vector<float> audio = {},
              int sampleRate = 0);

    // Appends one BGR frame of the configured size and the audio up to the
    // end of that frame.
    void write(const cv::Mat& bgr);
    // Writes the audio left (when it is longer than the video), finishes
    // and renames the file into place.
    void finish();

    long frames() const { return frames_; }

private:
    void feedAudioUntil(std::size_t sample);

    gst::MediaWriter writer_;
    std::vector<float> audio_;
    FrameRate fps_;
    int rate_;
    std::size_t audioDone_ = 0;
    long frames_ = 0;
};

}  // namespace hf::cli
