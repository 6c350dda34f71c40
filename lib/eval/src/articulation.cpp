#include "hierface/eval/articulation.hpp"

#include "hierface/core/error.hpp"
#include "hierface/eval/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hf::eval {

void ArticulationOptions::validate() const
{
    if (windowFrames < 0 || !(closedLevel > 0.0) || !(closedLevel < openLevel) || !(openLevel <= 1.0) ||
        !(peakLevel > 0.0) || !(peakReach > 0.0) || !(peakReach <= 1.0))
        throw InvalidArgument("Articulation options need window >= 0, 0 < closed < open <= 1, peak > 0 and 0 < reach <= 1.");
}

namespace {
double ratio(int a, int b) { return b > 0 ? double(a) / double(b) : std::numeric_limits<double>::quiet_NaN(); }

// Linear-interpolated percentile of the finite values (q in [0, 1]).
double percentile(std::vector<double> v, double q)
{
    std::sort(v.begin(), v.end());
    const double pos = q * double(v.size() - 1);
    const size_t i = static_cast<size_t>(std::floor(pos));
    const double w = pos - double(i);
    return i + 1 < v.size() ? (1.0 - w) * v[i] + w * v[i + 1] : v.back();
}

// Min and max level over frames [a, b] finite in both series; false when none.
struct Extent {
    double truthMin = INFINITY, truthMax = -INFINITY, synthMin = INFINITY, synthMax = -INFINITY;
    bool any = false;
};
Extent extent(const std::vector<double>& truth, const std::vector<double>& synth, int a, int b)
{
    Extent e;
    const int n = static_cast<int>(truth.size());
    for (int k = std::max(a, 0); k <= std::min(b, n - 1); ++k) {
        const double t = truth[static_cast<size_t>(k)], s = synth[static_cast<size_t>(k)];
        if (!std::isfinite(t) || !std::isfinite(s)) continue;
        e.any = true;
        e.truthMin = std::min(e.truthMin, t), e.truthMax = std::max(e.truthMax, t);
        e.synthMin = std::min(e.synthMin, s), e.synthMax = std::max(e.synthMax, s);
    }
    return e;
}
}  // namespace

double ArticulationScores::closureRate() const { return ratio(reproducedClosures, realClosures); }
double ArticulationScores::falseClosureRate() const { return ratio(falseClosures, openOnsets); }
double ArticulationScores::peakRate() const { return ratio(peaksReached, widePeaks); }

ArticulationScores& ArticulationScores::operator+=(const ArticulationScores& o)
{
    realClosures += o.realClosures, reproducedClosures += o.reproducedClosures;
    openOnsets += o.openOnsets, falseClosures += o.falseClosures;
    widePeaks += o.widePeaks, peaksReached += o.peaksReached;
    return *this;
}

bool isBilabialWord(const std::string& word, bool* atEnd)
{
    // GRID s1's vocabulary: the commands, colours, prepositions, letters,
    // digits and adverbs that hold a /b/, /p/ or /m/ at an edge. "m" is said
    // /ɛm/: its closure ends the word. (No GRID digit or adverb has one.)
    static const char* onset[] = {"bin", "blue", "by", "place", "please", "b", "p"};
    if (atEnd) *atEnd = false;
    for (const char* w : onset)
        if (word == w) return true;
    if (word == "m") {
        if (atEnd) *atEnd = true;
        return true;
    }
    return false;
}

ArticulationScores scoreArticulation(const std::vector<WordSegment>& words, double fps, const std::vector<double>& truth,
                                     const std::vector<double>& synth, const ArticulationOptions& o)
{
    o.validate();
    if (!(fps > 0.0)) throw InvalidArgument("scoreArticulation: fps must be > 0.");
    if (truth.size() != synth.size())
        throw InvalidArgument("scoreArticulation: " + std::to_string(truth.size()) + " real and " +
                              std::to_string(synth.size()) + " synthetic frames.");
    ArticulationScores s;
    std::vector<double> finite;
    for (double x : truth)
        if (std::isfinite(x)) finite.push_back(x);
    if (finite.size() < 3) return s;
    const double lo = percentile(finite, 0.02), hi = percentile(finite, 0.98);
    if (!(hi - lo >= 1e-9)) return s;
    auto level = [&](double x) { return (x - lo) / (hi - lo); };
    auto frameAt = [&](double seconds) { return static_cast<int>(std::lround(seconds * fps)); };

    for (const WordSegment& w : words) {
        if (w.word == "sil" || w.word == "sp") continue;
        bool atEnd = false;
        const bool bilabial = isBilabialWord(w.word, &atEnd);
        // The bilabial's window (its onset, or the end of "m").
        if (bilabial) {
            const int at = frameAt(atEnd ? w.end : w.start);
            const Extent e = extent(truth, synth, at - o.windowFrames, at + o.windowFrames);
            if (e.any && level(e.truthMin) <= o.closedLevel) {
                ++s.realClosures;
                s.reproducedClosures += level(e.synthMin) <= o.closedLevel;
            }
        }
        // Every word's onset, the bilabial ones included when their real
        // mouth stayed open there.
        const int on = frameAt(w.start);
        const Extent onset = extent(truth, synth, on - o.windowFrames, on + o.windowFrames);
        if (onset.any && level(onset.truthMin) >= o.openLevel) {
            ++s.openOnsets;
            s.falseClosures += level(onset.synthMin) <= o.closedLevel;
        }
        // Wide openings: the real peak inside the word, the synthetic one
        // allowed the same window's slack in time.
        const Extent inWord = extent(truth, synth, frameAt(w.start), frameAt(w.end) - 1);
        if (inWord.any && level(inWord.truthMax) >= o.peakLevel) {
            ++s.widePeaks;
            const Extent around = extent(truth, synth, frameAt(w.start) - o.windowFrames, frameAt(w.end) - 1 + o.windowFrames);
            s.peaksReached += around.synthMax - lo >= o.peakReach * (inWord.truthMax - lo);
        }
    }
    return s;
}

ArticulationScores scoreArticulation(const std::vector<WordSegment>& words, double fps, const TrajectoryScores& sc,
                                     int frames, const ArticulationOptions& o)
{
    if (sc.openingFrames.size() != sc.openingTruth.size() || sc.openingSynthImage.size() != sc.openingTruth.size())
        throw InvalidArgument("scoreArticulation: the trajectory scores' opening series differ in length.");
    std::vector<double> truth(static_cast<size_t>(std::max(frames, 0)), std::nan("")), synth = truth;
    for (size_t i = 0; i < sc.openingFrames.size(); ++i) {
        const int k = sc.openingFrames[i];
        if (k < 0 || k >= frames) continue;
        truth[static_cast<size_t>(k)] = sc.openingTruth[i];
        synth[static_cast<size_t>(k)] = sc.openingSynthImage[i];
    }
    return scoreArticulation(words, fps, truth, synth, o);
}

}  // namespace hf::eval
