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

void lowPassInside(cv::Mat& image, const cv::Mat& mask, double sigma, cv::Mat& maskF, cv::Mat& imageF,
                   cv::Mat& blurredMask)
{
    mask.convertTo(maskF, CV_32F, 1.0 / 255.0);
    image.convertTo(imageF, CV_32FC3);
    cv::Mat weighted;
    cv::Mat channels[3] = {maskF, maskF, maskF};
    cv::merge(channels, 3, weighted);
    imageF = imageF.mul(weighted);
    const cv::Size k(0, 0);  // kernel size from sigma
    cv::GaussianBlur(imageF, imageF, k, sigma, sigma, cv::BORDER_CONSTANT);
    cv::GaussianBlur(maskF, blurredMask, k, sigma, sigma, cv::BORDER_CONSTANT);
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
