#include "hierface/texture/photometric.hpp"

#include "hierface/core/error.hpp"

#include <cmath>
#include <string>

namespace hf::texture {

namespace {

// Below this (relative to the sample's own size) α is treated as zero.
constexpr double kMinAlpha = 1e-12;

void makeZeroMeanUnit(Eigen::VectorXd& v)
{
    v.array() -= v.mean();
    v /= v.norm();
}

}  // namespace

PhotometricFit fitPhotometric(const Eigen::Ref<const Eigen::MatrixXf>& samples,
                              const PhotometricOptions& options)
{
    const Eigen::Index n = samples.rows(), count = samples.cols();
    if (n < 2 || count < 1)
        throw InvalidArgument("Photometric normalisation needs at least 2 pixels and 1 sample, got " +
                              std::to_string(n) + " x " + std::to_string(count) + ".");
    if (options.maxIterations < 1 || !(options.tolerance > 0.0))
        throw InvalidArgument("Photometric options need maxIterations >= 1 and tolerance > 0.");

    PhotometricFit fit;
    fit.beta.resize(count);
    for (Eigen::Index i = 0; i < count; ++i) fit.beta(i) = samples.col(i).cast<double>().mean();

    Eigen::Index start = -1;
    for (Eigen::Index i = 0; i < count && start < 0; ++i)
        if ((samples.col(i).cast<double>().array() - fit.beta(i)).matrix().squaredNorm() > 0.0)
            start = i;
    if (start < 0)
        throw DataError("Photometric normalisation: every luminance sample is constant.");

    fit.mean = samples.col(start).cast<double>();
    makeZeroMeanUnit(fit.mean);
    fit.alpha.resize(count);
    Eigen::VectorXd next(n);
    for (int it = 1; it <= options.maxIterations; ++it) {
        // Σḡ = 0, so (g − β1)·ḡ = g·ḡ; the β term is kept for rounding.
        const double meanSum = fit.mean.sum();
        next.setZero();
        for (Eigen::Index i = 0; i < count; ++i) {
            const double a = samples.col(i).cast<double>().dot(fit.mean) - fit.beta(i) * meanSum;
            const double scale = std::sqrt(static_cast<double>(n)) * (std::abs(fit.beta(i)) + 1.0);
            if (!(a > kMinAlpha * scale))
                throw DataError("Photometric normalisation: sample " + std::to_string(i) +
                                " is not positively correlated with the mean texture (alpha = " +
                                std::to_string(a) + ").");
            fit.alpha(i) = a;
            next += (samples.col(i).cast<double>().array() - fit.beta(i)).matrix() / a;
        }
        makeZeroMeanUnit(next);
        const double change = (next - fit.mean).norm();
        fit.mean.swap(next);
        fit.iterations = it;
        if (change < options.tolerance) {
            // α against the final ḡ, so g' = (g − β)/α matches `mean` exactly.
            const double s = fit.mean.sum();
            for (Eigen::Index i = 0; i < count; ++i)
                fit.alpha(i) = samples.col(i).cast<double>().dot(fit.mean) - fit.beta(i) * s;
            return fit;
        }
    }
    throw DataError("Photometric normalisation did not converge in " +
                    std::to_string(options.maxIterations) + " iterations.");
}

void applyPhotometric(const PhotometricFit& fit, Eigen::Ref<Eigen::MatrixXf> samples)
{
    if (fit.alpha.size() != samples.cols() || fit.beta.size() != samples.cols())
        throw InvalidArgument("applyPhotometric: the fit has " + std::to_string(fit.alpha.size()) +
                              " samples but the matrix has " + std::to_string(samples.cols()) +
                              " columns.");
    for (Eigen::Index i = 0; i < samples.cols(); ++i) {
        const float b = static_cast<float>(fit.beta(i));
        const float inv = static_cast<float>(1.0 / fit.alpha(i));
        samples.col(i) = (samples.col(i).array() - b) * inv;
    }
}

NormalisedSample normaliseSample(const Eigen::Ref<const Eigen::VectorXd>& g,
                                 const Eigen::Ref<const Eigen::VectorXd>& mean)
{
    if (g.size() != mean.size() || g.size() < 2)
        throw InvalidArgument("normaliseSample: sample has " + std::to_string(g.size()) +
                              " pixels, mean texture has " + std::to_string(mean.size()) +
                              " (need equal and >= 2).");
    NormalisedSample out;
    out.beta = g.mean();
    out.g = g.array() - out.beta;
    out.alpha = out.g.dot(mean);
    const double scale = std::sqrt(static_cast<double>(g.size())) * (std::abs(out.beta) + 1.0);
    if (!(out.alpha > kMinAlpha * scale))
        throw DataError("normaliseSample: the sample is not positively correlated with the mean "
                        "texture (alpha = " + std::to_string(out.alpha) + ").");
    out.g /= out.alpha;
    return out;
}

Eigen::VectorXd denormaliseSample(const Eigen::Ref<const Eigen::VectorXd>& normalised,
                                  double alpha, double beta)
{
    return (normalised.array() * alpha + beta).matrix();
}

}  // namespace hf::texture
