// Writers for feature matrices: CSV with a header row, or NumPy .npy.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace hf::cli {

// Column names: "c0".."c12" (+ "d0".., "dd0"..) for MFCCs, "b0".. for
// speech-PCA features.
std::vector<std::string> featureColumnNames(int dims, int numCeps, bool pcaFeatures);

// CSV text: "time,<names>" then one row per frame (time in s, 50 Hz); NaN
// rows (invalid frames) are written as "nan".
std::string featuresCsv(const Eigen::MatrixXf& f, double frameSeconds, const std::vector<std::string>& names);

// .npy (version 1.0, little-endian float32, C order, shape (frames, dims)).
std::string featuresNpy(const Eigen::MatrixXf& f);

// Writes atomically to `path`, choosing .npy by extension, CSV otherwise;
// "-" writes CSV to stdout.
void writeFeatures(const std::string& path, const Eigen::MatrixXf& f, double frameSeconds,
                   const std::vector<std::string>& names);

}  // namespace hf::cli
