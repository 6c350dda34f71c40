// HmcmModel in the model container (docs/file-formats.md "/synth"):
//   <group> attributes version, states, energy, restarts, iterations,
//           tolerance, regularisation, seed, log_likelihood
//   <group>/truncation        PCA c -> c' (mean, basis, eigenvalues)
//   <group>/appearance        λ_A emissions (gaussian_io.hpp)
//   <group>/log_prior, log_transition   the shared chain
//   <group>/speech            λ_M emissions
//   <group>/candidates/c (N × d, float32), speech (N × S), state (N), next (N)
#include "hierface/speech2face/hmcm.hpp"

#include "gaussian_io.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/io/pca_io.hpp"

namespace hf::speech2face {

namespace {
constexpr int kHmcmVersion = 1;
}

void HmcmModel::save(io::ModelWriter& w, const std::string& g) const
{
    w.resetGroup(g);
    w.setAttribute(g, "version", std::int64_t(kHmcmVersion));
    w.setAttribute(g, "states", std::int64_t(options_.states));
    w.setAttribute(g, "energy", options_.energy);
    w.setAttribute(g, "restarts", std::int64_t(options_.restarts));
    w.setAttribute(g, "iterations", std::int64_t(options_.iterations));
    w.setAttribute(g, "tolerance", options_.tolerance);
    w.setAttribute(g, "regularisation", options_.regularisation);
    w.setAttribute(g, "seed", std::int64_t(options_.seed));
    w.setAttribute(g, "log_likelihood", logLikelihood_);
    w.resetGroup(g + "/truncation");
    io::savePca(w, g + "/truncation", truncation_, false);
    w.resetGroup(g + "/appearance");
    detail::saveGaussians(w, g + "/appearance", lambdaA_.emissions());
    w.writeVector(g + "/log_prior", lambdaA_.logPrior());
    w.writeMatrix(g + "/log_transition", lambdaA_.logTransition());
    w.resetGroup(g + "/speech");
    detail::saveGaussians(w, g + "/speech", speechStates_);
    w.resetGroup(g + "/candidates");
    w.writeMatrix(g + "/candidates/c", candidateC_.cast<double>(), true);
    w.writeMatrix(g + "/candidates/speech", candidateS_, true);
    w.writeIntVector(g + "/candidates/state", std::vector<int>(candidateState_.data(), candidateState_.data() + candidateState_.size()));
    w.writeIntVector(g + "/candidates/next", candidateNext_);
}

HmcmModel HmcmModel::load(const io::ModelReader& r, const std::string& g)
{
    r.require(g);
    auto fail = [&](const std::string& msg) { return FormatError(withPath(r.path(), "group " + g + ": " + msg)); };
    const std::int64_t version = r.intAttribute(g, "version");
    if (version != kHmcmVersion)
        throw fail("unknown HMCM version " + std::to_string(version) + " (this build reads " + std::to_string(kHmcmVersion) + ").");
    HmcmModel m;
    m.options_.states = static_cast<int>(r.intAttribute(g, "states"));
    m.options_.energy = r.doubleAttribute(g, "energy");
    m.options_.restarts = static_cast<int>(r.intAttribute(g, "restarts"));
    m.options_.iterations = static_cast<int>(r.intAttribute(g, "iterations"));
    m.options_.tolerance = r.doubleAttribute(g, "tolerance");
    m.options_.regularisation = r.doubleAttribute(g, "regularisation");
    m.options_.seed = static_cast<std::uint64_t>(r.intAttribute(g, "seed"));
    m.logLikelihood_ = r.doubleAttribute(g, "log_likelihood");
    try {
        m.options_.validate();
    } catch (const InvalidArgument& e) {
        throw fail(e.what());
    }
    const int k = m.options_.states;
    m.truncation_ = io::loadPca(r, g + "/truncation");
    const int p = m.truncation_.modes();
    auto appearance = detail::loadGaussians(r, g + "/appearance", k, p);
    const Eigen::VectorXd prior = r.readVector(g + "/log_prior", k);
    const Eigen::MatrixXd transition = r.readMatrix(g + "/log_transition", k, k);
    try {
        m.lambdaA_ = stats::Hmm(prior, transition, std::move(appearance));
    } catch (const InvalidArgument& e) {
        throw fail(std::string("the HMM chain is invalid: ") + e.what());
    }
    m.speechStates_ = detail::loadGaussians(r, g + "/speech", k);
    const int s = m.speechStates_.front().dims();
    m.candidateC_ = r.readMatrixFloat(g + "/candidates/c", -1, m.truncation_.dims());
    const int n = static_cast<int>(m.candidateC_.rows());
    m.candidateS_ = r.readMatrix(g + "/candidates/speech", n, s);
    const std::vector<int> state = r.readIntVector(g + "/candidates/state");
    m.candidateNext_ = r.readIntVector(g + "/candidates/next");
    if (static_cast<int>(state.size()) != n || static_cast<int>(m.candidateNext_.size()) != n)
        throw fail("the candidate tables have different lengths.");
    m.candidateState_.resize(n);
    for (int i = 0; i < n; ++i) {
        if (state[static_cast<size_t>(i)] < 0 || state[static_cast<size_t>(i)] >= k)
            throw fail("candidate " + std::to_string(i) + " names state " + std::to_string(state[static_cast<size_t>(i)]) + ".");
        const int nx = m.candidateNext_[static_cast<size_t>(i)];
        if (nx < -1 || nx >= n) throw fail("candidate " + std::to_string(i) + " has a follower out of range.");
        m.candidateState_(i) = state[static_cast<size_t>(i)];
    }
    if (!m.candidateC_.allFinite() || !m.candidateS_.allFinite()) throw fail("the candidate tables hold non-finite values.");
    m.prepare();
    return m;
}

}  // namespace hf::speech2face
