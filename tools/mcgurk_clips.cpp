#include "mcgurk_clips.hpp"

#include "cli.hpp"
#include "video_output.hpp"

#include "hierface/core/error.hpp"
#include "hierface/gst/media_reader.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

namespace hf::cli {

std::vector<StimulusSize> parseStimulusSizes(const std::string& list, const std::string& option)
{
    std::vector<StimulusSize> sizes;
    std::stringstream in(list);
    for (std::string item; std::getline(in, item, ',');) {
        int w = 0, h = 0;
        char x = 0, rest = 0;
        std::istringstream f(item);
        if (!(f >> w >> x >> h) || x != 'x' || (f >> rest) || w <= 0 || h <= 0)
            throw UsageError("--" + option + " takes sizes WxH separated by commas, not '" + item + "'");
        const std::string label = std::to_string(w) + "x" + std::to_string(h);
        for (const StimulusSize& s : sizes)
            if (s.label == label) throw UsageError("--" + option + " lists " + label + " twice");
        sizes.push_back({label, {w, h}, {w + w % 2, h + h % 2}});
    }
    if (sizes.empty()) throw UsageError("--" + option + " lists no size");
    return sizes;
}

cv::Mat fitFrame(const cv::Mat& frame, const StimulusSize& size)
{
    // Cover, then crop the middle: the thesis's sizes do not all share the
    // footage's aspect (72x75 is nearly square), and a face centred in the
    // frame stays whole while bars would shrink it.
    const double s = std::max(double(size.size.width) / frame.cols, double(size.size.height) / frame.rows);
    const cv::Size scaled(std::max(size.size.width, int(std::lround(frame.cols * s))),
                          std::max(size.size.height, int(std::lround(frame.rows * s))));
    cv::Mat resized;
    cv::resize(frame, resized, scaled, 0, 0, s < 1 ? cv::INTER_AREA : cv::INTER_CUBIC);
    const cv::Rect crop((scaled.width - size.size.width) / 2, (scaled.height - size.size.height) / 2,
                        size.size.width, size.size.height);
    cv::Mat out;
    cv::copyMakeBorder(resized(crop), out, 0, size.encoded.height - size.size.height, 0,
                       size.encoded.width - size.size.width, cv::BORDER_REPLICATE);
    return out;
}

Footage readFootage(const std::string& video, double from, double to)
{
    gst::VideoReader reader(video);
    Footage f;
    f.fps = frameRateOf(reader.fps());
    const double half = 0.5 / f.fps.value();
    cv::Mat frame;
    double pts = 0;
    while (reader.next(frame, pts)) {
        if (pts >= to - half) break;
        if (pts >= from - half) f.frames.push_back(frame.clone());
    }
    if (f.frames.empty())
        throw DataError(video + ": no frame between " + std::to_string(from) + " s and " + std::to_string(to) +
                        " s (is the word alignment of another clip?).");
    return f;
}

std::vector<float> dubbedAudio(const eval::mcgurk::TupleCut& cut, const eval::mcgurk::CutOptions& options,
                               const std::vector<float>& sentence, int rate, double seconds)
{
    std::vector<float> out(size_t(std::lround(seconds * rate)), 0.0f);
    for (size_t i = 0; i < out.size(); ++i) {
        // Clip time i/rate shows the video at its onset offset; the audio
        // sentence is read at the same offset from its word's onset.
        const double t = cut.audio.start + (double(i) / rate - cut.onset);
        const double gain = eval::mcgurk::audioGain(cut, t, options);
        const long k = std::lround(t * rate);
        if (gain > 0 && k >= 0 && k < long(sentence.size())) out[i] = float(gain * sentence[size_t(k)]);
    }
    return out;
}

void writeStimulusClips(const Footage& footage, const std::vector<float>& audio, int rate,
                        const std::vector<StimulusSize>& sizes, double fadeSeconds, int quantizer,
                        const std::function<std::string(const StimulusSize&)>& pathOf)
{
    const double fps = footage.fps.value();
    const double length = double(footage.frames.size()) / fps;
    for (const StimulusSize& s : sizes) {
        Mp4Output out(pathOf(s), s.encoded, footage.fps, quantizer, audio, rate);
        for (size_t k = 0; k < footage.frames.size(); ++k) {
            cv::Mat frame = fitFrame(footage.frames[k], s);
            if (fadeSeconds > 0) {
                const double mid = (double(k) + 0.5) / fps;
                const double gain = std::min({1.0, mid / fadeSeconds, (length - mid) / fadeSeconds});
                if (gain < 1) frame.convertTo(frame, -1, std::max(0.0, gain));
            }
            out.write(frame);
        }
        out.finish();
    }
}

}  // namespace hf::cli
