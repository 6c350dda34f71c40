// Gap bridging, pose-range fades, cut detection and the main face; see
// footage_track.hpp for the rules.
#include "hierface/track/footage_track.hpp"

#include "hierface/core/error.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace hf::track {

namespace {

double interocular(const Landmarks& p) { return (p.row(45) - p.row(36)).norm(); }

double median(std::vector<double> v)
{
    if (v.empty()) return 0.0;
    const size_t m = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + long(m), v.end());
    return v[m];
}

double iou(const cv::Rect2d& a, const cv::Rect2d& b)
{
    const double inter = (a & b).area();
    const double uni = a.area() + b.area() - inter;
    return uni > 0 ? inter / uni : 0.0;
}

constexpr double kDeg = 180.0 / M_PI;

}  // namespace

BridgeCount bridgeGaps(std::vector<Landmarks>& track, const GapOptions& o)
{
    BridgeCount n;
    const int size = int(track.size());
    int k = 0;
    while (k < size && !track[size_t(k)].allFinite()) ++k;  // a leading run is never filled
    while (k < size) {
        int end = k + 1;  // first non-finite frame after k
        while (end < size && track[size_t(end)].allFinite()) ++end;
        if (end >= size) break;
        int next = end;
        while (next < size && !track[size_t(next)].allFinite()) ++next;
        if (next >= size) break;  // a trailing run is never filled
        const Landmarks& a = track[size_t(end - 1)];
        const Landmarks& b = track[size_t(next)];
        const int gap = next - end;
        const double ia = interocular(a), ib = interocular(b);
        const double step = (b.colwise().mean() - a.colwise().mean()).norm() / std::max(1e-9, std::min(ia, ib)) / (gap + 1);
        const double scale = std::max(ia, ib) / std::max(1e-9, std::min(ia, ib));
        if (gap <= o.maxGap && step <= o.maxStep && scale <= o.maxScaleChange) {
            for (int j = end; j < next; ++j) {
                const double t = double(j - end + 1) / (gap + 1);
                track[size_t(j)] = (1.0 - t) * a + t * b;
            }
            ++n.gaps;
            n.frames += gap;
        } else {
            ++n.refused;
        }
        k = next;
    }
    return n;
}

HeadPose headPose(const Landmarks& p)
{
    HeadPose pose;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (!p.allFinite() || interocular(p) < 1e-9) return {nan, nan};
    // Remove the roll: rotate so that the outer eye corners are level.
    const Eigen::RowVector2d e = p.row(45) - p.row(36);
    const double c = e(0) / e.norm(), s = e(1) / e.norm();
    Eigen::Matrix2d unroll;
    unroll << c, -s, s, c;  // row vector × this rotates by -roll
    const Landmarks q = p * unroll;
    const double half = 0.5 * (q(16, 0) - q(0, 0));
    if (std::abs(half) < 1e-9) return {nan, nan};
    pose.yaw = std::atan((q(30, 0) - 0.5 * (q(0, 0) + q(16, 0))) / half) * kDeg;
    const double eyes = 0.25 * (q(36, 1) + q(39, 1) + q(42, 1) + q(45, 1));
    const double mouth = 0.5 * (q(48, 1) + q(54, 1));
    if (std::abs(mouth - eyes) < 1e-9) return {nan, nan};
    pose.pitch = std::atan(2.0 * ((q(30, 1) - eyes) / (mouth - eyes) - 0.5)) * kDeg;
    return pose;
}

std::vector<bool> inModelRange(const std::vector<Landmarks>& track, const HeadPose& reference, const TurnOptions& o)
{
    std::vector<bool> ok(track.size(), true);
    for (size_t k = 0; k < track.size(); ++k) {
        if (!track[k].allFinite()) continue;
        const HeadPose h = headPose(track[k]);
        if (!std::isfinite(h.yaw)) continue;
        ok[k] = std::abs(h.yaw - reference.yaw) <= o.maxYaw && std::abs(h.pitch - reference.pitch) <= o.maxPitch;
    }
    return ok;
}

