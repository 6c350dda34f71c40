// Colour look-up table of a node (thesis §9.1; docs/method.md §5, §11): one row
// per training frame holding that frame's shape-free Y, I and Q vectors,
// stored as coefficients of the node's Y, I and Q PCA models (raw pixels
// would be ≈1 GB for a GRID speaker), with the frame's photometric α and β.
// Colour for a synthesised luminance comes from the row whose Y is nearest
// in Y-PCA space.
//
// Thread safety: immutable after construction; nearest() is reentrant.
#pragma once

#include <Eigen/Core>
#include <string>

namespace hf::io {
class ModelWriter;
class ModelReader;
}  // namespace hf::io

namespace hf::model {

// Y coefficients row-major: the nearest search reads each row's leading
// (high-variance) modes first and abandons the row early.
using LutMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class ColourLut {
public:
    ColourLut() = default;
    // Row r of each matrix belongs to training frame r. Requires equal row
    // counts >= 1, alpha/beta of that length (else hf::InvalidArgument).
    ColourLut(Eigen::MatrixXf y, Eigen::MatrixXf i, Eigen::MatrixXf q, Eigen::VectorXf alpha, Eigen::VectorXf beta);

    int rows() const { return static_cast<int>(y_.rows()); }
    bool empty() const { return y_.rows() == 0; }
    const LutMatrix& y() const { return y_; }          // rows × modes(Y PCA)
    const Eigen::MatrixXf& i() const { return i_; }   // rows × modes(I PCA)
    const Eigen::MatrixXf& q() const { return q_; }   // rows × modes(Q PCA)
    const Eigen::VectorXf& alpha() const { return alpha_; }
    const Eigen::VectorXf& beta() const { return beta_; }

    // Row whose Y coefficients are nearest (Euclidean) to `yCoefficients`
    // (exact: a partial-distance search, each row abandoned once its running
    // sum over the leading modes exceeds the best so far; PCA coefficients
    // put most of the distance in the first modes). `hint` (e.g. the
    // previous frame's row; -1 none) only seeds the bound and never changes
    // the answer except between exactly equidistant rows.
    // Requires yCoefficients.size() == y().cols() and !empty().
    int nearest(const Eigen::Ref<const Eigen::VectorXf>& yCoefficients, int hint = -1) const;

    void save(io::ModelWriter& writer, const std::string& group) const;
    static ColourLut load(const io::ModelReader& reader, const std::string& group);

private:
    LutMatrix y_;
    Eigen::MatrixXf i_, q_;
    Eigen::VectorXf alpha_, beta_;
};

}  // namespace hf::model
