#include "hierface/stats/fixed_lag_viterbi.hpp"

#include "hierface/core/error.hpp"
#include "hmm_internal.hpp"

#include <limits>
#include <string>

namespace hf::stats {

FixedLagViterbi::FixedLagViterbi(const Eigen::VectorXd& logPrior, const Eigen::MatrixXd& logTransition)
    : logPrior_(logPrior), logTransition_(logTransition)
{
    detail::checkChain(logPrior, logTransition);
    next_.resize(logPrior.size());
}

void FixedLagViterbi::reset()
{
    delta_.resize(0);
    back_.clear();
    pushed_ = committed_ = 0;
}

void FixedLagViterbi::push(const Eigen::MatrixXd& logEmission)
{
    if (logEmission.cols() == 0) return;
    detail::checkEmission(logPrior_.size(), logEmission);
    const Eigen::Index k = logPrior_.size();
    Eigen::Index t = 0;
    if (pushed_ == 0) {
        delta_ = logPrior_ + logEmission.col(0);
        t = 1;
        ++pushed_;
    }
    // The recursion of stats::viterbi, column by column.
    for (; t < logEmission.cols(); ++t) {
        Eigen::VectorXi from(k);
        for (Eigen::Index j = 0; j < k; ++j) {
            Eigen::Index best = 0;
            next_(j) = (delta_ + logTransition_.col(j)).maxCoeff(&best) + logEmission(j, t);
            from(j) = static_cast<int>(best);
        }
        delta_.swap(next_);
        back_.push_back(std::move(from));
        ++pushed_;
    }
}

std::vector<int> FixedLagViterbi::trace(int last, long from) const
{
    std::vector<int> states(static_cast<size_t>(pushed_ - from));
    int q = last;
    for (long t = pushed_ - 1;; --t) {
        if (t < from) break;
        states[static_cast<size_t>(t - from)] = q;
        if (t == committed_) break;
        q = back_[static_cast<size_t>(t - committed_ - 1)](q);
    }
    return states;
}

long FixedLagViterbi::converged() const
{
    if (pushed_ == committed_) return pushed_;
    // Walk all surviving states back together until one is left.
    std::vector<char> alive(static_cast<size_t>(delta_.size()));
    int count = 0;
    for (Eigen::Index j = 0; j < delta_.size(); ++j)
        if (delta_(j) > -std::numeric_limits<double>::infinity()) alive[size_t(j)] = 1, ++count;
    for (long t = pushed_ - 1; t > committed_; --t) {
        if (count <= 1) return t + 1;
        std::vector<char> before(alive.size(), 0);
        count = 0;
        const Eigen::VectorXi& b = back_[static_cast<size_t>(t - committed_ - 1)];
        for (size_t j = 0; j < alive.size(); ++j)
            if (alive[j] && !before[size_t(b(Eigen::Index(j)))]) before[size_t(b(Eigen::Index(j)))] = 1, ++count;
        alive.swap(before);
    }
    return count <= 1 ? committed_ + 1 : committed_;
}

std::vector<int> FixedLagViterbi::commit(long upTo)
{
    if (upTo < committed_ || upTo > pushed_)
        throw InvalidArgument("Viterbi: cannot commit frames up to " + std::to_string(upTo) + "; frames " +
                              std::to_string(committed_) + ".." + std::to_string(pushed_) + " are open.");
    if (upTo == committed_) return {};
    Eigen::Index last = 0;
    delta_.maxCoeff(&last);
    std::vector<int> path = trace(static_cast<int>(last), committed_);
    const int fixedState = path[static_cast<size_t>(upTo - 1 - committed_)];
    path.resize(static_cast<size_t>(upTo - committed_));
    if (upTo < pushed_) {
        // Survivors that disagree with the decision at upTo − 1 are dropped.
        for (Eigen::Index j = 0; j < delta_.size(); ++j) {
            if (!(delta_(j) > -std::numeric_limits<double>::infinity())) continue;
            int q = static_cast<int>(j);
            for (long t = pushed_ - 1; t > upTo - 1; --t) q = back_[static_cast<size_t>(t - committed_ - 1)](q);
            if (q != fixedState) delta_(j) = -std::numeric_limits<double>::infinity();
        }
    }
    // Back-pointers of frames committed_+1 .. upTo are no longer needed
    // (frame upTo's point into the committed frame upTo − 1).
    const long drop = std::min<long>(upTo - committed_, static_cast<long>(back_.size()));
    back_.erase(back_.begin(), back_.begin() + drop);
    committed_ = upTo;
    return path;
}

}  // namespace hf::stats
