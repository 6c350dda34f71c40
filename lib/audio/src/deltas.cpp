#include "hierface/audio/mfcc.hpp"

#include <algorithm>

namespace hf::audio {

namespace {

// ±2-frame regression; indices outside the utterance are clamped, which
// replicates the edge frames.
Eigen::MatrixXf regression(const Eigen::MatrixXf& c)
{
    const Eigen::Index t = c.rows();
    Eigen::MatrixXf d(t, c.cols());
    auto at = [&](Eigen::Index i) { return c.row(std::clamp<Eigen::Index>(i, 0, t - 1)); };
    for (Eigen::Index i = 0; i < t; ++i)
        d.row(i) = ((at(i + 1) - at(i - 1)) + 2.0f * (at(i + 2) - at(i - 2))) / 10.0f;
    return d;
}

}  // namespace

Eigen::MatrixXf appendDeltas(const Eigen::MatrixXf& ceps, bool deltaDeltas)
{
    const Eigen::Index n = ceps.cols();
    Eigen::MatrixXf out(ceps.rows(), n * (deltaDeltas ? 3 : 2));
    if (ceps.rows() == 0)
        return out;
    out.leftCols(n) = ceps;
    out.middleCols(n, n) = regression(ceps);
    if (deltaDeltas)
        out.rightCols(n) = regression(out.middleCols(n, n));
    return out;
}

}  // namespace hf::audio
