#include "hierface/eval/silence.hpp"

#include "hierface/core/error.hpp"
#include "hierface/stats/summary.hpp"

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

SilenceScores SilenceAccumulator::result() const
{
    SilenceScores s;
    s.frames = static_cast<int>(synth_.size());
    if (s.frames == 0) return s;
    const stats::Summary synth = stats::summarise(synth_), truth = stats::summarise(truth_);
    s.synthMean = synth.mean, s.synthSd = synth.sd;
    s.truthMean = truth.mean, s.truthSd = truth.sd;
    return s;
}

}  // namespace hf::eval
