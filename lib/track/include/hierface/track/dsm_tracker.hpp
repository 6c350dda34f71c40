// The thesis tracker (docs/method.md §1, thesis §4.3/§4.5): a modified
// downhill-simplex search per facial region over PDM shape parameters and
// pose, scored by the residual of a global profile model of r×r patches,
// started from the previous frame's solution and from k k-means shapes.
//
// Thread safety: DsmModel is immutable after training/loading and may be
// shared by many trackers; a DsmTracker keeps per-clip state and is used by
// one thread at a time.
#pragma once

#include "hierface/core/landmark_scheme.hpp"
#include "hierface/io/model_file_fwd.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace hf::track {

struct DsmOptions {
    int patchSize = 11;          // r: side of the square profile patches, px (odd)
    int starts = 3;              // k: k-means start shapes besides the previous frame
    int maxIterations = 200;     // Nelder–Mead iterations per start
    double shapeEnergy = 0.98;   // PDM variance kept per region
    double profileEnergy = 0.98; // profile-model variance kept per region
    // Regions tracked separately; their union must cover all 68 points.
    std::vector<std::string> regions = {"mouth", "eye_l", "eye_r", "nose", "jaw", "brow_l", "brow_r"};
    // Additions beyond the thesis (documented choices, all stored with the model):
    double smoothing = 1.0;      // σ (px) of a Gaussian pre-blur of every frame; 0 = none
    // Profiles are made zero-mean, unit-variance per region before the
    // model sees them, so slow lighting changes do not count as error.
    bool normaliseProfiles = true;
    // Initial simplex size, in pixels of point displacement per parameter
    // (shape modes and pose are scaled so one unit moves points ~1 px).
    double initialStep = 1.5;
    // A search stops when every simplex vertex is within this many pixels
    // (same units) of the best one and E agrees to 1 % of the region's
    // typical residual (E95, see TrackResult::confidence).
    double tolerance = 0.1;
    // PDM modes moving the points by less than this (px RMS at 1 s.d.) are
    // dropped: a rigid region (the nose) would otherwise get many modes of
    // pure labelling noise, and each mode is a search dimension.
    double minModeSd = 0.1;
    std::uint64_t seed = 1;      // k-means seed (equal seeds, equal models)
    // Throws hf::InvalidArgument naming the first bad field.
    void validate() const;
};

// Sizes of one region's trained models (for reports and `hierface inspect`).
struct DsmRegionInfo {
    std::string name;
    int points = 0;        // landmarks in the region
    int shapeModes = 0;    // PDM modes kept (search dimensions = shapeModes + 4)
    int profileModes = 0;  // profile-model modes kept
    int profileDims = 0;   // points · r²
    int starts = 0;        // k-means start shapes
    double residual95 = 0; // E95 of the confidence (see TrackResult)
};

// The trained tracker models of one speaker: per region a PDM, a profile
// model and the k-means start shapes. Stored in the model container as
// group /tracker.
class DsmModel {
public:
    // Trains from labelled frames (8-bit grey CV_8UC1, same size) and their
    // landmarks. Throws hf::InvalidArgument for bad options or frames,
    // hf::DataError when fewer than 5 frames are given or a region's
    // patches leave a frame.
    static DsmModel train(const std::vector<cv::Mat>& grayFrames, const std::vector<Landmarks>& shapes,
                          const DsmOptions& options);
    void save(io::ModelWriter& writer) const;   // replaces /tracker
    static DsmModel load(const io::ModelReader& reader);  // hf::FormatError on bad data

    const DsmOptions& options() const;
    int trainingFrames() const;
    bool empty() const;  // default-constructed, not trained or loaded
    std::vector<DsmRegionInfo> regionInfo() const;  // in options().regions order

    DsmModel();
    ~DsmModel();
    DsmModel(const DsmModel&);
    DsmModel& operator=(const DsmModel&);
    DsmModel(DsmModel&&) noexcept;
    DsmModel& operator=(DsmModel&&) noexcept;

    struct Data;  // per-region models; defined in lib/track/src
    const Data& data() const;

private:
    std::shared_ptr<const Data> data_;
};

struct RegionTrackResult {
    std::string name;
    double error = 0.0;       // profile residual E of the winning start
    double confidence = 0.0;  // 0..1, see TrackResult
    int winningStart = 0;     // 0 = previous frame, i = k-means shape i
    int evaluations = 0;      // E evaluations over all starts
};

struct TrackResult {
    Landmarks points;      // pixels in the frame
    double error = 0.0;    // summed profile residual E over regions
    // 0..1, from E relative to the training residuals: per region
    // 1 − ln(E / E95) / ln(100), clamped to [0, 1], with E95 the 95th
    // percentile of cross-validated residuals of the training frames at
    // their true landmarks (so 1 up to E95, 0 from 100·E95); overall the
    // minimum over regions.
    double confidence = 0;
    std::vector<RegionTrackResult> regions;  // in options().regions order
};

class DsmTracker {
public:
    // Requires a trained or loaded model (else hf::InvalidArgument).
    explicit DsmTracker(DsmModel model);
    // A tracker's per-clip state is its own: move it, do not copy it.
    DsmTracker(const DsmTracker&) = delete;
    DsmTracker& operator=(const DsmTracker&) = delete;
    DsmTracker(DsmTracker&&) noexcept = default;
    DsmTracker& operator=(DsmTracker&&) noexcept = default;
    // Tracks one 8-bit grey frame (CV_8UC1; else hf::InvalidArgument)
    // starting from `initial` (the previous frame's result, or a dlib
    // bootstrap shape after a reset). When `initial` is exactly the last
    // result, the search restarts from the stored parameters of that
    // solution rather than a refit of its points. Does not allocate per
    // objective evaluation.
    TrackResult track(const cv::Mat& gray, const Landmarks& initial);
    // Forgets the previous solution (call at a cut or a new clip).
    void reset();
    const DsmModel& model() const { return model_; }

private:
    DsmModel model_;
    struct State;
    std::shared_ptr<State> state_;
};

}  // namespace hf::track
