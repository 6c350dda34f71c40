// Articulation scores of a synthesised mouth against the real one (issue
// 20): does the synthetic mouth close for the bilabials (/b/, /p/, /m/)
// when the real one does, stay open where the real one is open, and reach
// the real mouth's widest openings? A correlation (opening r0) rewards a
// regression that averages closures away; these count events instead.
//
// Both trajectories are inner-lip gaps (px, the same frame: judge.hpp
// mouthOpening), one value per video frame (frame k at time k / fps), NaN
// where a frame is not scored. Levels are relative to the REAL clip's own
// range, so a speaker's resting gap and the tracker's offset drop out:
//   lo, hi   the 2nd and 98th percentiles of the real gap over the clip
//   level(x) = (x − lo) / (hi − lo)
// Events (word times from the GRID alignment, word_alignment.hpp):
//   window     the frames within ±windowFrames of a word's onset; for a
//              word whose bilabial is its LAST sound (the letter "m", /ɛm/)
//              around its end instead
//   real closure   a bilabial word's window where the real level reaches
//              closedLevel or below
//   reproduced the synthetic level reaches closedLevel in that window too
//              (judged against the REAL clip's lo/hi: a synthetic mouth
//              that only narrows has not closed)
//   open onset any word's onset window where the real level stays at or
//              above openLevel throughout (clearly open: the gap between
//              closedLevel and openLevel keeps borderline onsets out of
//              both counts)
//   false closure  the synthetic level reaches closedLevel in an open onset
//   wide opening   a word (not sil/sp) whose real peak level is at least
//              peakLevel
//   reached    the synthetic peak over the word (± windowFrames) is at
//              least peakReach × the real peak, both above lo
// Thresholds measured on the real dlib landmarks of the 225 GRID s1 train
// clips (docs/method.md §13): the real level's minimum in a bilabial
// onset's ±2-frame window is ≤ 0.3 for 91 % of the 223 onsets (≤ 0.4 for
// all but one), and the minimum falls at the word's aligned start or one
// frame after it for most; over the other words' onsets the minimum is
// spread over 0–1 (≤ 0.3 for 51 %, ≥ 0.5 for 33 %).
//
// Thread safety: pure functions and value types.
#pragma once

#include "hierface/core/word_alignment.hpp"

#include <string>
#include <vector>

namespace hf::eval {

struct TrajectoryScores;

struct ArticulationOptions {
    int windowFrames = 2;       // ± video frames around an onset (80 ms at 25 fps)
    double closedLevel = 0.3;   // level at or below which the lips are closed
    double openLevel = 0.5;     // level at or above which an onset is clearly open
    double peakLevel = 0.6;     // a word's real peak level that makes it a wide opening
    double peakReach = 0.8;     // fraction of the real peak (above lo) the synthetic one must reach
    void validate() const;      // hf::InvalidArgument unless 0 < closed < open <= 1, 0 < peak, 0 < reach <= 1, window >= 0
};

struct ArticulationScores {
    int realClosures = 0, reproducedClosures = 0;
    int openOnsets = 0, falseClosures = 0;
    int widePeaks = 0, peaksReached = 0;

    // NaN when the denominator is 0.
    double closureRate() const;       // reproducedClosures / realClosures
    double falseClosureRate() const;  // falseClosures / openOnsets
    double peakRate() const;          // peaksReached / widePeaks
    ArticulationScores& operator+=(const ArticulationScores& o);
};

// True for the GRID words whose first sound is bilabial (bin, blue, by,
// place, please, the letters b, p) or whose last sound is (the letter m);
// `atEnd` says which.
bool isBilabialWord(const std::string& word, bool* atEnd = nullptr);

// truth, synth: one gap per video frame (equal sizes; NaN = not scored).
// A clip whose real gap has no spread (hi − lo < 1e-9, or fewer than 3
// finite frames) scores nothing (all counts 0). Window frames outside the
// clip or NaN in either trajectory are skipped; a window with no frame
// left counts for nothing. Throws hf::InvalidArgument on unequal sizes,
// fps <= 0 or bad options.
ArticulationScores scoreArticulation(const std::vector<WordSegment>& words, double fps, const std::vector<double>& truth,
                                     const std::vector<double>& synth, const ArticulationOptions& options = {});

// The same from a trajectory's scores (openingTruth and openingSynthImage
// at openingFrames; frames up to `frames` − 1).
ArticulationScores scoreArticulation(const std::vector<WordSegment>& words, double fps, const TrajectoryScores& scores,
                                     int frames, const ArticulationOptions& options = {});

}  // namespace hf::eval
