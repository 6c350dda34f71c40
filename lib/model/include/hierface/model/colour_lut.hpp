// Colour look-up table of a node (thesis §9.1; docs/method.md §5, §11): one row
// per training frame holding that frame's shape-free Y, I and Q vectors,
// stored as coefficients of the node's Y, I and Q PCA models (raw pixels
// would be ≈1 GB for a GRID speaker), with the frame's photometric α and β.
// Colour for a synthesised luminance comes from the row whose Y is nearest
// in Y-PCA space.
//
// Loading reads α and β; the Y, I and Q tables are mapped from the file on
// first use (io/lazy_table.hpp) — a node rendered with constant parameters
// touches one I and one Q row of its 16 851.
//
// Precision: float32, or float16 (issue 12: half the bytes; 11 significant
// bits, so a row's colour changes by about 2^-12 of its coefficients'
// size). A float16 table's Y is widened to float32 on first use (the
// search reads it all); its I and Q rows are widened when looked up.
//
// Thread safety: immutable after construction; nearest() is reentrant.
#pragma once

#include "hierface/io/lazy_table.hpp"
#include "hierface/io/model_file_fwd.hpp"

#include <Eigen/Core>
#include <string>

namespace hf::model {

enum class LutPrecision { Float32, Float16 };

class ColourLut {
public:
    ColourLut() = default;
    // Row r of each matrix belongs to training frame r. Requires equal row
    // counts >= 1, alpha/beta of that length (else hf::InvalidArgument).
    ColourLut(Eigen::MatrixXf y, Eigen::MatrixXf i, Eigen::MatrixXf q, Eigen::VectorXf alpha, Eigen::VectorXf beta);

    int rows() const { return static_cast<int>(alpha_.size()); }
    bool empty() const { return alpha_.size() == 0; }
    // Row-major (the nearest search reads each row's leading, high-variance
    // modes first and abandons the row early). The first call on a loaded
    // model fetches the table: hf::FormatError when it is missing or of
    // another shape.
    const io::FloatTable& y() const { return y_.get(); }  // rows × modes(Y PCA)
    // Row r's I and Q coefficients (modes of the I / Q PCA).
    Eigen::VectorXf iRow(int r) const;
    Eigen::VectorXf qRow(int r) const;
    int iModes() const { return iModes_; }
    int qModes() const { return qModes_; }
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

    LutPrecision precision() const { return precision_; }
    // Stores Y, I and Q at `p` from now on: to float16 rounds every value
    // now (reading all three tables), so the table renders exactly as it
    // will after saving and loading. Float16 to float32 keeps the values.
    void setPrecision(LutPrecision p);

    // Y, I and Q as float32 or float16 datasets (the precision()).
    void save(io::ModelWriter& writer, const std::string& group) const;
    // yModes, iModes, qModes: the columns the tables must have (the node's
    // Y, I, Q models' modes). The precision is the stored type's.
    static ColourLut load(const io::ModelReader& reader, const std::string& group, int yModes, int iModes, int qModes);

private:
    // The whole I or Q table in float32 (save, setPrecision).
    io::RowMatrix<float> wide(const io::LazyTable<float>& f, const io::LazyTable<std::uint16_t>& h) const;

    LutPrecision precision_ = LutPrecision::Float32;
    io::LazyTable<float> y_;
    io::LazyTable<float> i_, q_;                // Float32
    io::LazyTable<std::uint16_t> iHalf_, qHalf_;  // Float16: bit patterns
    int iModes_ = 0, qModes_ = 0;
    Eigen::VectorXf alpha_, beta_;
};

}  // namespace hf::model
