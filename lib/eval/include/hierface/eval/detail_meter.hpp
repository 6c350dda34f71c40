// How a synthetic video's picture compares with the original's, frame by
// frame over the same boxes (issue 12): sharpness and flicker.
//
//   sharpness = mean_t V(synth_t, box_t) / mean_t V(truth_t, box_t)
//     V = variance of the Laplacian of the grey box (sharpness.hpp); box_t
//     around TRUTH's landmarks of frame t (mouth 48–67, inner face 17–67,
//     padded 20 %), so both sides are measured on the same pixels. The
//     ratio of the frame means, not the mean of per-frame ratios: a frame
//     whose original happens to be flat must not dominate.
//   flicker = mean over still pairs of F(synth) / the same of F(truth)
//     F = mean |grey_t − grey_{t−1}| over box_t (mouth), for consecutive
//     frames t−1, t both inside a still stretch (GRID "sil", 2 frames in
//     from each edge, stillFrames below): what changes when nothing should.
//
// Frames where TRUTH has no face are skipped (and break a still pair).
//
// Thread safety: one meter per pair; not shared between threads.
#pragma once

#include "hierface/core/landmark_scheme.hpp"
#include "hierface/core/word_alignment.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace hf::eval {

// Frames 0..frames−1 that lie wholly inside a "sil" segment (frame i spans
// [i/fps, (i+1)/fps)) and at least `inset` frames from that segment's first
// and last such frame. Requires fps > 0, frames >= 0, inset >= 0.
std::vector<bool> stillFrames(const std::vector<WordSegment>& words, double fps, int frames, int inset = 2);

struct DetailResult {
    int frames = 0;                 // frames measured (TRUTH has a face)
    double sharpMouth = 0.0;        // NaN when undefined (no frame, flat original)
    double sharpFace = 0.0;
    int stillPairs = 0;             // consecutive still pairs measured
    double flicker = 0.0;           // NaN without still pairs or with a static original
    // The means behind the ratios.
    double truthMouthVar = 0.0, synthMouthVar = 0.0, truthFaceVar = 0.0, synthFaceVar = 0.0;
    double truthChange = 0.0, synthChange = 0.0;  // mean |Δ grey| per still pair
};

class DetailMeter {
public:
    // still[t]: frame t is in a still stretch (empty: no flicker measure).
    explicit DetailMeter(std::vector<bool> still = {});

    // The next frame of both videos (CV_8UC3 BGR, equal sizes, else
    // hf::InvalidArgument) and TRUTH's landmarks for it (NaN: no face).
    void add(const cv::Mat& truthBgr, const cv::Mat& synthBgr, const Landmarks& truthPoints);

    DetailResult result() const;

private:
    std::vector<bool> still_;
    int index_ = 0;
    bool prevUsable_ = false;  // the previous frame was measured
    cv::Mat truthGrey_, synthGrey_, prevTruth_, prevSynth_;
    double sumTruthMouth_ = 0, sumSynthMouth_ = 0, sumTruthFace_ = 0, sumSynthFace_ = 0;
    int frames_ = 0;
    double sumTruthChange_ = 0, sumSynthChange_ = 0;
    int pairs_ = 0;
};

}  // namespace hf::eval
