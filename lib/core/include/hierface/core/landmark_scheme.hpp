// The iBUG-68 facial landmark scheme: point count, regions and names.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace hf {

constexpr int kNumLandmarks = 68;

// 68 points as rows (x, y) in pixels of the frame they were found in.
using Landmarks = Eigen::Matrix<double, kNumLandmarks, 2>;

// A named, contiguous index range of the scheme (0-based, inclusive).
struct LandmarkRegion {
    const char* name;
    int first;
    int last;
};

// jaw 0-16, brow_l 17-21, brow_r 22-26, nose 27-35, eye_l 36-41,
// eye_r 42-47, mouth 48-67 ("l"/"r" = image left/right).
const std::vector<LandmarkRegion>& ibug68Regions();

// Indices of a region by name; throws hf::InvalidArgument for unknown names.
std::vector<int> regionIndices(const std::string& name);

// Name of the region that contains point i (0 <= i < 68).
const char* regionOf(int i);

// Distance between the outer eye corners (points 36 and 45), the scale
// unit used by the lip-sync judge and tracking reports.
double eyeDistance(const Landmarks& p);

}  // namespace hf
