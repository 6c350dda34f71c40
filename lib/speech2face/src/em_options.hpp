// The fields the HMCM's HMM fit and the SAM's GMM fit take alike from their
// model's options (HmcmOptions::hmmOptions, SamOptions::gmmOptions).
#pragma once

namespace hf::speech2face::detail {

// EM iterations and restarts, seed and covariance ridge of `model`
// (HmcmOptions or SamOptions) in a stats::HmmOptions or stats::GmmOptions.
template <typename EmOptions, typename ModelOptions>
EmOptions emOptionsOf(const ModelOptions& model)
{
    EmOptions o;
    o.maxIterations = model.iterations;
    o.restarts = model.restarts;
    o.seed = model.seed;
    o.regularisation = model.regularisation;
    return o;
}

}  // namespace hf::speech2face::detail
