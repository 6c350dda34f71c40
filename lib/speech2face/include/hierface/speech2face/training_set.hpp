// The paired training data of speech-driven synthesis (thesis §5.2, §7;
// docs/method.md §8, §9): for every training sentence, its speech vectors
// and the appearance parameters c of the speech-driven nodes, both at the
// speech rate (50 Hz).
//
// Video gives c at 25 Hz; speech frame j starts at j/50 s, which is also
// the PTS the synthesis gives its output frame j, so c is interpolated
// linearly at t = j/50 s (video frame index j·fps/50). Pairing by start
// time keeps training and rendering consistent: hierrecon samples the
// synthesised 50 Hz stream at each video frame's PTS, so a trajectory
// trained this way renders with no lag of its own. Frames whose
// surrounding video frames have no face (NaN rows) are invalid and take
// no part in training.
//
// Thread safety: value types and pure functions.
#pragma once

#include "hierface/stats/pca.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace hf::model {
class SpeakerModel;
}

namespace hf::speech2face {

struct Utterance {
    std::string id;
    Eigen::MatrixXd speech;      // T × S: speech vectors, one row per 20 ms frame
    Eigen::MatrixXd appearance;  // T × d: c of the speech-driven nodes (NaN rows: invalid)

    int frames() const { return static_cast<int>(speech.rows()); }
    bool valid(int t) const { return appearance.row(t).allFinite() && speech.row(t).allFinite(); }
};

// c of one clip at `fps` (rows = video frames; NaN rows where the frame has
// no face) sampled at `frames` speech-frame times t_j = j / speechRate.
// Rows beyond the last video frame hold the last frame's values when it is
// within one video frame, else NaN. A row is NaN when either neighbour is.
// Requires fps > 0, speechRate > 0, frames >= 0 (else hf::InvalidArgument).
Eigen::MatrixXd resampleToSpeechRate(const Eigen::MatrixXd& videoParams, double fps, int frames,
                                     double speechRate = 50.0);

// The training c of `nodes` (concatenated, in the given order) for every
// training clip of the model, at the video rate: one matrix per
// model.corpus.clipIds entry, clipFrames rows, NaN rows for frames the
// model skipped (no face). Requires valid node indices.
std::vector<Eigen::MatrixXd> appearanceByClip(const model::SpeakerModel& model, const std::vector<int>& nodes);

// All valid frames of all utterances stacked: rows = frames. `where`
// receives (utterance, frame) for each row when not null.
struct FrameIndex {
    int utterance = 0, frame = 0;
};
void stackValidFrames(const std::vector<Utterance>& utterances, Eigen::MatrixXd* speech, Eigen::MatrixXd* appearance,
                      std::vector<FrameIndex>* where = nullptr);

// The runs of consecutive frames of one utterance in `where` (as
// stackValidFrames gives it): the sequences an HMM is fitted on, since a
// frame without speech or face breaks the chain. Each run is [start,
// start + length) of the stacked rows, in order; together they cover all.
struct FrameRun {
    Eigen::Index start = 0, length = 0;
};
std::vector<FrameRun> consecutiveRuns(const std::vector<FrameIndex>& where);

// The same for a model's training: throws hf::DataError naming `model`
// when fewer than `minFrames` valid frames are left.
struct TrainingFrames {
    Eigen::MatrixXd speech, appearance;  // rows = frames
    std::vector<FrameIndex> where;
};
TrainingFrames trainingFrames(const std::vector<Utterance>& utterances, int minFrames, const std::string& model);

// The PCA of appearance rows (frames × d) keeping `energy` of the variance:
// the energy-truncated c the HMCM's HMM and the SAM's GMM are fitted on.
stats::PcaModel appearanceTruncation(const Eigen::MatrixXd& appearance, double energy);

}  // namespace hf::speech2face
