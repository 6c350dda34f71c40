#include "hierface/eval/rm_anova.hpp"

#include "hierface/core/error.hpp"

#include <Eigen/Dense>
#include <boost/math/distributions/fisher_f.hpp>

#include <cmath>
#include <limits>
#include <string>

namespace hf::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

void requireShape(const std::vector<std::vector<std::vector<double>>>& y)
{
    if (y.size() < 2) throw InvalidArgument("repeated-measures ANOVA needs at least 2 subjects, got " + std::to_string(y.size()) + ".");
    const size_t a = y[0].size();
    const size_t b = a > 0 ? y[0][0].size() : 0;
    if (a < 2 || b < 2)
        throw InvalidArgument("repeated-measures ANOVA needs at least 2 levels of each factor, got " + std::to_string(a) + " x " +
                              std::to_string(b) + ".");
    for (size_t s = 0; s < y.size(); ++s) {
        bool same = y[s].size() == a;
        for (size_t i = 0; same && i < a; ++i) same = y[s][i].size() == b;
        if (!same) throw InvalidArgument("repeated-measures ANOVA: subject " + std::to_string(s) + " has not the " + std::to_string(a) + " x " +
                                         std::to_string(b) + " cells of subject 0.");
        for (size_t i = 0; i < a; ++i)
            for (size_t j = 0; j < b; ++j)
                if (!std::isfinite(y[s][i][j]))
                    throw InvalidArgument("repeated-measures ANOVA: subject " + std::to_string(s) + " has a score that is not finite.");
    }
}

// Helmert contrasts scaled to unit length: `levels` × (levels − 1), columns
// orthonormal and orthogonal to the constant, the basis in which the
// sphericity of an effect is judged.
Eigen::MatrixXd orthonormalContrasts(int levels)
{
    Eigen::MatrixXd c = Eigen::MatrixXd::Zero(levels, levels - 1);
    for (int k = 1; k < levels; ++k) {
        const double norm = std::sqrt(double(k) * (k + 1));
        for (int r = 0; r < k; ++r) c(r, k - 1) = 1.0 / norm;
        c(k, k - 1) = -double(k) / norm;
    }
    return c;
}

// Greenhouse–Geisser ε = tr(S)² / (k · tr(S²)), S the covariance over subjects
// of the k contrast scores (rows of `scores`: one subject each).
double greenhouseGeisser(const Eigen::MatrixXd& scores)
{
    const int k = int(scores.cols());
    if (k == 1) return 1.0;
    const Eigen::MatrixXd centred = scores.rowwise() - scores.colwise().mean();
    const Eigen::MatrixXd cov = centred.transpose() * centred / double(scores.rows() - 1);
    const double tr = cov.trace();
    const double tr2 = (cov * cov).trace();
    if (!(tr2 > 0)) return kNaN;
    return tr * tr / (k * tr2);
}

RmEffect effect(double ss, double df, double ssError, double dfError, double epsilon)
{
    RmEffect e;
    e.ss = ss;
    e.df = df;
    e.ssError = ssError;
    e.dfError = dfError;
    e.epsilonGG = epsilon;
    // Rounding leaves |SS| ~ 1e-15 of the total where the true value is 0.
    if (ssError <= 0 && ss <= 0) {
        e.f = e.p = e.partialEta2 = kNaN;
    } else if (ssError <= 0) {
        e.f = kInf;
        e.p = 0;
        e.partialEta2 = 1;
    } else {
        e.f = (ss / df) / (ssError / dfError);
        e.p = boost::math::cdf(boost::math::complement(boost::math::fisher_f_distribution<double>(df, dfError), e.f));
        e.partialEta2 = ss / (ss + ssError);
    }
    return e;
}

}  // namespace

