// Sets of Gaussians and HMM chains in the model container, for /synth:
//   <group>/means (k × D), <group>/covariances (k·D × D, state j's matrix in
//   rows j·D .. j·D + D − 1), attribute ridge 0 (covariances are stored with
//   their regularisation included);
//   chains: <group>/log_prior (k), <group>/log_transition (k × k).
#pragma once

#include "hierface/io/model_file.hpp"
#include "hierface/stats/gaussian.hpp"

#include <string>
#include <vector>

namespace hf::speech2face::detail {

void saveGaussians(io::ModelWriter& writer, const std::string& group, const std::vector<stats::Gaussian>& gaussians);
// Throws hf::FormatError naming the file and group when missing,
// inconsistent, or a covariance is not positive definite.
std::vector<stats::Gaussian> loadGaussians(const io::ModelReader& reader, const std::string& group, int count = -1,
                                           int dims = -1);

}  // namespace hf::speech2face::detail
