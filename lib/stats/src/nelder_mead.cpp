// Downhill simplex. All buffers live in the NelderMead object; an iteration
// only reads and writes them.
#include "hierface/stats/nelder_mead.hpp"

#include "hierface/core/checks.hpp"
#include "hierface/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace hf::stats {

namespace {

constexpr double kReflect = 1.0;
constexpr double kExpand = 2.0;
constexpr double kContract = 0.5;
constexpr double kShrink = 0.5;

void validate(const NelderMeadOptions& o)
{
    requireAtLeast(o.maxIterations, 1, "Nelder–Mead maxIterations");
    requireAtLeast(o.maxEvaluations, 1, "Nelder–Mead maxEvaluations");
    if (!(o.fTolerance >= 0.0) || !(o.xTolerance >= 0.0))
        throw InvalidArgument("Nelder–Mead tolerances must be non-negative numbers.");
    for (Eigen::Index i = 0; i < o.initialStep.size(); ++i)
        if (!std::isfinite(o.initialStep(i)) || o.initialStep(i) == 0.0)
            throw InvalidArgument("Nelder–Mead initialStep(" + std::to_string(i) +
                                  ") must be finite and non-zero.");
}

}  // namespace

NelderMead::NelderMead(NelderMeadOptions options) : options_(std::move(options))
{
    validate(options_);
}

void NelderMead::setOptions(NelderMeadOptions options)
{
    validate(options);
    options_ = std::move(options);
}

void NelderMead::resize(Eigen::Index n)
{
    if (simplex_.rows() == n) return;
    simplex_.resize(n, n + 1);
    values_.resize(n + 1);
    order_.assign(static_cast<size_t>(n + 1), 0);
    centroid_.resize(n);
    reflected_.resize(n);
    trial_.resize(n);
    result_.x.resize(n);
}

const NelderMeadResult& NelderMead::run(Objective f, const Eigen::Ref<const Eigen::VectorXd>& x0)
{
    const Eigen::Index n = x0.size();
    if (n == 0) throw InvalidArgument("Nelder–Mead needs a non-empty start point.");
    if (!x0.allFinite()) throw InvalidArgument("the Nelder–Mead start point is not finite.");
    if (options_.initialStep.size() != 0 && options_.initialStep.size() != n)
        throw InvalidArgument("Nelder–Mead initialStep has " +
                              std::to_string(options_.initialStep.size()) +
                              " entries for a " + std::to_string(n) + "-dimensional problem.");
    resize(n);

    int evaluations = 0;
    const auto eval = [&](const Eigen::VectorXd& x) {
        ++evaluations;
        const double v = f.call(f.object, x);
        return std::isnan(v) ? std::numeric_limits<double>::infinity() : v;
    };

    for (Eigen::Index j = 0; j <= n; ++j) {
        trial_ = x0;
        if (j > 0) {
            const Eigen::Index i = j - 1;
            double step;
            if (options_.initialStep.size() != 0)
                step = options_.initialStep(i);
            else
                step = x0(i) != 0.0 ? 0.05 * std::abs(x0(i)) : 0.00025;
            trial_(i) += step;
        }
        simplex_.col(j) = trial_;
        values_(j) = eval(trial_);
        order_[static_cast<size_t>(j)] = static_cast<int>(j);
    }

    // Insertion sort: after one replaced vertex the order is nearly sorted.
    const auto sortOrder = [&] {
        for (size_t a = 1; a < order_.size(); ++a) {
            const int v = order_[a];
            size_t b = a;
            while (b > 0 && values_(order_[b - 1]) > values_(v)) {
                order_[b] = order_[b - 1];
                --b;
            }
            order_[b] = v;
        }
    };

    int iterations = 0;
    bool converged = false;
    for (;;) {
        sortOrder();
        const int best = order_.front();
        const int worst = order_.back();
        const int second = order_[order_.size() - 2];

        double fSpread = 0.0, xSpread = 0.0;
        for (Eigen::Index j = 0; j <= n; ++j) {
            if (j == best) continue;
            fSpread = std::max(fSpread, std::abs(values_(j) - values_(best)));
            xSpread = std::max(xSpread,
                               (simplex_.col(j) - simplex_.col(best)).cwiseAbs().maxCoeff());
        }
        // An infinite spread (a rejected vertex) is never converged.
        if (fSpread <= options_.fTolerance && xSpread <= options_.xTolerance) {
            converged = true;
            break;
        }
        if (iterations >= options_.maxIterations || evaluations >= options_.maxEvaluations) break;
        ++iterations;

        centroid_.setZero();
        for (Eigen::Index j = 0; j <= n; ++j)
            if (j != worst) centroid_ += simplex_.col(j);
        centroid_ /= static_cast<double>(n);

        reflected_ = centroid_ + kReflect * (centroid_ - simplex_.col(worst));
        const double fr = eval(reflected_);
        if (fr < values_(best)) {
            trial_ = centroid_ + kExpand * (reflected_ - centroid_);
            const double fe = eval(trial_);
            if (fe < fr) {
                simplex_.col(worst) = trial_;
                values_(worst) = fe;
            } else {
                simplex_.col(worst) = reflected_;
                values_(worst) = fr;
            }
            continue;
        }
        if (fr < values_(second)) {
            simplex_.col(worst) = reflected_;
            values_(worst) = fr;
            continue;
        }
        bool accepted = false;
        if (fr < values_(worst)) {
            // Outside contraction, towards the reflected point.
            trial_ = centroid_ + kContract * (reflected_ - centroid_);
            const double fc = eval(trial_);
            if (fc <= fr) {
                simplex_.col(worst) = trial_;
                values_(worst) = fc;
                accepted = true;
            }
        } else {
            // Inside contraction, towards the worst vertex.
            trial_ = centroid_ + kContract * (simplex_.col(worst) - centroid_);
            const double fc = eval(trial_);
            if (fc < values_(worst)) {
                simplex_.col(worst) = trial_;
                values_(worst) = fc;
                accepted = true;
            }
        }
        if (accepted) continue;

        // Shrink every vertex towards the best one.
        for (Eigen::Index j = 0; j <= n; ++j) {
            if (j == best) continue;
            trial_ = simplex_.col(best) + kShrink * (simplex_.col(j) - simplex_.col(best));
            simplex_.col(j) = trial_;
            values_(j) = eval(trial_);
        }
    }

    const int best = order_.front();
    result_.x = simplex_.col(best);
    result_.f = values_(best);
    result_.iterations = iterations;
    result_.evaluations = evaluations;
    result_.converged = converged;
    return result_;
}

}  // namespace hf::stats
