#include "hierface/model/colour_lut.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"

#include <utility>

namespace hf::model {

ColourLut::ColourLut(Eigen::MatrixXf y, Eigen::MatrixXf i, Eigen::MatrixXf q, Eigen::VectorXf alpha,
                     Eigen::VectorXf beta)
    : y_(std::move(y)), i_(std::move(i)), q_(std::move(q)), alpha_(std::move(alpha)), beta_(std::move(beta))
{
    const auto n = y_.rows();
    if (n < 1 || i_.rows() != n || q_.rows() != n || alpha_.size() != n || beta_.size() != n)
        throw InvalidArgument("a colour look-up table needs >= 1 row and equal row counts for Y, I, Q, alpha, beta.");
    ySquaredNorms_ = y_.rowwise().squaredNorm();
}

int ColourLut::nearest(const Eigen::Ref<const Eigen::VectorXf>& yCoefficients) const
{
    if (empty()) throw InvalidArgument("the colour look-up table is empty.");
    if (yCoefficients.size() != y_.cols())
        throw InvalidArgument("colour look-up: " + std::to_string(yCoefficients.size()) +
                              " Y coefficients given, the table has " + std::to_string(y_.cols()) + ".");
    // argmin ‖y_r − v‖² = argmin (‖y_r‖² − 2 y_r·v): one matrix-vector product.
    Eigen::Index best = 0;
    (ySquaredNorms_ - 2.0f * (y_ * yCoefficients)).minCoeff(&best);
    return static_cast<int>(best);
}

void ColourLut::save(io::ModelWriter& writer, const std::string& group) const
{
    writer.writeMatrix(group + "/y", y_.cast<double>(), true);
    writer.writeMatrix(group + "/i", i_.cast<double>(), true);
    writer.writeMatrix(group + "/q", q_.cast<double>(), true);
    writer.writeVector(group + "/alpha", alpha_.cast<double>(), true);
    writer.writeVector(group + "/beta", beta_.cast<double>(), true);
}

ColourLut ColourLut::load(const io::ModelReader& reader, const std::string& group)
{
    reader.require(group);
    Eigen::MatrixXf y = reader.readMatrixFloat(group + "/y");
    const int n = static_cast<int>(y.rows());
    Eigen::MatrixXf i = reader.readMatrixFloat(group + "/i", n);
    Eigen::MatrixXf q = reader.readMatrixFloat(group + "/q", n);
    const Eigen::VectorXf a = reader.readVector(group + "/alpha", n).cast<float>();
    const Eigen::VectorXf b = reader.readVector(group + "/beta", n).cast<float>();
    try {
        return ColourLut(std::move(y), std::move(i), std::move(q), a, b);
    } catch (const InvalidArgument& e) {
        throw FormatError(withPath(reader.path(), "colour look-up table " + group + ": " + e.what()));
    }
}

}  // namespace hf::model
