// Photometric normalisation of shape-free luminance vectors (thesis §4.1.2;
// docs/method.md §3), which removes global brightness (offset β) and contrast
// (scale α) before the grey-level PCA, keeping α and β so renders can be
// returned to true luminance.
//
// Each sample g_i (n pixels, 0..255) is mapped to g_i' = (g_i - β_i 1) / α_i
// with β_i = mean(g_i) and α_i = (g_i - β_i 1)·ḡ, where ḡ, the normalised mean,
// has zero mean and unit length and is the (normalised) mean of the g_i'.
// The thesis iterates "normalise every g_i to the current ḡ, re-estimate ḡ";
// because each step is affine and the second and later β are zero, the
// cumulative α_i after an iteration equals (g_i - β_i 1)·ḡ, so we iterate on ḡ
// alone and never modify or copy the samples (memory stays O(n + N)).
//
// Thread safety: free functions without shared state; reentrant.
#pragma once

#include <Eigen/Core>

namespace hf::texture {

struct PhotometricOptions {
    int maxIterations = 100;
    // Stop when ‖ḡ_new − ḡ‖ (both unit length) is below this.
    double tolerance = 1e-10;
};

struct PhotometricFit {
    Eigen::VectorXd mean;   // ḡ: n values, zero mean, unit length
    Eigen::VectorXd alpha;  // α_i per sample (> 0)
    Eigen::VectorXd beta;   // β_i per sample (mean luminance)
    int iterations = 0;     // ḡ updates until the change fell below tolerance
};

// Estimates ḡ, α and β from the columns of `samples` (n × N, one luminance
// vector per column). ḡ starts as the first sample with non-zero variance.
// Requires: n ≥ 2, N ≥ 1 (else hf::InvalidArgument).
// Throws hf::DataError when every sample is constant, when a sample has
// α_i ≤ 0 (it does not resemble the mean: a wrong warp or a blank frame; the
// message names the column), or when ḡ does not settle within
// options.maxIterations.
PhotometricFit fitPhotometric(const Eigen::Ref<const Eigen::MatrixXf>& samples,
                              const PhotometricOptions& options = {});

// Overwrites column i of `samples` with (g_i − β_i)/α_i from `fit`.
// Requires fit.alpha.size() == fit.beta.size() == samples.cols() (else
// hf::InvalidArgument).
void applyPhotometric(const PhotometricFit& fit, Eigen::Ref<Eigen::MatrixXf> samples);

// One new sample against a known ḡ (e.g. a frame to analyse with a built
// model). Requires g.size() == mean.size() ≥ 2 (else hf::InvalidArgument).
// Throws hf::DataError when α ≤ 0.
struct NormalisedSample {
    Eigen::VectorXd g;  // (g − β)/α
    double alpha = 1.0;
    double beta = 0.0;
};
NormalisedSample normaliseSample(const Eigen::Ref<const Eigen::VectorXd>& g,
                                 const Eigen::Ref<const Eigen::VectorXd>& mean);

// Inverse: α g' + β. Exact inverse of normaliseSample up to rounding.
Eigen::VectorXd denormaliseSample(const Eigen::Ref<const Eigen::VectorXd>& normalised,
                                  double alpha, double beta);

}  // namespace hf::texture
