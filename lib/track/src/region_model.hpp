// Internal: the trained models of one tracked region and the DsmModel data.
#pragma once

#include "hierface/shape/pdm.hpp"
#include "hierface/stats/pca.hpp"
#include "hierface/track/dsm_tracker.hpp"

#include "profile_model.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace hf::track::detail {

struct RegionModel {
    // Primary data (stored in /tracker/regions/<name>).
    std::string name;
    std::vector<int> indices;          // landmark indices of the region
    shape::Pdm pdm;                    // shapes aligned by translation + rotation
    stats::PcaModel profile;           // global profile model, D = n r²
    Eigen::MatrixXd starts;            // modes × k: k-means centres of training b
    Eigen::VectorXd trainingResiduals; // ascending cross-validated E at true landmarks

    // Derived on construction / load.
    Eigen::MatrixXf profileBasis;      // float copies used by the search
    Eigen::VectorXf profileMean;
    double radius = 1.0;               // RMS distance of mean-shape points to their centroid, px
    double modeUnit = 1.0;             // √n: b change moving points by ~1 px RMS
    double residual95 = 1.0;           // 95th percentile of trainingResiduals

    void derive();
    // See TrackResult::confidence.
    double confidence(double error) const;
};

// Trains one region from prepared frames and all-68 landmark shapes.
RegionModel trainRegion(const std::string& name, const std::vector<ProfileFrame>& frames,
                        const std::vector<Landmarks>& shapes, const DsmOptions& options);

void saveRegion(const RegionModel& region, io::ModelWriter& writer, const std::string& group);
// Checks dimensions against patchSize; hf::FormatError naming the dataset.
RegionModel loadRegion(const io::ModelReader& reader, const std::string& group, const std::string& name,
                       int patchSize);

}  // namespace hf::track::detail

namespace hf::track {

struct DsmModel::Data {
    DsmOptions options;
    int frames = 0;
    int width = 0, height = 0;   // training frame size
    std::vector<detail::RegionModel> regions;
};

}  // namespace hf::track
