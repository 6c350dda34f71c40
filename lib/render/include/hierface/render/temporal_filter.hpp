// The inverse-s.d. smoothing filter of thesis §8.3 / §9.1 (docs/method.md §9),
// for parameter and colour trajectories: where a parameter changes fast
// (high local s.d.) it is smoothed little, where it is steady it is
// smoothed more, which removes flicker without blunting real movements.
//
// Per parameter j and frame t:
//   s_t = s.d. of x_{t−1}, x_t, x_{t+1} (edges: the two available values)
//   v_t = s_t / max_t s_t  (0 when the parameter never changes)
//   σ_t = 1 − v_t
//   y_t = Σ_{d=−1..1} w_d x_{t+d} / Σ w_d,  w_d = exp(−d² / (2σ_t²))  (σ_t = 0: y_t = x_t)
//
// Thread safety: pure function.
#pragma once

#include <Eigen/Core>

namespace hf::render {

// Rows are frames, columns parameters. Requires finite values (else
// hf::InvalidArgument). Fewer than 3 rows are returned unchanged.
Eigen::MatrixXd inverseSdFilter(const Eigen::MatrixXd& trajectory);

}  // namespace hf::render
