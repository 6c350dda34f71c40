// The "opening follows loudness" baseline of the speech-driven evaluation:
// the mouth-opening mode of c is a linear function of the frame's log
// energy (c0, smoothed over ±2 frames), every other mode stays at 0. Fitted
// by least squares on the training frames.
//
// Thread safety: value type.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace hf::eval {

class LoudnessBaseline {
public:
    // energy: per training utterance, T values; modeValue: the same frames'
    // c[mode] (NaN = not a training frame). Requires >= 2 finite pairs.
    LoudnessBaseline(const std::vector<Eigen::VectorXd>& energy, const std::vector<Eigen::VectorXd>& modeValue, int mode,
                     int dims);
    // T × dims trajectory for one utterance's energy.
    Eigen::MatrixXd predict(const Eigen::VectorXd& energy) const;
    double slope() const { return slope_; }

private:
    int mode_, dims_;
    double intercept_ = 0.0, slope_ = 0.0;
};

// Moving average over ±half frames (edges: the frames available).
Eigen::VectorXd smooth(const Eigen::VectorXd& x, int half);

}  // namespace hf::eval
