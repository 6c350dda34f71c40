#include "hierface/speech2face/hmcm.hpp"

#include "em_options.hpp"

#include "hierface/core/enum_names.hpp"
#include "hierface/core/error.hpp"

#include <Eigen/Cholesky>

#include <limits>

namespace hf::speech2face {

namespace {
constexpr EnumName<TrellisSearch> kSearchNames[] = {{TrellisSearch::Thesis, "thesis"}, {TrellisSearch::Viterbi, "viterbi"}};
}  // namespace

const char* searchName(TrellisSearch s) { return enumName(kSearchNames, s); }

TrellisSearch parseSearch(const std::string& name)
{
    return parseEnum(kSearchNames, name, "trellis search");
}

stats::HmmOptions HmcmOptions::hmmOptions() const
{
    auto o = detail::emOptionsOf<stats::HmmOptions>(*this);
    o.states = states;
    o.tolerance = tolerance;
    return o;
}

void HmcmOptions::validate() const
{
    if (states < 1 || !(energy > 0.0 && energy <= 1.0) || restarts < 1 || iterations < 1 || !(tolerance >= 0.0) ||
        !(regularisation >= 0.0))
        throw InvalidArgument("HMCM options out of range: states >= 1, energy in (0, 1], restarts >= 1, "
                              "iterations >= 1, tolerance and regularisation >= 0.");
}

HmcmModel HmcmModel::train(const std::vector<Utterance>& utterances, const HmcmOptions& options,
                           const Progress& progress)
{
    options.validate();
    const TrainingFrames frames = trainingFrames(utterances, std::max(2, options.states), "HMCM");
    const Eigen::MatrixXd& speech = frames.speech;
    const Eigen::MatrixXd& appearance = frames.appearance;
    const std::vector<FrameIndex>& where = frames.where;
    const Eigen::Index n = appearance.rows();

    HmcmModel m;
    m.options_ = options;
    m.truncation_ = appearanceTruncation(appearance, options.energy);
    const Eigen::MatrixXd truncated = m.truncation_.project(appearance.transpose());  // p × N

    // Runs of consecutive valid frames are the HMM's sequences; their
    // concatenation is the stacked order, so γ's columns are the rows.
    std::vector<Eigen::MatrixXd> sequences;
    std::vector<int> next(static_cast<size_t>(n), -1);
    for (const FrameRun& run : consecutiveRuns(where)) {
        for (Eigen::Index r = run.start; r + 1 < run.start + run.length; ++r)
            next[static_cast<size_t>(r)] = static_cast<int>(r + 1);
        sequences.push_back(truncated.middleCols(run.start, run.length));
    }

    stats::HmmFit fit = stats::fitHmm(sequences, options.hmmOptions(), progress);
    m.lambdaA_ = std::move(fit.model);
    m.logLikelihood_ = fit.logLikelihood;

    const Eigen::MatrixXd speechCols = speech.transpose();
    const double ridge = options.regularisation * stats::meanVariance(speechCols);
    m.speechStates_.reserve(static_cast<size_t>(options.states));
    for (int j = 0; j < options.states; ++j) {
        const Eigen::VectorXd w = fit.gamma.row(j).transpose();
        if (w.sum() > 1e-9) {
            m.speechStates_.push_back(stats::weightedGaussian(speechCols, w, ridge));
        } else {
            // A state no frame visits: the speech of all frames (it is never
            // chosen by Viterbi on speech anyway, its chain row is unused).
            m.speechStates_.push_back(stats::weightedGaussian(speechCols, Eigen::VectorXd::Ones(n), ridge));
        }
    }

    m.candidateC_ = appearance.cast<float>();
    m.candidateS_ = speech;
    m.candidateState_ = stats::nearestByMahalanobis(m.lambdaA_.emissions(), truncated);
    m.candidateNext_ = std::move(next);
    m.prepare();
    return m;
}

void HmcmModel::prepare()
{
    const Eigen::Index n = candidateC_.rows();
    candidateTruncated_ = truncation_.project(candidateC_.cast<double>().transpose()).transpose();
    stateCandidates_.assign(static_cast<size_t>(states()), {});
    for (Eigen::Index r = 0; r < n; ++r) stateCandidates_[static_cast<size_t>(candidateState_(r))].push_back(static_cast<int>(r));
    whitenedSpeech_.assign(static_cast<size_t>(states()), {});
    for (int q = 0; q < states(); ++q) {
        const auto& ids = stateCandidates_[static_cast<size_t>(q)];
        Eigen::MatrixXd w(candidateS_.cols(), static_cast<Eigen::Index>(ids.size()));
        for (size_t k = 0; k < ids.size(); ++k) w.col(static_cast<Eigen::Index>(k)) = candidateS_.row(ids[k]).transpose();
        speechStates_[static_cast<size_t>(q)].choleskyFactor().triangularView<Eigen::Lower>().solveInPlace(w);
        whitenedSpeech_[static_cast<size_t>(q)] = std::move(w);
    }
    appearancePrecision_.clear();
    for (const auto& g : lambdaA_.emissions())
        appearancePrecision_.push_back(g.covariance().llt().solve(Eigen::MatrixXd::Identity(g.dims(), g.dims())));
    // Joins in s.d. units of the truncated appearance.
    const Eigen::VectorXd sd = truncation_.eigenvalues().cwiseMax(1e-12).cwiseSqrt();
    joins_.join = candidateTruncated_ * sd.cwiseInverse().asDiagonal();
    joins_.next = candidateNext_;
}

TrellisColumn HmcmModel::column(int q, const Eigen::VectorXd& logEm, const Eigen::VectorXd& speech, int* state,
                                const Eigen::MatrixXd** precision) const
{
    if (stateCandidates_[static_cast<size_t>(q)].empty()) {
        // A state without candidates: the most likely state that has some.
        double best = -std::numeric_limits<double>::infinity();
        for (int j = 0; j < states(); ++j)
            if (!stateCandidates_[static_cast<size_t>(j)].empty() && logEm(j) > best) best = logEm(j), q = j;
    }
    TrellisColumn col;
    col.ids = stateCandidates_[static_cast<size_t>(q)];
    // Speech Mahalanobis distance of every candidate to s_t under Σ_q:
    // ‖L⁻¹ (s_j − s_t)‖² = ‖L⁻¹ s_j − L⁻¹ s_t‖² with Σ_q = L Lᵀ.
    const auto& g = speechStates_[static_cast<size_t>(q)];
    Eigen::VectorXd w = speech;
    g.choleskyFactor().triangularView<Eigen::Lower>().solveInPlace(w);
    col.target = (whitenedSpeech_[static_cast<size_t>(q)].colwise() - w).colwise().squaredNorm().transpose();
    *precision = &appearancePrecision_[static_cast<size_t>(q)];
    *state = q;
    return col;
}

Eigen::MatrixXd HmcmModel::synthesise(const Eigen::MatrixXd& speech, const HmcmSearchOptions& search,
                                      std::vector<int>* statesOut) const
{
    if (speech.cols() != speechDims())
        throw InvalidArgument("The HMCM takes speech vectors of " + std::to_string(speechDims()) + " values, got " +
                              std::to_string(speech.cols()) + ".");
    const Eigen::Index T = speech.rows();
    if (T == 0) return Eigen::MatrixXd(0, appearanceDims());
    // The whole utterance is the decoder's horizon: nothing is committed
    // before every frame is in.
    HmcmDecoder decoder(*this, search);
    decoder.push(speech);
    return decoder.advance(T, T, statesOut);
}

HmcmDecoder::HmcmDecoder(const HmcmModel& model, const HmcmSearchOptions& search)
    : model_(model), search_(search), viterbi_(model.lambdaA_.logPrior(), model.lambdaA_.logTransition()),
      trellis_(model.joins_, search.viterbi)
{
}

void HmcmDecoder::reset()
{
    viterbi_.reset();
    pending_.clear();
    trellis_.reset();
    previous_ = TrellisColumn{};
    chosen_.clear();
    committed_ = 0;
}

void HmcmDecoder::push(const Eigen::MatrixXd& speech)
{
    if (speech.cols() != model_.speechDims())
        throw InvalidArgument("The HMCM takes speech vectors of " + std::to_string(model_.speechDims()) +
                              " values, got " + std::to_string(speech.cols()) + ".");
    if (speech.rows() == 0) return;
    if (!speech.allFinite()) throw InvalidArgument("The HMCM was given non-finite speech values.");
    const Eigen::MatrixXd logEm = stats::logDensityMatrix(model_.speechStates_, speech.transpose());
    viterbi_.push(logEm);
    for (Eigen::Index t = 0; t < speech.rows(); ++t) pending_.push_back({speech.row(t).transpose(), logEm.col(t)});
}

Eigen::MatrixXd HmcmDecoder::advance(long statesUpTo, long outputUpTo, std::vector<int>* statesOut)
{
    if (outputUpTo < committed_ || outputUpTo > statesUpTo || statesUpTo > pushed() || statesUpTo < statesCommitted())
        throw InvalidArgument("HMCM decoder: frames " + std::to_string(committed_) + ".." + std::to_string(pushed()) +
                              " are open; cannot commit states to " + std::to_string(statesUpTo) + " and output to " +
                              std::to_string(outputUpTo) + ".");
    const bool thesis = search_.search == TrellisSearch::Thesis;
    for (const int q0 : viterbi_.commit(statesUpTo)) {
        const Pending& f = pending_.front();
        int q = q0;
        const Eigen::MatrixXd* precision = nullptr;
        TrellisColumn col = model_.column(q0, f.logEmission, f.speech, &q, &precision);
        pending_.pop_front();
        if (statesOut) statesOut->push_back(q);
        if (thesis) {
            const bool first = previous_.ids.empty();
            chosen_.push_back(col.ids[static_cast<size_t>(
                thesisChoice(first ? nullptr : &previous_, col, model_.candidateTruncated_, precision))]);
            previous_ = std::move(col);
        } else {
            trellis_.push(std::move(col));
        }
    }
    std::vector<int> ids;
    if (thesis) {
        for (long t = committed_; t < outputUpTo; ++t) ids.push_back(chosen_.front()), chosen_.pop_front();
    } else {
        ids = trellis_.commit(outputUpTo);
    }
    Eigen::MatrixXd out(static_cast<Eigen::Index>(ids.size()), model_.appearanceDims());
    for (size_t t = 0; t < ids.size(); ++t)
        out.row(static_cast<Eigen::Index>(t)) = model_.candidateC_.row(ids[t]).cast<double>();
    committed_ = outputUpTo;
    return out;
}

}  // namespace hf::speech2face
