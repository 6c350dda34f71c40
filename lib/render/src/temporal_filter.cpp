#include "hierface/render/temporal_filter.hpp"

#include "hierface/core/error.hpp"

#include <cmath>
#include <string>

namespace hf::render {

Eigen::MatrixXd inverseSdFilter(const Eigen::MatrixXd& x)
{
    if (!x.allFinite()) throw InvalidArgument("the inverse-s.d. filter needs finite values.");
    if (x.cols() == 0) return x;
    // The whole trajectory is the filter's horizon.
    InverseSdFilter f(static_cast<int>(x.cols()));
    f.push(x);
    return f.finish();
}

InverseSdFilter::InverseSdFilter(int dims) : dims_(dims)
{
    if (dims < 1) throw InvalidArgument("The inverse-s.d. filter needs at least one column.");
    reset();
}

void InverseSdFilter::reset()
{
    buffer_.resize(0, dims_);
    base_ = emitted_ = 0;
    top_ = Eigen::VectorXd::Zero(dims_);
}

void InverseSdFilter::push(const Eigen::MatrixXd& rows)
{
    if (rows.cols() != dims_ || !rows.allFinite())
        throw InvalidArgument("the inverse-s.d. filter needs finite rows of " + std::to_string(dims_) + " values.");
    if (rows.rows() == 0) return;
    if (buffer_.rows() == 0) {
        buffer_ = rows;
        return;
    }
    const Eigen::Index n = buffer_.rows();
    buffer_.conservativeResize(n + rows.rows(), Eigen::NoChange);
    buffer_.bottomRows(rows.rows()) = rows;
}

Eigen::MatrixXd InverseSdFilter::emit(long upTo)
{
    if (upTo < emitted_ || upTo >= pushed() || (upTo > emitted_ && pushed() < 3))
        throw InvalidArgument("the inverse-s.d. filter cannot emit rows up to " + std::to_string(upTo) + " of " +
                              std::to_string(pushed()) + ".");
    return filter(upTo);
}

Eigen::MatrixXd InverseSdFilter::finish()
{
    if (pushed() < 3) {
        Eigen::MatrixXd out = buffer_.bottomRows(pushed() - emitted_);
        emitted_ = pushed();
        return out;
    }
    return filter(pushed());
}

Eigen::MatrixXd InverseSdFilter::filter(long upTo)
{
    // Local row i is frame base_ + i. Frame t's window is t−1..t+1 within
    // the trajectory [0, last].
    const Eigen::Index first = emitted_ - base_, n = upTo - emitted_;
    const Eigen::Index last = buffer_.rows() - 1;  // local; emit() never reaches it, finish() ends there
    const Eigen::MatrixXd& x = buffer_;
    Eigen::MatrixXd out(n, dims_);
    Eigen::VectorXd sd(n);
    for (Eigen::Index j = 0; j < dims_; ++j) {
        for (Eigen::Index k = 0; k < n; ++k) {
            const Eigen::Index t = first + k;
            const Eigen::Index a = std::max<Eigen::Index>(-base_, t - 1), b = std::min<Eigen::Index>(last, t + 1);
            const auto w = x.col(j).segment(a, b - a + 1);
            const double m = w.mean();
            sd(k) = std::sqrt((w.array() - m).square().mean());
        }
        // Frames emitted earlier count too: v_t stays in [0, 1].
        const double top = n > 0 ? std::max(top_(j), sd.maxCoeff()) : top_(j);
        top_(j) = top;
        for (Eigen::Index k = 0; k < n; ++k) {
            const Eigen::Index t = first + k;
            const double sigma = top > 0 ? 1.0 - sd(k) / top : 1.0;
            if (sigma <= 1e-6) {
                out(k, j) = x(t, j);
                continue;
            }
            double num = 0, den = 0;
            for (int d = -1; d <= 1; ++d) {
                const Eigen::Index s = t + d;
                if (s < -base_ || s > last) continue;
                const double w = std::exp(-(d * d) / (2 * sigma * sigma));
                num += w * x(s, j);
                den += w;
            }
            out(k, j) = num / den;
        }
    }
    emitted_ = upTo;
    // Keep the row before the next one to emit (its window reaches back).
    const long keepFrom = std::max(base_, emitted_ - 1);
    if (keepFrom > base_) {
        const Eigen::Index drop = keepFrom - base_;
        buffer_ = Eigen::MatrixXd(buffer_.bottomRows(buffer_.rows() - drop));
        base_ = keepFrom;
    }
    return out;
}

}  // namespace hf::render