std::vector<double> fadeWeights(const std::vector<bool>& ok, int fadeFrames)
{
    const int n = int(ok.size());
    // Distance to the nearest frame that is not ok, by two sweeps.
    const int far = std::numeric_limits<int>::max() / 2;
    std::vector<int> d(size_t(n), far);
    for (int k = 0, last = -far; k < n; ++k) {
        if (!ok[size_t(k)]) last = k;
        d[size_t(k)] = std::min(d[size_t(k)], k - last);
    }
    for (int k = n - 1, last = 2 * far; k >= 0; --k) {
        if (!ok[size_t(k)]) last = k;
        d[size_t(k)] = std::min(d[size_t(k)], last - k);
    }
    std::vector<double> w(static_cast<size_t>(n));
    for (int k = 0; k < n; ++k) {
        const int dk = d[size_t(k)];
        w[size_t(k)] = dk == 0 ? 0.0 : fadeFrames <= 0 ? 1.0 : std::min(1.0, double(dk) / fadeFrames);
    }
    return w;
}

cv::Mat frameSignature(const cv::Mat& gray)
{
    if (gray.empty() || gray.type() != CV_8UC1) throw InvalidArgument("frameSignature needs a non-empty 8-bit grey frame.");
    cv::Mat small, out;
    cv::resize(gray, small, cv::Size(32, 18), 0, 0, cv::INTER_AREA);
    small.convertTo(out, CV_32F);
    return out;
}

double signatureDistance(const cv::Mat& a, const cv::Mat& b)
{
    if (a.size() != b.size() || a.type() != b.type() || a.empty()) return 255.0;
    return cv::norm(a, b, cv::NORM_L1) / double(a.total());
}

std::vector<int> detectCuts(const std::vector<double>& diffs, const CutOptions& o)
{
    std::vector<int> cuts;
    for (size_t k = 1; k < diffs.size(); ++k) {
        const size_t from = k > size_t(std::max(0, o.window)) ? k - size_t(o.window) : 1;
        const std::vector<double> before(diffs.begin() + long(from), diffs.begin() + long(k));
        if (diffs[k] >= o.minJump && diffs[k] >= o.ratio * median(before)) cuts.push_back(int(k));
    }
    return cuts;
}

bool CutDetector::isCut(const cv::Mat& gray)
{
    cv::Mat sig = frameSignature(gray);
    if (last_.empty()) {
        last_ = sig;
        return false;
    }
    const double d = signatureDistance(last_, sig);
    last_ = sig;
    // The same rule as detectCuts over [ignored, previous window..., d].
    std::vector<double> series{0.0};
    series.insert(series.end(), diffs_.begin(), diffs_.end());
    series.push_back(d);
    const std::vector<int> cuts = detectCuts(series, opt_);
    diffs_.push_back(d);
    if (int(diffs_.size()) > std::max(0, opt_.window)) diffs_.erase(diffs_.begin());
    return !cuts.empty() && cuts.back() == int(series.size()) - 1;
}

void CutDetector::reset()
{
    last_.release();
    diffs_.clear();
}

std::vector<FaceIdentity> rankFaces(const FaceBoxes& boxes)
{
    struct Group {
        FaceIdentity id;
        std::vector<double> areas;
        std::vector<int> seen;  // frames
        std::vector<cv::Rect2d> at;
    };
    std::vector<Group> groups;
    for (size_t k = 0; k < boxes.size(); ++k) {
        std::vector<bool> taken(groups.size(), false);
        for (const cv::Rect2d& b : boxes[k]) {
            int best = -1;
            double bestIou = 0.3;
            for (size_t g = 0; g < groups.size(); ++g) {
                const double v = iou(groups[g].id.lastBox, b);
                if (!taken[g] && v >= bestIou) best = int(g), bestIou = v;
            }
            if (best < 0) {
                groups.emplace_back();
                taken.push_back(false);
                best = int(groups.size()) - 1;
            }
            Group& g = groups[size_t(best)];
            taken[size_t(best)] = true;
            g.id.lastBox = b;
            g.areas.push_back(b.area());
            g.seen.push_back(int(k));
            g.at.push_back(b);
        }
    }
    std::vector<FaceIdentity> out;
    for (Group& g : groups) {
        g.id.frames = int(g.seen.size());
        g.id.medianArea = median(g.areas);
        // Each frame takes the nearest sighting (earlier on ties).
        g.id.boxAt.assign(boxes.size(), cv::Rect2d());
        size_t j = 0;
        for (size_t k = 0; k < boxes.size(); ++k) {
            while (j + 1 < g.seen.size() && std::abs(g.seen[j + 1] - int(k)) < std::abs(g.seen[j] - int(k))) ++j;
            g.id.boxAt[k] = g.at[j];
        }
        out.push_back(std::move(g.id));
    }
    std::stable_sort(out.begin(), out.end(), [](const FaceIdentity& a, const FaceIdentity& b) {
        return a.frames * a.medianArea > b.frames * b.medianArea;
    });
    return out;
}

}  // namespace hf::track
