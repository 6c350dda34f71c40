// PCA models in the model container: datasets mean, basis (D × k) and
// eigenvalues plus total_variance / count attributes under a group, the
// same layout the PDM uses. Texture bases are stored as float32 (half the
// size; the pixels they model are 8-bit).
#pragma once

#include "hierface/io/model_file.hpp"
#include "hierface/stats/pca.hpp"

#include <string>

namespace hf::io {

void savePca(ModelWriter& writer, const std::string& group, const stats::PcaModel& pca, bool asFloat32);

// Throws hf::FormatError naming the file and group when missing or
// inconsistent (dimensions, eigenvalue order).
stats::PcaModel loadPca(const ModelReader& reader, const std::string& group);

}  // namespace hf::io
