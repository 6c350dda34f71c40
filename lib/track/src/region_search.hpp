// Internal: the modified DSM search of one region (thesis §4.3.2): Nelder–
// Mead over z = [b / modeUnit, t_x, t_y, θ·radius, (s − 1)·radius], so one
// unit of any parameter moves the points by about one pixel, from the
// previous solution and from each k-means start shape; the lowest E wins.
#pragma once

#include "hierface/stats/nelder_mead.hpp"

#include "profile_model.hpp"
#include "region_model.hpp"

#include <Eigen/Core>

namespace hf::track::detail {

struct RegionSolution {
    Eigen::VectorXd z;        // search parameters (see above), b clamped
    double error = 0.0;
    int winningStart = 0;
    int evaluations = 0;
};

// Not thread-safe; one per tracker. Buffers are sized at construction, so
// evaluations and searches do not allocate.
class RegionSearch {
public:
    RegionSearch(const RegionModel& model, const DsmOptions& options);

    int dims() const { return static_cast<int>(z0_.size()); }

    // z of a shape given as the region's points (image pixels).
    Eigen::VectorXd encode(const Eigen::Matrix<double, Eigen::Dynamic, 2>& points) const;
    // Image points (x0, y0, ...) of z with b clamped, into `xy` (2n).
    void decode(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> xy);
    // E at z on the frame (+inf when the shape leaves the frame).
    double energy(const ProfileFrame& frame, const Eigen::Ref<const Eigen::VectorXd>& z);

    // Minimises from `previous` and from every start shape with the pose of
    // `previous`; the result is written into `out` (out.z sized dims()).
    void search(const ProfileFrame& frame, const Eigen::VectorXd& previous, RegionSolution& out);

private:
    void clampShape(Eigen::Ref<Eigen::VectorXd> z) const;

    const RegionModel& model_;
    int modes_ = 0;
    int points_ = 0;
    bool normalise_ = true;
    stats::NelderMead nm_;
    Eigen::VectorXd z0_, b_, shape_, xy_;
    Eigen::VectorXf profile_, diff_, proj_;
};

}  // namespace hf::track::detail
