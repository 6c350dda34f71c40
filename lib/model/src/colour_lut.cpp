#include "hierface/model/colour_lut.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"

#include <algorithm>
#include <limits>
#include <utility>

namespace hf::model {

ColourLut::ColourLut(Eigen::MatrixXf y, Eigen::MatrixXf i, Eigen::MatrixXf q, Eigen::VectorXf alpha,
                     Eigen::VectorXf beta)
    : y_(y), i_(std::move(i)), q_(std::move(q)), alpha_(std::move(alpha)), beta_(std::move(beta))
{
    const auto n = y_.rows();
    if (n < 1 || i_.rows() != n || q_.rows() != n || alpha_.size() != n || beta_.size() != n)
        throw InvalidArgument("a colour look-up table needs >= 1 row and equal row counts for Y, I, Q, alpha, beta.");
}

int ColourLut::nearest(const Eigen::Ref<const Eigen::VectorXf>& yCoefficients, int hint) const
{
    if (empty()) throw InvalidArgument("the colour look-up table is empty.");
    if (yCoefficients.size() != y_.cols())
        throw InvalidArgument("colour look-up: " + std::to_string(yCoefficients.size()) +
                              " Y coefficients given, the table has " + std::to_string(y_.cols()) + ".");
    const Eigen::Index modes = y_.cols();
    const auto distanceBelow = [&](Eigen::Index r, float bound) {
        // Blocks of 16 modes: long enough to vectorise, short enough that
        // most rows stop after the first block.
        const float* row = y_.row(r).data();
        float d = 0.0f;
        for (Eigen::Index j = 0; j < modes; j += 16) {
            const Eigen::Index len = std::min<Eigen::Index>(16, modes - j);
            d += (Eigen::Map<const Eigen::VectorXf>(row + j, len) - yCoefficients.segment(j, len)).squaredNorm();
            if (d >= bound) return std::numeric_limits<float>::infinity();
        }
        return d;
    };
    Eigen::Index best = hint >= 0 && hint < y_.rows() ? hint : 0;
    float bestDistance = distanceBelow(best, std::numeric_limits<float>::infinity());
    for (Eigen::Index r = 0; r < y_.rows(); ++r) {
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
