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
// Live trajectories: InverseSdFilter filters rows as they come, one frame
// behind (y_t needs x_{t+1}), with max s in v_t taken over the frames
// filtered so far; inverseSdFilter is an InverseSdFilter given the whole
// trajectory before any row is filtered (max over all frames, as above).
//
// Thread safety: pure function; an InverseSdFilter is one per stream.
#pragma once

#include <Eigen/Core>

namespace hf::render {

// Rows are frames, columns parameters. Requires finite values (else
// hf::InvalidArgument). Fewer than 3 rows are returned unchanged.
Eigen::MatrixXd inverseSdFilter(const Eigen::MatrixXd& trajectory);

class InverseSdFilter {
public:
    explicit InverseSdFilter(int dims);  // dims >= 1 (hf::InvalidArgument)
    // Appends rows of `dims` finite values (hf::InvalidArgument).
    void push(const Eigen::MatrixXd& rows);
    // Filters rows [emitted(), upTo) with the frames pushed so far.
    // Requires emitted() <= upTo < pushed() (the row after each is known)
    // and, when upTo > emitted(), pushed() >= 3 (hf::InvalidArgument).
    Eigen::MatrixXd emit(long upTo);
    // The trajectory ends: filters every row not emitted yet (unchanged
    // when fewer than 3 rows were pushed in all).
    Eigen::MatrixXd finish();
    long pushed() const { return base_ + buffer_.rows(); }
    long emitted() const { return emitted_; }
    int held() const { return static_cast<int>(buffer_.rows()); }  // rows kept
    void reset();

private:
    Eigen::MatrixXd filter(long upTo);

    int dims_;
    Eigen::MatrixXd buffer_;  // rows [base_, pushed())
    long base_ = 0, emitted_ = 0;
    Eigen::VectorXd top_;     // per column: the largest s of the rows emitted
};

}  // namespace hf::render
