#include "hierface/texture/forehead.hpp"

#include "hierface/core/error.hpp"

namespace hf::texture {

ForeheadPoints virtualForehead(const Landmarks& p)
{
    const Eigen::Vector2d axis = (p.row(45) - p.row(36)).transpose();
    const double len = axis.norm();
    if (!(len > 0.0))
        throw DataError("Virtual forehead: the outer eye corners (points 36 and 45) coincide.");
    // y points down: rotating the left-to-right eye axis by -90° gives "up".
    const Eigen::Vector2d up(axis.y() / len, -axis.x() / len);

    ForeheadPoints out;
    for (int side = 0; side < 2; ++side) {
        const int brow = side == 0 ? 17 : 22;
        const int eye = side == 0 ? 36 : 42;
        const Eigen::Vector2d browMean = p.middleRows<5>(brow).colwise().mean().transpose();
        const Eigen::Vector2d eyeMean = p.middleRows<6>(eye).colwise().mean().transpose();
        const Eigen::Vector2d shift = (browMean - eyeMean).norm() * up;
        for (int k = 0; k < 5; ++k)
            out.row(side * 5 + k) = p.row(brow + k) + shift.transpose();
    }
    return out;
}

Eigen::Matrix<double, kNumLandmarks + kNumVirtualForehead, 2> withVirtualForehead(const Landmarks& p)
{
    Eigen::Matrix<double, kNumLandmarks + kNumVirtualForehead, 2> out;
    out.topRows<kNumLandmarks>() = p;
    out.bottomRows<kNumVirtualForehead>() = virtualForehead(p);
    return out;
}

}  // namespace hf::texture
