// `hierface build`, the library part: trains every node of a layout from
// clips and their landmark tracks (docs/method.md §2–§6).
//
// Memory: frames are decoded once; each node's shape-free BGR patches are
// spilled to a scratch file (8-bit) and read back block by block, so the
// texture PCAs (BlockPcaBuilder: Turk–Pentland blocks + eigenspace merging)
// never hold frames × pixels in memory.
//
// Thread safety: one build per ModelBuilder; nodes are trained in parallel
// on `threads` worker threads internally.
#pragma once

#include "hierface/core/landmark_file.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/model/detail_builder.hpp"
#include "hierface/model/speaker_model.hpp"
#include "hierface/shape/piecewise_affine.hpp"

#include <opencv2/core.hpp>

#include <functional>
#include <string>
#include <vector>

namespace hf::model {

// Delivers the frames of the training clips in order. The CLI wraps the
// GStreamer media reader; tests wrap synthetic frames.
class FrameSource {
public:
    virtual ~FrameSource() = default;
    // Starts clip `index` (0-based, in the order given to build()).
    // Throws hf::IoError / hf::DataError when it cannot be read.
    virtual void open(int index) = 0;
    // Next BGR frame (CV_8UC3) of the open clip; false at its end.
    virtual bool next(cv::Mat& bgr) = 0;
};

struct TrainingClip {
    std::string id;
    LandmarkTrack track;   // one entry per frame; frames without a face are skipped
};

struct BuildOptions {
    std::string layout = "model2";     // builtin name or layout file
    double energy = 0.98;              // variance kept by every PCA
    int blockSize = 1000;              // texture PCA block (docs/method.md §6)
    int maxWorkingModes = 400;         // running-model cap between merges
    double workingEnergy = 0.9995;     // running-model truncation
    int threads = 2;                   // node-level parallelism
    std::string scratchDir;            // spill files ("" = system temp)
    double minConfidence = 0.0;        // frames below are skipped
    // How each training frame is read into the nodes' shape-free frames:
    // the model's textures (and so every render) can hold no more detail
    // than this first resampling keeps.
    shape::Interpolation sampling = shape::Interpolation::Cubic;
    // Detail layers built from the training patches themselves (no second
    // decoding); every node named must be in the layout (else
    // hf::InvalidArgument from buildSpeakerModel, before any work).
    std::vector<DetailRequest> detail;
    void validate() const;             // hf::InvalidArgument naming the field
};

struct StageTime {
    std::string stage;
    double seconds = 0.0;
};

struct BuildReport {
    std::int64_t framesUsed = 0, framesSkipped = 0, framesNoFace = 0;
    std::vector<StageTime> stages;
    std::vector<std::string> warnings;   // e.g. landmark file shorter than its clip
};

// Trains the model. Progress is reported per stage with the stage name as
// the detail ("shapes", "textures", "pca node", ...).
// Throws hf::DataError when too few frames remain (fewer than 2 per node,
// or fewer than the modes the energy needs), with a message naming why.
SpeakerModel buildSpeakerModel(const std::vector<TrainingClip>& clips, FrameSource& frames,
                               const BuildOptions& options, const Progress& progress = {},
                               BuildReport* report = nullptr);

}  // namespace hf::model
