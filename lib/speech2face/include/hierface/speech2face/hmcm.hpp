// The Hidden Markov Coarticulation Model (thesis §7–§8; docs/method.md §9).
//
// Training, from sentences of paired speech s_t and appearance c_t (50 Hz):
//  1. c is truncated to the PCA modes holding `energy` of its variance
//     (c'); an HMM λ_A with `states` full-covariance Gaussian states is
//     fitted to the c' trajectories by Baum–Welch, and every frame's
//     posterior γ_t(j) is kept.
//  2. The dual-input model λ_M shares λ_A's prior and transitions; its state
//     j emits speech from a Gaussian with the γ-weighted mean and covariance
//     of the training speech: μ_j = Σ γ_t(j) s_t / Σ γ_t(j), likewise Σ_j.
//  3. Every training frame is a candidate of the λ_A state of least
//     Mahalanobis distance to its c'; a candidate keeps its full c (the
//     output), c' and s.
// Synthesis from speech s_1..T: Viterbi through λ_M gives states Q_t; the
// trellis column t holds Q_t's candidates with their speech Mahalanobis
// distance to s_t under Σ_{Q_t} as target; the thesis search
// (trellis.hpp) or a Viterbi search over the trellis picks one candidate
// per column; its c is the output.
//
// Live input: HmcmDecoder runs both searches a batch of frames at a time
// and commits their decisions after a fixed lag; synthesise() is an
// HmcmDecoder given the whole utterance before anything is committed.
//
// Thread safety: immutable after training/loading; synthesise() is const
// and reentrant. An HmcmDecoder is one per stream.
#pragma once

#include "hierface/io/model_file_fwd.hpp"
#include "hierface/speech2face/trellis.hpp"
#include "hierface/stats/fixed_lag_viterbi.hpp"
#include "hierface/stats/gaussian.hpp"
#include "hierface/stats/hmm.hpp"
#include "hierface/stats/pca.hpp"
#include "hierface/speech2face/training_set.hpp"

#include <Eigen/Core>

#include <deque>
#include <functional>
#include <string>
#include <vector>

namespace hf::speech2face {

enum class TrellisSearch { Thesis, Viterbi };
const char* searchName(TrellisSearch s);     // "thesis" | "viterbi"
TrellisSearch parseSearch(const std::string& name);  // hf::InvalidArgument otherwise

struct HmcmOptions {
    int states = 120;              // k of λ_A (thesis: ≈120)
    double energy = 0.65;          // appearance variance the HMM sees (thesis: 65 %)
    int restarts = 4;              // Baum–Welch restarts (thesis: 20; see docs/method.md §9)
    int iterations = 30;           // Baum–Welch iterations per restart
    double tolerance = 1e-5;       // stop when the per-frame log-likelihood gains less
    double regularisation = 1e-3;  // covariance ridge relative to the data's mean variance
    std::uint64_t seed = 1;
    void validate() const;
    // The Baum–Welch fit these options ask for (states, iterations,
    // tolerance, restarts, seed, ridge), as train() and model selection
    // (model_selection.hpp) make it.
    stats::HmmOptions hmmOptions() const;
};

struct HmcmSearchOptions {
    TrellisSearch search = TrellisSearch::Viterbi;
    ViterbiOptions viterbi;        // search == Viterbi
};

class HmcmModel {
    friend class HmcmDecoder;

public:
    using Progress = std::function<void(int restart, int iteration, double logLikelihood)>;

    // Requires at least `states` valid frames (hf::DataError otherwise).
    static HmcmModel train(const std::vector<Utterance>& utterances, const HmcmOptions& options,
                           const Progress& progress = {});

    int states() const { return lambdaA_.states(); }
    int appearanceDims() const { return static_cast<int>(candidateC_.cols()); }  // d (full c)
    int speechDims() const { return static_cast<int>(candidateS_.cols()); }      // S
    int truncatedDims() const { return truncation_.modes(); }                    // p
    int candidates() const { return static_cast<int>(candidateC_.rows()); }
    const stats::Hmm& appearanceHmm() const { return lambdaA_; }
    const std::vector<stats::Gaussian>& speechGaussians() const { return speechStates_; }
    const HmcmOptions& options() const { return options_; }
    double trainingLogLikelihood() const { return logLikelihood_; }
    // Every training frame: its speech vector (N × S) and full c (N × d).
    const Eigen::MatrixXd& candidateSpeech() const { return candidateS_; }
    const Eigen::MatrixXf& candidateAppearance() const { return candidateC_; }

