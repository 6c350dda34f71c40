// The speech model of docs/method.md §7: how speech features are computed (MFCC
// options and cepstral mean normalisation) together with the one PCA of
// those features shared by the whole hierarchy, m = m̄ + M b_m.
//
// Optionally each coefficient is first divided by its training s.d.
// ("standardised" PCA, on the correlation matrix): without it c0 (log
// energy), whose variance dwarfs the others', takes most of the retained
// modes and the model hears mostly loudness.
//
// It is stored in the model container (hf::io) as group "/speech":
//   datasets  mean (D), basis (D × k), eigenvalues (k), scale (D, version 2:
//             the per-coefficient factor applied before the PCA; version 1
//             files have none and mean 1)
//   attributes version (3), totalVariance, count, cmn ("none" | "utterance"
//              | "running"), cvn (version 3: the same names, cvn.hpp; older
//              files have none and read as "none"), cmnWindowFrames (the
//              window of running CMN and CVN), and one per MfccOptions field
//              (sampleRate, frameLengthMs, frameShiftMs, numFilters,
//              numCeps, lowFreq, highFreq, preEmphasis, deltas,
//              deltaDeltas, energyFloor), booleans as 0/1 integers.
// D = MfccOptions::outputDims().
//
// Thread safety: a SpeechModel is a value type; const methods may be called
// from several threads at once.
#pragma once

#include "hierface/audio/mfcc.hpp"
#include "hierface/io/model_file_fwd.hpp"
#include "hierface/stats/pca.hpp"

#include <Eigen/Core>
#include <vector>

namespace hf::audio {

constexpr const char* kSpeechGroup = "/speech";
constexpr int kSpeechModelVersion = 3;

class SpeechModel {
public:
    SpeechModel() = default;
    // Requires valid options, pca.dims() == mfcc.outputDims() and
    // cmnWindowFrames >= 1 (hf::InvalidArgument otherwise).
    SpeechModel(const MfccOptions& mfcc, CmnMode cmn, int cmnWindowFrames, stats::PcaModel pca);
    // The same with a per-coefficient factor applied before the PCA (D
    // positive finite values, else hf::InvalidArgument).
    SpeechModel(const MfccOptions& mfcc, CmnMode cmn, int cmnWindowFrames, Eigen::VectorXd scale,
                stats::PcaModel pca);
    // The same with variance normalisation `cvn` (checkCvnMode).
    SpeechModel(const MfccOptions& mfcc, CmnMode cmn, CvnMode cvn, int cmnWindowFrames, Eigen::VectorXd scale,
                stats::PcaModel pca);

    // PCA of the finite rows of all `features` (each frames × D, computed
    // with `mfcc`, `cmn` and `cvn`, e.g. by features()), keeping `energy` of the
    // variance; `standardise` divides each coefficient by its s.d. over
    // those rows first. Throws hf::InvalidArgument on a column-count
    // mismatch and hf::DataError when fewer than two finite frames are given.
    static SpeechModel fit(const std::vector<Eigen::MatrixXf>& features, const MfccOptions& mfcc,
                           CmnMode cmn, double energy = 0.98,
                           int cmnWindowFrames = RunningCmn::kDefaultWindowFrames, bool standardise = false,
                           CvnMode cvn = CvnMode::None);

    const MfccOptions& mfccOptions() const { return mfcc_; }
    CmnMode cmnMode() const { return cmn_; }
    CvnMode cvnMode() const { return cvn_; }
    int cmnWindowFrames() const { return cmnWindowFrames_; }
    const stats::PcaModel& pca() const { return pca_; }
    // Factor per coefficient before the PCA (ones unless standardised).
    const Eigen::VectorXd& scale() const { return scale_; }
    bool standardised() const { return (scale_.array() != 1.0).any(); }
    int featureDims() const { return pca_.dims(); }  // D
    int modes() const { return pca_.modes(); }       // k

    // Features of a whole signal at mfccOptions().sampleRate: MFCC (+Δ) then
    // the model's CMN and CVN (utterance, or running fed frame by frame).
    Eigen::MatrixXf features(const std::vector<float>& samples) const;

    // b_m = Mᵀ (s ∘ c - m̄) per row (s = scale()): frames × D → frames × k. Rows with
    // non-finite values come out NaN. Throws hf::InvalidArgument when the
    // column count is not D.
    Eigen::MatrixXd apply(const Eigen::MatrixXf& features) const;
    // One frame (D values) → k values; allocates nothing.
    void applyFrame(const float* feature, double* out) const;

    // Replaces group /speech of the writer's model.
    void save(io::ModelWriter& writer) const;
    // Reads /speech. Throws hf::FormatError naming the file when the group
    // or a field is missing, the version is unknown, an option is invalid
    // or the array shapes disagree with the options.
    static SpeechModel load(const io::ModelReader& reader);

private:
    MfccOptions mfcc_;
    CmnMode cmn_ = CmnMode::Utterance;
    CvnMode cvn_ = CvnMode::None;
    int cmnWindowFrames_ = RunningCmn::kDefaultWindowFrames;
    Eigen::VectorXd scale_;  // D
    stats::PcaModel pca_;
};

}  // namespace hf::audio
