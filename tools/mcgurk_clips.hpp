// The media side of `hierface mcgurk stimuli`: reading a span of footage,
// building a clip's dubbed sound from the plan (hierface/eval/mcgurk_stimuli.hpp),
// and encoding it at each stimulus size.
//
// Odd sizes: the thesis's 72x75 and 361x289 cannot be encoded as 4:2:0
// H.264, which needs even sides. The picture is scaled and cropped to the
// exact size of the label, then padded by repeating its last column and/or
// row to the next even size (72x76, 362x290), so the face keeps the
// condition's scale and the file's extra line is a copy of its neighbour.
#pragma once

#include "hierface/eval/mcgurk_stimuli.hpp"
#include "hierface/gst/media_writer.hpp"

#include <opencv2/core.hpp>

#include <functional>
#include <string>
#include <vector>

namespace hf::cli {

struct StimulusSize {
    std::string label;  // "WxH", the size condition
    cv::Size size;      // W x H
    cv::Size encoded;   // rounded up to even sides
};

// "72x75,361x289,720x576": comma-separated WxH sizes, positive, no
// duplicates; throws UsageError naming `option` otherwise.
std::vector<StimulusSize> parseStimulusSizes(const std::string& list, const std::string& option);

// `frame` scaled to cover size.size, centre-cropped to it and padded to
// size.encoded (see the top of the file).
cv::Mat fitFrame(const cv::Mat& frame, const StimulusSize& size);

struct Footage {
    std::vector<cv::Mat> frames;  // BGR
    gst::FrameRate fps;
};

// The frames of `video` whose timestamps fall in [from, to) seconds (with
// half a frame's tolerance). Throws hf::DataError when there are none.
Footage readFootage(const std::string& video, double from, double to);

// The sound of a clip `seconds` long at `rate`: the audio word of `cut`
// taken from `sentence` (its whole audio at `rate`), placed at the clip's
// onset with the plan's fades, silent elsewhere.
std::vector<float> dubbedAudio(const eval::mcgurk::TupleCut& cut, const eval::mcgurk::CutOptions& options,
                               const std::vector<float>& sentence, int rate, double seconds);

// Encodes `footage` with `audio` (mono at `rate`) once per size, to
// pathOf(size), fading from and to black over `fadeSeconds` at each end.
void writeStimulusClips(const Footage& footage, const std::vector<float>& audio, int rate,
                        const std::vector<StimulusSize>& sizes, double fadeSeconds, int quantizer,
                        const std::function<std::string(const StimulusSize&)>& pathOf);

}  // namespace hf::cli
