// A node's sample-based detail layer (issue 12): the fine luminance detail
// of real training frames that the PCA drops, stored compactly and added
// back at render time.
//
// For a stored training frame j the residual is what its own render misses,
//   r_j = Y_j − (α_j (ḡ_g + P_g Q_g c_j) + β_j)      (shape-free, 0..255)
// (Y_j the frame's shape-free luminance, c_j its training parameters, α_j, β_j
// its own photometric normalisation), high-passed (minus its Gaussian blur of
// σ highPassSigma px inside the mask, so only detail is kept: the
// residual's slow part — shading of that one frame — does not transfer to
// another) and quantised to int8 in steps of `step` grey levels.
//
// At render time the stored frame whose c is nearest the synthesised c
// (RMS over the modes in s.d. units) is looked up, and its residual is
// added with a weight that falls from 1 at distance `near` to 0 at `far`:
// where the synthesised mouth is unlike every stored one, no foreign detail
// is pasted on it. Keyed by training-frame index and by c, so both
// resynthesis (c analysed from footage) and speech-driven synthesis (c of
// real training frames) use it.
//
// Thread safety: immutable after construction; const methods reentrant.
#pragma once

#include "hierface/io/lazy_table.hpp"
#include "hierface/io/model_file.hpp"

#include <Eigen/Core>

#include <limits>
#include <string>
#include <vector>

namespace hf::model {

// Version of the /nodes/<n>/detail group (its attribute `version`).
inline constexpr int kDetailFormatVersion = 1;

class DetailLayer {
public:
    DetailLayer() = default;
    // frames[k]: the training frame of residual row k (ascending, distinct);
    // keys: their c (rows × modes); sd: each mode's s.d. (> 0); step > 0.
    // Throws hf::InvalidArgument on inconsistent sizes.
    // gain: the strength the layer is rendered with (> 0; measured per node
    // at build time, docs/method.md §11).
    DetailLayer(std::vector<int> frames, io::Int8Rows residual, double step, double highPassSigma,
                const Eigen::MatrixXf& keys, const Eigen::VectorXd& sd, double gain = 1.0);

    bool empty() const { return frames_.empty(); }
    int rows() const { return static_cast<int>(frames_.size()); }
    int pixels() const { return pixels_; }
    double step() const { return step_; }
    double highPassSigma() const { return highPassSigma_; }
    double gain() const { return gain_; }
    const std::vector<int>& frames() const { return frames_; }
    // rows × pixels; a loaded layer maps it from the file on first use
    // (hf::FormatError when it is missing or of another shape).
    const io::Int8Table& residual() const { return residual_.get(); }

    struct Match {
        int row = -1;
        double distance = std::numeric_limits<double>::infinity();  // RMS over modes, s.d. units
    };
    // The stored row nearest c (c.size() == the keys' modes, else
    // hf::InvalidArgument). Exact; rows are abandoned once their partial
    // distance exceeds the best.
    Match nearest(const Eigen::Ref<const Eigen::VectorXd>& c) const;
    // The RMS distance (s.d. units) of c to stored row `row`.
    double distance(int row, const Eigen::Ref<const Eigen::VectorXd>& c) const;

    // y += weight × residual of `row` in grey levels (y.size() == pixels()).
    void addTo(int row, float weight, Eigen::Ref<Eigen::VectorXf> y) const;

    // /nodes/<n>/detail: frames (int32), residual (int8, rows × pixels),
    // attributes version, step, high_pass_sigma, gain. The keys are the node's
    // training_params rows, not stored twice.
    void save(io::ModelWriter& w, const std::string& group) const;
    // trainingParams: the node's per-frame c; sd its modes' s.d. The
    // residuals are read on first use.
    static DetailLayer load(const io::ModelReader& r, const std::string& group, const io::FloatTable& trainingParams,
                            const Eigen::VectorXd& sd, int pixels);

private:
    DetailLayer(std::vector<int> frames, io::LazyTable<std::int8_t> residual, int pixels, double step, double highPassSigma,
                const Eigen::MatrixXf& keys, const Eigen::VectorXd& sd, double gain);
    std::vector<int> frames_;
    io::LazyTable<std::int8_t> residual_;
    int pixels_ = 0;
    double step_ = 1.0, highPassSigma_ = 0.0, gain_ = 1.0;
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> keys_;  // c / sd per row
    Eigen::VectorXf inverseSd_;
};

// The weight of a match at RMS distance d: 1 up to `near`, 0 from `far`,
// linear between (near < far).
float detailWeight(double distance, double near, double far);

}  // namespace hf::model
