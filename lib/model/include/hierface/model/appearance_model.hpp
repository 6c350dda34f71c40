// Combined shape + luminance appearance model of one node (thesis §4.1.3,
// eq 4.8–4.14; docs/method.md §4):
//   b = [W_s b_x ; b_g],  W_s = r·I,  r² = totalVariance(GLM) / totalVariance(PDM),
//   b = Q c  (PCA of b, zero mean),  c = Qᵀ b,
//   b_x = W_s⁻¹ Q_x c,  b_g = Q_g c.
//
// Thread safety: immutable value type; const methods are reentrant.
#pragma once

#include "hierface/io/model_file_fwd.hpp"
#include "hierface/stats/pca.hpp"

#include <Eigen/Core>
#include <string>

namespace hf::model {

class AppearanceModel {
public:
    AppearanceModel() = default;
    // Requires shapeModes >= 1, greyModes >= 1, weight > 0, a PCA over
    // shapeModes + greyModes dims (else hf::InvalidArgument).
    AppearanceModel(stats::PcaModel combined, int shapeModes, int greyModes, double weight);

    int modes() const { return combined_.modes(); }       // length of c
    int shapeModes() const { return shapeModes_; }        // length of b_x
    int greyModes() const { return greyModes_; }          // length of b_g
    double weight() const { return weight_; }             // r of W_s = r·I
    const stats::PcaModel& combined() const { return combined_; }
    // √λ of each c mode: the unit of keyframe values and mode images.
    Eigen::VectorXd standardDeviations() const;

    // c = Qᵀ [W_s b_x ; b_g]. Requires the sizes above.
    Eigen::VectorXd toParams(const Eigen::Ref<const Eigen::VectorXd>& bx,
                             const Eigen::Ref<const Eigen::VectorXd>& bg) const;
    // (b_x, b_g) from c. Requires c.size() == modes().
    void fromParams(const Eigen::Ref<const Eigen::VectorXd>& c, Eigen::VectorXd& bx, Eigen::VectorXd& bg) const;

    void save(io::ModelWriter& writer, const std::string& group) const;
    static AppearanceModel load(const io::ModelReader& reader, const std::string& group);

private:
    stats::PcaModel combined_;
    int shapeModes_ = 0;
    int greyModes_ = 0;
    double weight_ = 1.0;
};

}  // namespace hf::model
