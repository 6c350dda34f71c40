// Decoded rows kept row-major until taken, shared by the streaming
// decoders (streaming_decoder.cpp, fixed_lag_decoder.cpp). Not installed.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace hf::speech2face::detail {

using RowMajorD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

inline void appendRows(std::vector<double>& buffer, const Eigen::MatrixXd& rows)
{
    const size_t before = buffer.size();
    buffer.resize(before + size_t(rows.size()));
    Eigen::Map<RowMajorD>(buffer.data() + before, rows.rows(), rows.cols()) = rows;
}

// Every row held (buffer.size() / cols of them); empties the buffer.
inline Eigen::MatrixXd takeRows(std::vector<double>& buffer, int cols)
{
    const Eigen::Index rows = Eigen::Index(buffer.size() / size_t(cols));
    Eigen::MatrixXd c = Eigen::Map<const RowMajorD>(buffer.data(), rows, cols);
    buffer.clear();
    return c;
}

}  // namespace hf::speech2face::detail
