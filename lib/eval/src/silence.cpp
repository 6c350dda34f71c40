#include "hierface/eval/silence.hpp"

#include "hierface/core/error.hpp"

#include <cmath>

namespace hf::eval {

double SilenceScores::sdRatio() const { return frames > 0 && truthSd > 0.0 ? synthSd / truthSd : std::nan(""); }
double SilenceScores::meanOffset() const
{
    return frames > 0 && truthSd > 0.0 ? std::abs(synthMean - truthMean) / truthSd : std::nan("");
}

void SilenceAccumulator::add(const std::vector<double>& openingSynth, const std::vector<double>& openingTruth,
                             const std::vector<int>& frames, const std::vector<bool>& still)
{
    if (openingSynth.size() != frames.size() || openingTruth.size() != frames.size())
        throw InvalidArgument("The opening series and their frame numbers differ in length.");
    for (size_t k = 0; k < frames.size(); ++k)
        if (frames[k] >= 0 && static_cast<size_t>(frames[k]) < still.size() && still[static_cast<size_t>(frames[k])] &&
            std::isfinite(openingSynth[k]) && std::isfinite(openingTruth[k])) {
            synth_.push_back(openingSynth[k]);
            truth_.push_back(openingTruth[k]);
        }
}

void SilenceAccumulator::merge(const SilenceAccumulator& other)
{
    synth_.insert(synth_.end(), other.synth_.begin(), other.synth_.end());
    truth_.insert(truth_.end(), other.truth_.begin(), other.truth_.end());
}

namespace {
void meanSd(const std::vector<double>& v, double& mean, double& sd)
{
    double s = 0, ss = 0;
    for (double x : v) s += x;
    mean = s / double(v.size());
    for (double x : v) ss += (x - mean) * (x - mean);
    sd = v.size() > 1 ? std::sqrt(ss / double(v.size() - 1)) : 0.0;
}
}  // namespace

SilenceScores SilenceAccumulator::result() const
{
    SilenceScores s;
    s.frames = static_cast<int>(synth_.size());
    if (s.frames == 0) return s;
    meanSd(synth_, s.synthMean, s.synthSd);
    meanSd(truth_, s.truthMean, s.truthSd);
    return s;
}

}  // namespace hf::eval
