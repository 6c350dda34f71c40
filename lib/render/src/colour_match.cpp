#include "colour_match.hpp"

#include "hierface/texture/yiq.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace hf::render::detail {

namespace {

// Footage values this close to 0 or 255 are taken as clipped (x264 and
// the decoder's colour conversion leave clipped skin a level or two off).
constexpr int kClipMargin = 4;
inline bool clipped(uchar v) { return v <= kClipMargin || v >= 255 - kClipMargin; }

struct Cell {
    double n = 0;
    Eigen::Vector3d face = Eigen::Vector3d::Zero(), footage = Eigen::Vector3d::Zero();
};

}  // namespace

ColourMap fitColourMap(const cv::Mat& faceRgba, const shape::Similarity& faceToOut, const cv::Mat& out,
                       ChannelOrder order, double band, double cell, cv::Mat& mask, cv::Mat& dist)
{
    // Distance to the mask's edge; one zero pixel around the image so the
    // image's own edge counts as an edge.
    mask.create(faceRgba.rows + 2, faceRgba.cols + 2, CV_8UC1);
    mask.setTo(0);
    cv::Mat inner = mask(cv::Rect(1, 1, faceRgba.cols, faceRgba.rows));
    cv::extractChannel(faceRgba, inner, 3);
    cv::threshold(inner, inner, 0, 255, cv::THRESH_BINARY);
    cv::distanceTransform(mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);

    const Eigen::Matrix3d& toYiq = texture::rgbToYiqMatrix();
    const Eigen::Matrix2d L = faceToOut.linear();
    const Eigen::Vector2d t = faceToOut.translation;
    const int cn = out.channels();
    std::unordered_map<long, Cell> cells;
    const long stride = long(faceRgba.cols / cell) + 2;
    for (int y = 0; y < faceRgba.rows; ++y) {
        const float* d = dist.ptr<float>(y + 1) + 1;
        const cv::Vec4b* f = faceRgba.ptr<cv::Vec4b>(y);
        for (int x = 0; x < faceRgba.cols; ++x) {
            if (!(d[x] > 0.0f && d[x] <= band)) continue;
            const Eigen::Vector2d q = L * Eigen::Vector2d(x, y) + t;
            const int qx = int(std::lround(q.x())), qy = int(std::lround(q.y()));
            if (qx < 0 || qy < 0 || qx >= out.cols || qy >= out.rows) continue;
            const uchar* o = out.ptr<uchar>(qy) + qx * cn;
            // A clipped footage pixel says only that its light is at least
            // (or at most) the limit: bright skin under +15 % contrast has R
            // at 255 on a third of the face, and fitting those as they are
            // pulls the gain and the I offset down. Left out, the map comes
            // from the skin that kept its values, and applying it clips the
            // face where the footage clipped.
            if (clipped(o[order.r]) || clipped(o[order.g]) || clipped(o[order.b])) continue;
            Cell& c = cells[long(y / cell) * stride + long(x / cell)];
            c.n += 1;
            c.face += toYiq * Eigen::Vector3d(f[x][0], f[x][1], f[x][2]);
            c.footage += toYiq * Eigen::Vector3d(o[order.r], o[order.g], o[order.b]);
        }
    }

    // Weighted means and second moments of the cell means.
    const double minPixels = std::max(4.0, cell * cell / 3.0);
    double w = 0;
    int used = 0;
    Eigen::Vector3d mf = Eigen::Vector3d::Zero(), mo = Eigen::Vector3d::Zero();
    for (auto& [key, c] : cells) {
        if (c.n < minPixels) continue;
        c.face /= c.n;
        c.footage /= c.n;
        mf += c.n * c.face;
        mo += c.n * c.footage;
        w += c.n;
        ++used;
    }
    ColourMap map;
    constexpr int kMinCells = 6;
    if (used < kMinCells) return map;
    mf /= w;
    mo /= w;
    double sff = 0, soo = 0, sfo = 0;
    for (const auto& [key, c] : cells) {
        if (c.n < minPixels) continue;
        const double a = c.face(0) - mf(0), b = c.footage(0) - mo(0);
        sff += c.n * a * a;
        soo += c.n * b * b;
        sfo += c.n * a * b;
    }
    sff /= w, soo /= w, sfo /= w;
    // Total least squares: the major axis of the (face, footage) scatter.
    constexpr double kMinSpread = 3.0 * 3.0, kMinGain = 0.6, kMaxGain = 1.6;
    double gain = 1.0;
    if (sff >= kMinSpread && sfo > 0)
        gain = (soo - sff + std::sqrt((soo - sff) * (soo - sff) + 4 * sfo * sfo)) / (2 * sfo);
    map.gain = std::clamp(gain, kMinGain, kMaxGain);
    map.offset = mo - mf;
    map.offset(0) = mo(0) - map.gain * mf(0);
    map.cells = used;
    return map;
}

void applyColourMap(const cv::Mat& faceRgba, const ColourMap& map, cv::Mat& out)
{
    const Eigen::Matrix3d A = texture::yiqToRgbMatrix() * Eigen::Vector3d(map.gain, 1, 1).asDiagonal() *
                              texture::rgbToYiqMatrix();
    const Eigen::Vector3d b = texture::yiqToRgbMatrix() * map.offset;
    const Eigen::Matrix3f Af = A.cast<float>();
    const Eigen::Vector3f bf = b.cast<float>();
    out.create(faceRgba.size(), CV_8UC4);
    for (int y = 0; y < faceRgba.rows; ++y) {
        const cv::Vec4b* f = faceRgba.ptr<cv::Vec4b>(y);
        cv::Vec4b* o = out.ptr<cv::Vec4b>(y);
        for (int x = 0; x < faceRgba.cols; ++x) {
            if (!f[x][3]) {
                o[x] = f[x];
                continue;
            }
            const Eigen::Vector3f c = Af * Eigen::Vector3f(f[x][0], f[x][1], f[x][2]) + bf;
            o[x] = cv::Vec4b(cv::saturate_cast<uchar>(c(0)), cv::saturate_cast<uchar>(c(1)),
                             cv::saturate_cast<uchar>(c(2)), f[x][3]);
        }
    }
}

}  // namespace hf::render::detail
