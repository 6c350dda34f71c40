#include "hierface/eval/face_psnr.hpp"

#include "hierface/core/error.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hf::eval {

void replacedFaceMask(const cv::Mat& faceRgba, const render::ComposeResult& fit, cv::Size frame, cv::Mat& alpha,
                      cv::Mat& mask)
{
    cv::extractChannel(faceRgba, alpha, 3);
    const Eigen::Matrix2d l = fit.transform.linear();
    const cv::Matx23d m(l(0, 0), l(0, 1), fit.transform.translation(0), l(1, 0), l(1, 1), fit.transform.translation(1));
    cv::warpAffine(alpha, mask, m, frame, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
}

double maskedPsnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask)
{
    if (a.type() != CV_8UC3 || b.type() != CV_8UC3 || mask.type() != CV_8UC1 || a.size() != b.size() ||
        a.size() != mask.size())
        throw InvalidArgument("maskedPsnr needs two 8-bit BGR images and an 8-bit mask of one size.");
    double sum = 0;
    long n = 0;
    for (int y = 0; y < a.rows; ++y) {
        const uchar* w = mask.ptr<uchar>(y);
        const cv::Vec3b* pa = a.ptr<cv::Vec3b>(y);
        const cv::Vec3b* pb = b.ptr<cv::Vec3b>(y);
        for (int x = 0; x < a.cols; ++x) {
            if (w[x] < 128) continue;
            for (int c = 0; c < 3; ++c) {
                const double d = static_cast<double>(pa[x][c]) - pb[x][c];
                sum += d * d;
            }
            ++n;
        }
    }
    if (!n) return std::numeric_limits<double>::quiet_NaN();
    const double mse = sum / (3.0 * n);
    return mse > 0 ? std::min(kMaxPsnrDb, 10.0 * std::log10(255.0 * 255.0 / mse)) : kMaxPsnrDb;
}

}  // namespace hf::eval
