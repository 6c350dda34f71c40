#include "hierface/core/landmark_scheme.hpp"

#include "hierface/core/error.hpp"

namespace hf {

const std::vector<LandmarkRegion>& ibug68Regions()
{
    static const std::vector<LandmarkRegion> regions = {
        {"jaw", 0, 16},   {"brow_l", 17, 21}, {"brow_r", 22, 26}, {"nose", 27, 35},
        {"eye_l", 36, 41}, {"eye_r", 42, 47}, {"mouth", 48, 67},
    };
    return regions;
}

std::vector<int> regionIndices(const std::string& name)
{
    for (const auto& r : ibug68Regions()) {
        if (name == r.name) {
            std::vector<int> idx;
            for (int i = r.first; i <= r.last; ++i) idx.push_back(i);
            return idx;
        }
    }
    throw InvalidArgument("unknown landmark region '" + name +
                          "' (known: jaw, brow_l, brow_r, nose, eye_l, eye_r, mouth)");
}

const char* regionOf(int i)
{
    for (const auto& r : ibug68Regions())
        if (i >= r.first && i <= r.last) return r.name;
    throw InvalidArgument("landmark index " + std::to_string(i) + " is outside 0..67");
}

double eyeDistance(const Landmarks& p)
{
    return (p.row(36) - p.row(45)).norm();
}

}  // namespace hf
