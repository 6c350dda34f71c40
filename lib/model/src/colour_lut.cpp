#include "hierface/model/colour_lut.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/half_float.hpp"
#include "hierface/io/model_file.hpp"

#include <algorithm>
#include <limits>
#include <utility>

namespace hf::model {

ColourLut::ColourLut(Eigen::MatrixXf y, Eigen::MatrixXf i, Eigen::MatrixXf q, Eigen::VectorXf alpha,
                     Eigen::VectorXf beta)
    : alpha_(std::move(alpha)), beta_(std::move(beta))
{
    const auto n = y.rows();
    if (n < 1 || i.rows() != n || q.rows() != n || alpha_.size() != n || beta_.size() != n)
        throw InvalidArgument("a colour look-up table needs >= 1 row and equal row counts for Y, I, Q, alpha, beta.");
    iModes_ = static_cast<int>(i.cols());
    qModes_ = static_cast<int>(q.cols());
    y_ = io::LazyTable<float>(io::FloatTable(io::RowMatrix<float>(std::move(y))));
    i_ = io::LazyTable<float>(io::FloatTable(io::RowMatrix<float>(std::move(i))));
    q_ = io::LazyTable<float>(io::FloatTable(io::RowMatrix<float>(std::move(q))));
}

namespace {

Eigen::VectorXf rowOf(const io::LazyTable<float>& f, const io::LazyTable<std::uint16_t>& h, LutPrecision p, int r)
{
    if (p == LutPrecision::Float32) {
        const io::FloatTable& t = f.get();
        if (r < 0 || r >= t.rows()) throw InvalidArgument("colour look-up: no row " + std::to_string(r) + ".");
        return t.row(r).transpose();
    }
    const io::HalfTable& t = h.get();
    if (r < 0 || r >= t.rows()) throw InvalidArgument("colour look-up: no row " + std::to_string(r) + ".");
    Eigen::VectorXf v(t.cols());
    for (Eigen::Index c = 0; c < t.cols(); ++c) v(c) = io::halfToFloat(t(r, c));
    return v;
}

io::FloatTable widened(const io::HalfTable& h)
{
    io::RowMatrix<float> m(h.rows(), h.cols());
    for (Eigen::Index k = 0; k < h.size(); ++k) m.data()[k] = io::halfToFloat(h.data()[k]);
    return io::FloatTable(std::move(m));
}

io::RowMatrix<float> roundedToHalf(const io::RowMatrix<float>& m)
{
    io::RowMatrix<float> r(m.rows(), m.cols());
    for (Eigen::Index k = 0; k < m.size(); ++k) r.data()[k] = io::halfToFloat(io::floatToHalf(m.data()[k]));
    return r;
}

io::HalfTable toHalf(const io::RowMatrix<float>& m)
{
    io::RowMatrix<std::uint16_t> h(m.rows(), m.cols());
    for (Eigen::Index k = 0; k < m.size(); ++k) h.data()[k] = io::floatToHalf(m.data()[k]);
    return io::HalfTable(std::move(h));
}

}  // namespace

Eigen::VectorXf ColourLut::iRow(int r) const { return rowOf(i_, iHalf_, precision_, r); }
Eigen::VectorXf ColourLut::qRow(int r) const { return rowOf(q_, qHalf_, precision_, r); }

io::RowMatrix<float> ColourLut::wide(const io::LazyTable<float>& f, const io::LazyTable<std::uint16_t>& h) const
{
    if (precision_ == LutPrecision::Float32) return f.get();
    return widened(h.get());
}

void ColourLut::setPrecision(LutPrecision p)
{
    if (p == precision_) return;
    if (p == LutPrecision::Float16) {
        const io::RowMatrix<float> i = wide(i_, iHalf_), q = wide(q_, qHalf_);
        y_ = io::LazyTable<float>(io::FloatTable(roundedToHalf(y())));
        iHalf_ = io::LazyTable<std::uint16_t>(toHalf(i));
        qHalf_ = io::LazyTable<std::uint16_t>(toHalf(q));
        i_ = q_ = io::LazyTable<float>();
    } else {
        i_ = io::LazyTable<float>(io::FloatTable(wide(i_, iHalf_)));
        q_ = io::LazyTable<float>(io::FloatTable(wide(q_, qHalf_)));
        iHalf_ = qHalf_ = io::LazyTable<std::uint16_t>();
    }
    precision_ = p;
}

int ColourLut::nearest(const Eigen::Ref<const Eigen::VectorXf>& yCoefficients, int hint) const
{
    if (empty()) throw InvalidArgument("the colour look-up table is empty.");
    const io::FloatTable& table = y();
    if (yCoefficients.size() != table.cols())
        throw InvalidArgument("colour look-up: " + std::to_string(yCoefficients.size()) +
                              " Y coefficients given, the table has " + std::to_string(table.cols()) + ".");
    const Eigen::Index modes = table.cols();
    const auto distanceBelow = [&](Eigen::Index r, float bound) {
        // Blocks of 16 modes: long enough to vectorise, short enough that
        // most rows stop after the first block.
        const float* row = table.data() + r * modes;
        float d = 0.0f;
        for (Eigen::Index j = 0; j < modes; j += 16) {
            const Eigen::Index len = std::min<Eigen::Index>(16, modes - j);
            d += (Eigen::Map<const Eigen::VectorXf>(row + j, len) - yCoefficients.segment(j, len)).squaredNorm();
            if (d >= bound) return std::numeric_limits<float>::infinity();
        }
        return d;
    };
    Eigen::Index best = hint >= 0 && hint < table.rows() ? hint : 0;
    float bestDistance = distanceBelow(best, std::numeric_limits<float>::infinity());
    for (Eigen::Index r = 0; r < table.rows(); ++r) {
        const float d = distanceBelow(r, bestDistance);
        if (d < bestDistance) {
            bestDistance = d;
            best = r;
        }
    }
    return static_cast<int>(best);
}

void ColourLut::save(io::ModelWriter& writer, const std::string& group) const
{
    if (precision_ == LutPrecision::Float16) {
        writer.writeFloat16Matrix(group + "/y", y());
        writer.writeFloat16Matrix(group + "/i", wide(i_, iHalf_));
        writer.writeFloat16Matrix(group + "/q", wide(q_, qHalf_));
    } else {
        writer.writeMatrix(group + "/y", y().cast<double>(), true);
        writer.writeMatrix(group + "/i", i_.get().cast<double>(), true);
        writer.writeMatrix(group + "/q", q_.get().cast<double>(), true);
    }
    writer.writeVector(group + "/alpha", alpha_.cast<double>(), true);
    writer.writeVector(group + "/beta", beta_.cast<double>(), true);
}

ColourLut ColourLut::load(const io::ModelReader& reader, const std::string& group, int yModes, int iModes, int qModes)
{
    reader.require(group);
    ColourLut lut;
    lut.alpha_ = reader.readVector(group + "/alpha").cast<float>();
    const int n = static_cast<int>(lut.alpha_.size());
    if (n < 1) throw FormatError(withPath(reader.path(), "colour look-up table " + group + " has no rows."));
    lut.beta_ = reader.readVector(group + "/beta", n).cast<float>();
    // The tables' shapes follow from the rows and the Y/I/Q models; their
    // values are read when first used.
    lut.iModes_ = iModes;
    lut.qModes_ = qModes;
    if (reader.isFloat16(group + "/y")) {
        lut.precision_ = LutPrecision::Float16;
        const io::LazyTable<std::uint16_t> y(reader, group + "/y", n, yModes);
        lut.y_ = io::LazyTable<float>([y] { return widened(y.get()); });
        lut.iHalf_ = io::LazyTable<std::uint16_t>(reader, group + "/i", n, iModes);
        lut.qHalf_ = io::LazyTable<std::uint16_t>(reader, group + "/q", n, qModes);
    } else {
        lut.y_ = io::LazyTable<float>(reader, group + "/y", n, yModes);
        lut.i_ = io::LazyTable<float>(reader, group + "/i", n, iModes);
        lut.q_ = io::LazyTable<float>(reader, group + "/q", n, qModes);
    }
    return lut;
}

}  // namespace hf::model
