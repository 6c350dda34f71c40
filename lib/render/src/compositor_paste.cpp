// The feathered face paste. The face is premultiplied by its feathered
// weight once per frame, so the per-pixel blend is one fetch of four floats
// (bilinear, or Catmull-Rom where all 4 x 4 taps lie in the image) and
// colours do not darken where the mask fades out.
#include "compositor_kernels.hpp"

#include "hierface/shape/catmull_rom.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace hf::render::detail {

bool prepareFace(const cv::Mat& faceRgba, int feather, cv::Mat& alpha, cv::Mat& mask, cv::Mat& dist,
                 cv::Mat& premultiplied, cv::Mat& view, cv::Point& origin)
{
    cv::extractChannel(faceRgba, alpha, 3);
    const cv::Rect box = cv::boundingRect(alpha);
    if (box.empty()) return false;
    origin = cv::Point(box.x - 1, box.y - 1);

    // One zero pixel around the box: the face image's own edge is a mask edge.
    const cv::Size padded(box.width + 2, box.height + 2);
    mask.create(faceRgba.size() + cv::Size(2, 2), CV_8UC1);
    cv::Mat m = mask(cv::Rect(cv::Point(0, 0), padded));
    m.setTo(0);
    cv::threshold(alpha(box), m(cv::Rect(1, 1, box.width, box.height)), 0, 255, cv::THRESH_BINARY);
    cv::Mat dst;
    if (feather > 0) {
        dist.create(mask.size(), CV_32FC1);
        dst = dist(cv::Rect(cv::Point(0, 0), padded));
        cv::distanceTransform(m, dst, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    }

    premultiplied.create(mask.size(), CV_32FC4);
    cv::Mat pm = premultiplied(cv::Rect(cv::Point(0, 0), padded));
    pm.setTo(cv::Scalar::all(0));
    const float invFeather = feather > 0 ? 1.0f / float(feather) : 0.0f;
    for (int y = 0; y < box.height; ++y) {
        const uchar* f = faceRgba.ptr<uchar>(box.y + y) + 4 * box.x;
        const float* dd = feather > 0 ? dst.ptr<float>(y + 1) + 1 : nullptr;
        float* p = pm.ptr<float>(y + 1) + 4;
        for (int x = 0; x < box.width; ++x, f += 4, p += 4) {
            float w = f[3] * (1.0f / 255.0f);
            if (dd) w *= std::min(1.0f, dd[x] * invFeather);
            p[0] = f[0] * w;
            p[1] = f[1] * w;
            p[2] = f[2] * w;
            p[3] = w;
        }
    }
    view = pm;
    return true;
}

namespace {

// The blended pixel: weight w and premultiplied colour s of the face at
// (iu + a, iv + b). Cubic reads its 16 taps when they all lie inside the
// image; otherwise (the one-pixel zero border, where w is ~0 anyway) and for
// bilinear it reads the 2 x 2 cell. Cubic can overshoot: w is clamped to
// [0, 1], the colour saturates when stored.
template <bool CUBIC>
inline float blendAt(const cv::Mat& pm, size_t rowStep, int iu, int iv, float a, float b, float s[3])
{
    if (CUBIC && iu >= 1 && iv >= 1 && iu + 2 < pm.cols && iv + 2 < pm.rows) {
        float wx[4], wy[4];
        shape::catmullRomWeights(a, wx);
        shape::catmullRomWeights(b, wy);
        const float* r0 = pm.ptr<float>(iv - 1) + 4 * (iu - 1);
        float acc[4] = {0.0f, 0.0f, 0.0f, 0.0f};
        for (int j = 0; j < 4; ++j) {
            const float* r = r0 + j * rowStep;
            for (int c = 0; c < 4; ++c) {
                const float h = wx[0] * r[c] + wx[1] * r[c + 4] + wx[2] * r[c + 8] + wx[3] * r[c + 12];
                acc[c] += wy[j] * h;
            }
        }
        s[0] = acc[0], s[1] = acc[1], s[2] = acc[2];
        return std::min(1.0f, acc[3]);
    }
    const float* p = pm.ptr<float>(iv) + 4 * iu;
    const float* q = p + rowStep;
    const float wt = p[3] + a * (p[7] - p[3]), wb = q[3] + a * (q[7] - q[3]);
    const float w = wt + b * (wb - wt);
    if (w <= 1e-6f) return w;  // most pixels of the box are outside the mask
    for (int c = 0; c < 3; ++c) {
        const float top = p[c] + a * (p[c + 4] - p[c]);
        const float bot = q[c] + a * (q[c + 4] - q[c]);
        s[c] = top + b * (bot - top);
    }
    return w;
}

template <int CN, bool CUBIC>
cv::Rect pasteImpl(const cv::Mat& pm, cv::Point origin, const shape::Similarity& faceToOut, ChannelOrder order,
                   cv::Mat& out)
{
    // Bounding box of the premultiplied image's corners in out.
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d c(origin.x + (k & 1 ? pm.cols - 1 : 0), origin.y + (k & 2 ? pm.rows - 1 : 0));
        const Eigen::Vector2d q = faceToOut.apply(c);
        x0 = std::min(x0, q.x()), x1 = std::max(x1, q.x());
        y0 = std::min(y0, q.y()), y1 = std::max(y1, q.y());
    }
    const cv::Rect box = cv::Rect(cv::Point(int(std::floor(x0)), int(std::floor(y0))),
                                  cv::Point(int(std::ceil(x1)) + 1, int(std::ceil(y1)) + 1)) &
                         cv::Rect(0, 0, out.cols, out.rows);
    if (box.empty()) return box;

    const shape::Similarity inv = faceToOut.inverse();
    const Eigen::Matrix2d L = inv.linear();
    const Eigen::Vector2d t = inv.translation - Eigen::Vector2d(origin.x, origin.y);
    const float maxU = float(pm.cols - 1), maxV = float(pm.rows - 1);
    constexpr float kSnap = 1e-3f;  // keep grid positions on the grid (identity fits stay exact)
    const size_t rowStep = pm.step[0] / sizeof(float);
    const float du = float(L(0, 0)), dv = float(L(1, 0));
    for (int y = box.y; y < box.y + box.height; ++y) {
        // Row start in double, steps in float: < 0.01 px error over a row.
        float u = float(L(0, 0) * box.x + L(0, 1) * y + t.x());
        float v = float(L(1, 0) * box.x + L(1, 1) * y + t.y());
        uchar* o = out.ptr<uchar>(y) + box.x * CN;
        for (int x = 0; x < box.width; ++x, u += du, v += dv, o += CN) {
            if (!(u >= 0.0f && v >= 0.0f && u < maxU && v < maxV)) continue;
            int iu = int(u), iv = int(v);
            float a = u - float(iu), b = v - float(iv);
            if (a > 1.0f - kSnap) a = 0.0f, ++iu;
            else if (a < kSnap) a = 0.0f;
            if (b > 1.0f - kSnap) b = 0.0f, ++iv;
            else if (b < kSnap) b = 0.0f;
            if (iu >= pm.cols - 1 || iv >= pm.rows - 1) continue;
            float s[3];
            const float w = blendAt<CUBIC>(pm, rowStep, iu, iv, a, b, s);
            if (w <= 1e-6f) continue;
            const float keep = 1.0f - w;
            o[order.r] = cv::saturate_cast<uchar>(s[0] + keep * o[order.r]);
            o[order.g] = cv::saturate_cast<uchar>(s[1] + keep * o[order.g]);
            o[order.b] = cv::saturate_cast<uchar>(s[2] + keep * o[order.b]);
        }
    }
    return box;
}

}  // namespace

cv::Rect pasteFace(const cv::Mat& premultiplied, cv::Point origin, const shape::Similarity& faceToOut,
                   ChannelOrder order, shape::Interpolation interpolation, cv::Mat& out)
{
    const bool cubic = interpolation == shape::Interpolation::Cubic;
    if (out.channels() == 3)
        return cubic ? pasteImpl<3, true>(premultiplied, origin, faceToOut, order, out)
                     : pasteImpl<3, false>(premultiplied, origin, faceToOut, order, out);
    return cubic ? pasteImpl<4, true>(premultiplied, origin, faceToOut, order, out)
                 : pasteImpl<4, false>(premultiplied, origin, faceToOut, order, out);
}

}  // namespace hf::render::detail