    // speech: T × S (finite rows). Returns T × d. `statesOut` receives the
    // λ_M Viterbi states when not null.
    Eigen::MatrixXd synthesise(const Eigen::MatrixXd& speech, const HmcmSearchOptions& search,
                               std::vector<int>* statesOut = nullptr) const;

    void save(io::ModelWriter& writer, const std::string& group) const;
    static HmcmModel load(const io::ModelReader& reader, const std::string& group);

private:
    void prepare();  // derived tables after train/load
    // The trellis column of a frame whose λ_M state is q (a state without
    // candidates: the most likely one with some, by `logEmission`, the
    // frame's k log-densities), its target costs against `speech`; sets
    // *state to the state used and *precision to its Σ_A⁻¹.
    TrellisColumn column(int q, const Eigen::VectorXd& logEmission, const Eigen::VectorXd& speech, int* state,
                         const Eigen::MatrixXd** precision) const;

    HmcmOptions options_;
    stats::PcaModel truncation_;            // c -> c'
    stats::Hmm lambdaA_;                    // on c'
    std::vector<stats::Gaussian> speechStates_;  // λ_M emissions
    Eigen::MatrixXf candidateC_;            // N × d
    Eigen::MatrixXd candidateS_;            // N × S
    Eigen::VectorXi candidateState_;        // N
    std::vector<int> candidateNext_;        // N: following frame of the same sentence, -1
    double logLikelihood_ = 0.0;
    // derived
    Eigen::MatrixXd candidateTruncated_;    // N × p
    std::vector<std::vector<int>> stateCandidates_;
    // Per state q: its candidates' speech whitened by that state's
    // covariance, L_q⁻¹ s_j (S × its candidate count, Σ_q = L_q L_qᵀ), so a
    // frame's target costs are one solve of s_t and column norms, not one
    // solve per candidate.
    std::vector<Eigen::MatrixXd> whitenedSpeech_;
    std::vector<Eigen::MatrixXd> appearancePrecision_;  // per state, p × p
    CandidateJoins joins_;
};

// HMCM synthesis of a stream, a batch of frames at a time, with its
// decisions committed early (fixed lag): the λ_M Viterbi over the states
// (stats::FixedLagViterbi) and the trellis search over the candidates
// (TrellisViterbi, or the thesis's choice, which needs only the column
// before). push() adds speech vectors; advance(s, u) commits the states of
// frames < s (their trellis columns are then built) and the candidates of
// frames < u. Committing nothing until the stream ends gives exactly
// HmcmModel::synthesise.
//
// Memory: the speech vectors, emission scores and back-pointers of the
// frames whose state is not committed, and the trellis's partial paths of
// the frames whose candidate is not: bounded by the lags the caller keeps.
class HmcmDecoder {
public:
    // Keeps a reference to `model` (must outlive it). Throws
    // hf::InvalidArgument for bad Viterbi options.
    HmcmDecoder(const HmcmModel& model, const HmcmSearchOptions& search);

    // speech: n × model.speechDims(), finite (hf::InvalidArgument).
    void push(const Eigen::MatrixXd& speech);
    // Requires committed() <= outputUpTo <= statesUpTo <= pushed() and
    // statesUpTo >= statesCommitted() (hf::InvalidArgument). Returns the c
    // of frames [committed(), outputUpTo) (rows × model.appearanceDims());
    // `states` receives the λ_M state of each frame whose state is
    // committed now.
    Eigen::MatrixXd advance(long statesUpTo, long outputUpTo, std::vector<int>* states = nullptr);
    // The first frame whose λ_M state is still open to change (all
    // surviving state paths agree before it).
    long statesConverged() const { return viterbi_.converged(); }

    long pushed() const { return viterbi_.pushed(); }
    long statesCommitted() const { return viterbi_.committed(); }
    long committed() const { return committed_; }  // frames whose c is final
    int held() const { return static_cast<int>(pushed() - committed_); }
    void reset();

private:
    struct Pending {
        Eigen::VectorXd speech, logEmission;
    };
    const HmcmModel& model_;
    HmcmSearchOptions search_;
    stats::FixedLagViterbi viterbi_;
    std::deque<Pending> pending_;  // frames [statesCommitted(), pushed())
    TrellisViterbi trellis_;       // search Viterbi
    TrellisColumn previous_;       // search thesis: the last column built
    std::deque<int> chosen_;       // search thesis: ids of frames [committed_, statesCommitted())
    long committed_ = 0;
};

}  // namespace hf::speech2face