RmAnova2 rmAnova2(const std::vector<std::vector<std::vector<double>>>& y)
{
    requireShape(y);
    const int n = int(y.size()), a = int(y[0].size()), b = int(y[0][0].size());

    // Marginal means.
    double m = 0;
    std::vector<double> mA(a, 0), mB(b, 0), mS(n, 0);
    std::vector<std::vector<double>> mAB(a, std::vector<double>(b, 0)), mAS(a, std::vector<double>(n, 0)),
        mBS(b, std::vector<double>(n, 0));
    for (int s = 0; s < n; ++s)
        for (int i = 0; i < a; ++i)
            for (int j = 0; j < b; ++j) {
                const double v = y[s][i][j];
                m += v;
                mA[i] += v;
                mB[j] += v;
                mS[s] += v;
                mAB[i][j] += v;
                mAS[i][s] += v;
                mBS[j][s] += v;
            }
    m /= double(n) * a * b;
    for (auto& v : mA) v /= double(n) * b;
    for (auto& v : mB) v /= double(n) * a;
    for (auto& v : mS) v /= double(a) * b;
    for (auto& row : mAB)
        for (auto& v : row) v /= n;
    for (auto& row : mAS)
        for (auto& v : row) v /= b;
    for (auto& row : mBS)
        for (auto& v : row) v /= a;

    double ssTotal = 0, ssA = 0, ssB = 0, ssAB = 0, ssS = 0, ssAS = 0, ssBS = 0;
    for (int s = 0; s < n; ++s)
        for (int i = 0; i < a; ++i)
            for (int j = 0; j < b; ++j) ssTotal += (y[s][i][j] - m) * (y[s][i][j] - m);
    for (int i = 0; i < a; ++i) ssA += (mA[i] - m) * (mA[i] - m);
    ssA *= double(b) * n;
    for (int j = 0; j < b; ++j) ssB += (mB[j] - m) * (mB[j] - m);
    ssB *= double(a) * n;
    for (int i = 0; i < a; ++i)
        for (int j = 0; j < b; ++j) {
            const double d = mAB[i][j] - mA[i] - mB[j] + m;
            ssAB += d * d;
        }
    ssAB *= n;
    for (int s = 0; s < n; ++s) ssS += (mS[s] - m) * (mS[s] - m);
    ssS *= double(a) * b;
    for (int i = 0; i < a; ++i)
        for (int s = 0; s < n; ++s) {
            const double d = mAS[i][s] - mA[i] - mS[s] + m;
            ssAS += d * d;
        }
    ssAS *= b;
    for (int j = 0; j < b; ++j)
        for (int s = 0; s < n; ++s) {
            const double d = mBS[j][s] - mB[j] - mS[s] + m;
            ssBS += d * d;
        }
    ssBS *= a;
    // The residual is what is left; clamp the rounding of an exact zero.
    const double tol = 1e-12 * std::max(ssTotal, 1e-300);
    auto clean = [tol](double v) { return std::abs(v) < tol ? 0.0 : v; };
    const double ssABS = clean(ssTotal - ssA - ssB - ssAB - ssS - ssAS - ssBS);

    // Contrast scores per subject for the Greenhouse–Geisser ε of each effect.
    const Eigen::MatrixXd cA = orthonormalContrasts(a), cB = orthonormalContrasts(b);
    Eigen::MatrixXd cAB(a * b, (a - 1) * (b - 1));
    for (int i = 0; i < a; ++i)
        for (int j = 0; j < b; ++j)
            for (int p = 0; p < a - 1; ++p)
                for (int q = 0; q < b - 1; ++q) cAB(i * b + j, p * (b - 1) + q) = cA(i, p) * cB(j, q);
    Eigen::MatrixXd scoresA(n, a), scoresB(n, b), scoresAB(n, a * b);
    for (int s = 0; s < n; ++s) {
        for (int i = 0; i < a; ++i) scoresA(s, i) = mAS[i][s];
        for (int j = 0; j < b; ++j) scoresB(s, j) = mBS[j][s];
        for (int i = 0; i < a; ++i)
            for (int j = 0; j < b; ++j) scoresAB(s, i * b + j) = y[s][i][j];
    }

    RmAnova2 r;
    r.subjects = n;
    r.levelsA = a;
    r.levelsB = b;
    r.grandMean = m;
    const double dfA = a - 1, dfB = b - 1, dfS = n - 1;
    r.a = effect(clean(ssA), dfA, clean(ssAS), dfA * dfS, greenhouseGeisser(scoresA * cA));
    r.b = effect(clean(ssB), dfB, clean(ssBS), dfB * dfS, greenhouseGeisser(scoresB * cB));
    r.ab = effect(clean(ssAB), dfA * dfB, ssABS, dfA * dfB * dfS, greenhouseGeisser(scoresAB * cAB));
    return r;
}

}  // namespace hf::eval
