// A node's texture PCA (grey-level model, raw Y, I, Q; docs/method.md §3):
// the same model as stats::PcaModel, held as it is stored — single
// precision, the basis a shared read-only table (io/table.hpp) that a
// loaded model maps from the file on first use (io/lazy_table.hpp), so
// opening a model neither copies nor converts its largest arrays, and a
// pipeline that never uses a basis never reads it.
//
// Thread safety: immutable; const methods reentrant (basis() may fetch
// from the file, under the table's own lock).
#pragma once

#include "hierface/io/lazy_table.hpp"
#include "hierface/io/model_file_fwd.hpp"
#include "hierface/stats/pca.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>

namespace hf::model {

class TextureModel {
public:
    TextureModel() = default;
    // A fitted model, rounded to the float32 it is saved as (a built model
    // then renders exactly as it will after saving and loading).
    explicit TextureModel(const stats::PcaModel& pca);

    int dims() const { return static_cast<int>(mean_.size()); }          // D pixels
    int modes() const { return static_cast<int>(eigenvalues_.size()); }  // k
    std::int64_t count() const { return count_; }
    double totalVariance() const { return totalVariance_; }
    double keptEnergy() const;
    const Eigen::VectorXf& mean() const { return mean_; }
    const Eigen::VectorXd& eigenvalues() const { return eigenvalues_; }
    // D × k, orthonormal columns, row-major. The first call on a loaded
    // model fetches it: hf::FormatError naming the file and dataset when it
    // is missing, damaged or of another shape.
    const io::FloatTable& basis() const { return basis_.get(); }
    bool basisFetched() const { return basis_.fetched(); }

    // b = Pᵀ (x − μ), in single precision.
    Eigen::VectorXf project(const Eigen::Ref<const Eigen::VectorXf>& x) const;
    // μ + P b.
    Eigen::VectorXf reconstruct(const Eigen::Ref<const Eigen::VectorXf>& b) const;

    // The layout of io::savePca with float32 mean and basis.
    void save(io::ModelWriter& writer, const std::string& group) const;
    // Reads the mean, eigenvalues and attributes; the basis on first use.
    // Throws hf::FormatError when the group is missing or inconsistent.
    static TextureModel load(const io::ModelReader& reader, const std::string& group);

private:
    Eigen::VectorXf mean_;
    io::LazyTable<float> basis_;
    Eigen::VectorXd eigenvalues_;
    double totalVariance_ = 0.0;
    std::int64_t count_ = 0;
};

}  // namespace hf::model
