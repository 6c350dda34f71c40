#include "hierface/eval/detail_meter.hpp"

#include "hierface/core/error.hpp"
#include "hierface/eval/sharpness.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hf::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double ratio(double num, double den)
{
    return den > 0 ? num / den : kNaN;
}

}  // namespace

std::vector<bool> stillFrames(const std::vector<WordSegment>& words, double fps, int frames, int inset)
{
    if (!(fps > 0) || frames < 0 || inset < 0) throw InvalidArgument("stillFrames: fps must be > 0, frames and inset >= 0.");
    std::vector<bool> still(static_cast<size_t>(frames), false);
    for (const auto& w : words) {
        if (w.word != "sil") continue;
        // Frames wholly inside [start, end): first i with i/fps >= start,
        // last i with (i+1)/fps <= end (a tolerance for the tick rounding).
        const int first = static_cast<int>(std::ceil(w.start * fps - 1e-6)) + inset;
        const int last = static_cast<int>(std::floor(w.end * fps + 1e-6)) - 1 - inset;
        for (int i = std::max(first, 0); i <= std::min(last, frames - 1); ++i) still[static_cast<size_t>(i)] = true;
    }
    return still;
}

DetailMeter::DetailMeter(std::vector<bool> still) : still_(std::move(still)) {}

void DetailMeter::add(const cv::Mat& truthBgr, const cv::Mat& synthBgr, const Landmarks& truthPoints)
{
    if (truthBgr.type() != CV_8UC3 || synthBgr.type() != CV_8UC3 || truthBgr.size() != synthBgr.size())
        throw InvalidArgument("DetailMeter needs two 8-bit BGR frames of one size.");
    const int t = index_++;
    const cv::Size size = truthBgr.size();
    const cv::Rect mouth = landmarkBox(truthPoints, kMouthFirst, kMouthLast, kBoxPad, size);
    const cv::Rect face = landmarkBox(truthPoints, kInnerFaceFirst, kInnerFaceLast, kBoxPad, size);
    if (mouth.empty() || face.empty()) {
        prevUsable_ = false;
        return;
    }
    cv::cvtColor(truthBgr, truthGrey_, cv::COLOR_BGR2GRAY);
    cv::cvtColor(synthBgr, synthGrey_, cv::COLOR_BGR2GRAY);
    sumTruthMouth_ += laplacianVariance(truthGrey_, mouth);
    sumSynthMouth_ += laplacianVariance(synthGrey_, mouth);
    sumTruthFace_ += laplacianVariance(truthGrey_, face);
    sumSynthFace_ += laplacianVariance(synthGrey_, face);
    ++frames_;
    const auto isStill = [&](int i) { return i >= 0 && static_cast<size_t>(i) < still_.size() && still_[static_cast<size_t>(i)]; };
    if (prevUsable_ && isStill(t) && isStill(t - 1) && prevTruth_.size() == size) {
        sumTruthChange_ += cv::norm(truthGrey_(mouth), prevTruth_(mouth), cv::NORM_L1) / mouth.area();
        sumSynthChange_ += cv::norm(synthGrey_(mouth), prevSynth_(mouth), cv::NORM_L1) / mouth.area();
        ++pairs_;
    }
    std::swap(prevTruth_, truthGrey_);
    std::swap(prevSynth_, synthGrey_);
    prevUsable_ = true;
}

DetailResult DetailMeter::result() const
{
    DetailResult r;
    r.frames = frames_;
    r.stillPairs = pairs_;
    const double n = std::max(frames_, 1), m = std::max(pairs_, 1);
    r.truthMouthVar = sumTruthMouth_ / n;
    r.synthMouthVar = sumSynthMouth_ / n;
    r.truthFaceVar = sumTruthFace_ / n;
    r.synthFaceVar = sumSynthFace_ / n;
    r.truthChange = sumTruthChange_ / m;
    r.synthChange = sumSynthChange_ / m;
    r.sharpMouth = frames_ ? ratio(r.synthMouthVar, r.truthMouthVar) : kNaN;
    r.sharpFace = frames_ ? ratio(r.synthFaceVar, r.truthFaceVar) : kNaN;
    r.flicker = pairs_ ? ratio(r.synthChange, r.truthChange) : kNaN;
    return r;
}

}  // namespace hf::eval
