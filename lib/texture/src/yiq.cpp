#include "hierface/texture/yiq.hpp"

#include "hierface/core/error.hpp"

#include <Eigen/LU>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace hf::texture {

const Eigen::Matrix3d& rgbToYiqMatrix()
{
    static const Eigen::Matrix3d m = [] {
        Eigen::Matrix3d a;
        a << 0.299, 0.587, 0.114,
             0.596, -0.274, -0.322,
             0.211, -0.523, 0.312;
        return a;
    }();
    return m;
}

const Eigen::Matrix3d& yiqToRgbMatrix()
{
    static const Eigen::Matrix3d m = rgbToYiqMatrix().inverse();
    return m;
}

Eigen::Vector3d rgbToYiq(const Eigen::Vector3d& rgb) { return rgbToYiqMatrix() * rgb; }

Eigen::Vector3d yiqToRgb(const Eigen::Vector3d& yiq) { return yiqToRgbMatrix() * yiq; }

void bgrToYiq(const cv::Mat& bgr, cv::Mat& yiq)
{
    if (bgr.type() != CV_8UC3)
        throw InvalidArgument("bgrToYiq needs a CV_8UC3 BGR image, got OpenCV type " +
                              std::to_string(bgr.type()) + ".");
    yiq.create(bgr.rows, bgr.cols, CV_32FC3);
    // Columns reordered for B, G, R input so the inner loop is three dot products.
    const Eigen::Matrix3f m = rgbToYiqMatrix().cast<float>().rowwise().reverse();
    for (int r = 0; r < bgr.rows; ++r) {
        const std::uint8_t* in = bgr.ptr<std::uint8_t>(r);
        float* out = yiq.ptr<float>(r);
        for (int c = 0; c < bgr.cols; ++c, in += 3, out += 3) {
            const float b = in[0], g = in[1], rr = in[2];
            out[0] = m(0, 0) * b + m(0, 1) * g + m(0, 2) * rr;
            out[1] = m(1, 0) * b + m(1, 1) * g + m(1, 2) * rr;
            out[2] = m(2, 0) * b + m(2, 1) * g + m(2, 2) * rr;
        }
    }
}

namespace {

inline std::uint8_t toByte(float v)
{
    return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

}  // namespace

void yiqToBgr(const cv::Mat& yiq, cv::Mat& bgr)
{
    if (yiq.type() != CV_32FC3)
        throw InvalidArgument("yiqToBgr needs a CV_32FC3 YIQ image, got OpenCV type " +
                              std::to_string(yiq.type()) + ".");
    bgr.create(yiq.rows, yiq.cols, CV_8UC3);
    // Rows reordered so row 0 yields B.
    const Eigen::Matrix3f m = yiqToRgbMatrix().cast<float>().colwise().reverse();
    for (int r = 0; r < yiq.rows; ++r) {
        const float* in = yiq.ptr<float>(r);
        std::uint8_t* out = bgr.ptr<std::uint8_t>(r);
        for (int c = 0; c < yiq.cols; ++c, in += 3, out += 3) {
            const float y = in[0], i = in[1], q = in[2];
            out[0] = toByte(m(0, 0) * y + m(0, 1) * i + m(0, 2) * q);
            out[1] = toByte(m(1, 0) * y + m(1, 1) * i + m(1, 2) * q);
            out[2] = toByte(m(2, 0) * y + m(2, 1) * i + m(2, 2) * q);
        }
    }
}

}  // namespace hf::texture
