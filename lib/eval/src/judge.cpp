#include "hierface/eval/judge.hpp"

#include "hierface/core/error.hpp"
#include "hierface/stats/summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace hf::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kMouthFirst = 48;
constexpr int kMouthCount = 20;  // points 48..67
constexpr int kMinFrames = 3;

// Mean distance between the two mouths once each is centred on its own
// centroid, so head translation does not count, only mouth shape.
double mouthDistance(const Landmarks& t, const Landmarks& s)
{
    const auto mt = t.middleRows<kMouthCount>(kMouthFirst);
    const auto ms = s.middleRows<kMouthCount>(kMouthFirst);
    const Eigen::RowVector2d ct = mt.colwise().mean();
    const Eigen::RowVector2d cs = ms.colwise().mean();
    return ((ms.rowwise() - cs) - (mt.rowwise() - ct)).rowwise().norm().mean();
}

}  // namespace

double mouthOpening(const Landmarks& p)
{
    return ((p.row(61) - p.row(67)).norm() + (p.row(62) - p.row(66)).norm() + (p.row(63) - p.row(65)).norm()) / 3.0;
}

bool hasFace(const Landmarks& p)
{
    return p.allFinite();
}

double pearson(const std::vector<double>& x, const std::vector<double>& y)
{
    const std::size_t n = std::min(x.size(), y.size());
    if (n < 2) return kNaN;
    const Eigen::Map<const Eigen::ArrayXd> a(x.data(), static_cast<Eigen::Index>(n));
    const Eigen::Map<const Eigen::ArrayXd> b(y.data(), static_cast<Eigen::Index>(n));
    const Eigen::ArrayXd da = a - a.mean();
    const Eigen::ArrayXd db = b - b.mean();
    const double saa = da.square().sum(), sbb = db.square().sum();
    // A constant series leaves only rounding noise after centring; its
    // "correlation" would be noise too, so it is reported as undefined.
    const double tol = 1e-12;
    const double na = tol * a.abs().maxCoeff(), nb = tol * b.abs().maxCoeff();
    if (saa <= n * na * na || sbb <= n * nb * nb) return kNaN;
    return std::clamp((da * db).sum() / std::sqrt(saa * sbb), -1.0, 1.0);
}

JudgeResult judge(const std::vector<Landmarks>& truth, const std::vector<Landmarks>& synth, int maxLag)
{
    if (maxLag < 0) throw InvalidArgument("the judge's maximum lag must be >= 0, not " + std::to_string(maxLag) + ".");
    JudgeResult r;
    r.truthFrames = static_cast<int>(truth.size());
    r.synthFrames = static_cast<int>(synth.size());
    r.frames = std::min(r.truthFrames, r.synthFrames);

    std::vector<double> eyes;
    eyes.reserve(truth.size());
    for (const auto& p : truth)
        if (hasFace(p)) eyes.push_back(eyeDistance(p));
    if (eyes.empty()) throw DataError("the judge's TRUTH series has no frame with a face.");
    r.eyePx = stats::summarise(eyes).median;
    if (!(r.eyePx > 0.0))
        throw DataError("the judge's TRUTH series has a zero median eye distance (points 36 and 45 coincide).");

    const int n = r.frames;
    std::vector<double> ot(n), os(n);
    std::vector<char> vt(n), vs(n);
    double lmdSum = 0.0;
    for (int k = 0; k < n; ++k) {
        vt[k] = hasFace(truth[k]);
        vs[k] = hasFace(synth[k]);
        ot[k] = vt[k] ? mouthOpening(truth[k]) / r.eyePx : kNaN;
        os[k] = vs[k] ? mouthOpening(synth[k]) / r.eyePx : kNaN;
        if (vt[k] && vs[k]) {
            ++r.valid;
            lmdSum += mouthDistance(truth[k], synth[k]);
        }
    }
    if (r.valid < kMinFrames)
        throw DataError("the judge needs at least " + std::to_string(kMinFrames) +
                        " frames with a face in both videos, but only " + std::to_string(r.valid) + " of " +
                        std::to_string(n) + " compared frames have one.");
    r.lmd = lmdSum / r.valid / r.eyePx;

    std::vector<double> x, y;
    x.reserve(n);
    y.reserve(n);
    r.rByLag.assign(2 * maxLag + 1, kNaN);
    for (int lag = -maxLag; lag <= maxLag; ++lag) {
        x.clear();
        y.clear();
        for (int t = std::max(0, -lag); t < n && t + lag < n; ++t) {
            if (!vt[t] || !vs[t + lag]) continue;
            x.push_back(ot[t]);
            y.push_back(os[t + lag]);
        }
        if (static_cast<int>(x.size()) >= kMinFrames) r.rByLag[lag + maxLag] = pearson(x, y);
    }
    r.r0 = r.rByLag[maxLag];

    // Visit 0, -1, +1, -2, +2, ... and only replace on a strict gain, which
    // settles ties towards the smaller shift.
    r.lag = 0;
    r.rLag = kNaN;
    for (int step = 0; step <= 2 * maxLag; ++step) {
        const int lag = (step % 2 ? -1 : 1) * ((step + 1) / 2);
        const double v = r.rByLag[lag + maxLag];
        if (std::isnan(v)) continue;
        if (std::isnan(r.rLag) || v > r.rLag) {
            r.rLag = v;
            r.lag = lag;
        }
    }
    return r;
}

}  // namespace hf::eval
