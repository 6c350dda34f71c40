#include "profile_model.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace hf::track::detail {

void ProfileFrame::prepare(const cv::Mat& gray, double smoothing, int halfPatch)
{
    width_ = gray.cols;
    height_ = gray.rows;
    half_ = halfPatch;
    // Room for the patch plus a few pixels, so landmarks slightly outside
    // the frame (a jaw at the border) are still scored.
    pad_ = halfPatch + 8;
    gray.convertTo(scratch_, CV_32F);
    const cv::Mat* src = &scratch_;
    if (smoothing > 0.0) {
        cv::GaussianBlur(scratch_, smoothed_, cv::Size(0, 0), smoothing, smoothing, cv::BORDER_REPLICATE);
        src = &smoothed_;
    }
    cv::copyMakeBorder(*src, padded_, pad_, pad_, pad_, pad_, cv::BORDER_REPLICATE);
}

bool ProfileFrame::sample(const double* xy, int n, float* out) const
{
    const int r = 2 * half_ + 1;
    const int maxX = padded_.cols - 2 - half_, maxY = padded_.rows - 2 - half_;
    const size_t step = padded_.step1();
    const float* base = padded_.ptr<float>(0);
    for (int i = 0; i < n; ++i) {
        const double x = xy[2 * i] + pad_, y = xy[2 * i + 1] + pad_;
        if (!(std::isfinite(x) && std::isfinite(y))) return false;
        const double fx0 = std::floor(x), fy0 = std::floor(y);
        const int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0);
        if (x0 < half_ || y0 < half_ || x0 > maxX || y0 > maxY) return false;
        const float fx = static_cast<float>(x - fx0), fy = static_cast<float>(y - fy0);
        const float w00 = (1.0f - fx) * (1.0f - fy), w01 = fx * (1.0f - fy);
        const float w10 = (1.0f - fx) * fy, w11 = fx * fy;
        float* o = out + static_cast<size_t>(i) * r * r;
        for (int dy = -half_; dy <= half_; ++dy) {
            const float* row0 = base + static_cast<size_t>(y0 + dy) * step + (x0 - half_);
            const float* row1 = row0 + step;
            for (int dx = 0; dx < r; ++dx)
                o[dx] = w00 * row0[dx] + w01 * row0[dx + 1] + w10 * row1[dx] + w11 * row1[dx + 1];
            o += r;
        }
    }
    return true;
}

void normaliseProfile(Eigen::Ref<Eigen::VectorXf> p)
{
    // Two vectorised float passes; the second is centred, so there is no
    // E[x²] − E[x]² cancellation.
    const float n = static_cast<float>(p.size());
    const float mean = p.sum() / n;
    p.array() -= mean;
    const float var = p.squaredNorm() / n;
    if (!(var > 1e-12f)) {
        p.setZero();
        return;
    }
    p *= 1.0f / std::sqrt(var);
}

double profileResidual(const Eigen::VectorXf& p, const Eigen::VectorXf& mean, const Eigen::MatrixXf& basis,
                       Eigen::VectorXf& d, Eigen::VectorXf& b)
{
    d = p - mean;
    b.noalias() = basis.transpose() * d;
    return static_cast<double>(d.squaredNorm()) - static_cast<double>(b.squaredNorm());
}

}  // namespace hf::track::detail
