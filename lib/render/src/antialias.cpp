#include "antialias.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace hf::render::detail {

double antialiasSigma(double scale)
{
    constexpr double kMinSigma = 0.25;
    if (!(scale < 1.0)) return 0.0;
    const double sigma = 0.5 * std::sqrt(1.0 / (scale * scale) - 1.0);
    return sigma >= kMinSigma ? sigma : 0.0;
}

namespace {

// An odd Gaussian kernel length covering ±4σ; 1 (no filtering) for σ = 0.
// (OpenCV's own choice from a zero size would take σY = σX when σY is 0.)
int kernelLength(double sigma) { return sigma > 0 ? 2 * int(std::ceil(4 * sigma)) + 1 : 1; }

}  // namespace

void lowPassInside(cv::Mat& image, const cv::Mat& mask, double sigmaX, double sigmaY, cv::Mat& maskF, cv::Mat& imageF,
                   cv::Mat& blurredMask)
{
    mask.convertTo(maskF, CV_32F, 1.0 / 255.0);
    image.convertTo(imageF, CV_32FC3);
    cv::Mat weighted;
    cv::Mat channels[3] = {maskF, maskF, maskF};
    cv::merge(channels, 3, weighted);
    imageF = imageF.mul(weighted);
    const cv::Size k(kernelLength(sigmaX), kernelLength(sigmaY));
    cv::GaussianBlur(imageF, imageF, k, sigmaX, sigmaY, cv::BORDER_CONSTANT);
    cv::GaussianBlur(maskF, blurredMask, k, sigmaX, sigmaY, cv::BORDER_CONSTANT);
    for (int y = 0; y < image.rows; ++y) {
        const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
        const float* w = blurredMask.ptr<float>(y);
        const cv::Vec3f* f = imageF.ptr<cv::Vec3f>(y);
        cv::Vec3b* o = image.ptr<cv::Vec3b>(y);
        for (int x = 0; x < image.cols; ++x)
            if (m[x] && w[x] > 1e-6f)
                for (int c = 0; c < 3; ++c) o[x][c] = cv::saturate_cast<std::uint8_t>(f[x][c] / w[x]);
    }
}

}  // namespace hf::render::detail
