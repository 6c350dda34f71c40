#include "hierface/eval/face_fit.hpp"

#include "hierface/core/error.hpp"
#include "hierface/texture/photometric.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hf::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The variance the node's grey-level PCA leaves out of its training frames,
// or NaN when it keeps (almost) all of it.
double trainingResidual(const model::NodeModel& node)
{
    const double left = node.grey.totalVariance() - node.grey.eigenvalues().sum();
    return left > 1e-9 * node.grey.totalVariance() ? left : kNaN;
}

double ratioAgainst(const model::NodeModel& node, shape::Interpolation sampling, const cv::Mat& bgr,
                    const Landmarks& landmarks, double training)
{
    try {
        const model::NodeAnalysis a = node.analyse(bgr, model::extendedShape(landmarks), sampling);
        const Eigen::VectorXd g = texture::normaliseSample(a.y.cast<double>(), node.greyReference).g;
        const Eigen::VectorXd r = g - node.grey.reconstruct(a.bg.cast<float>()).cast<double>();
        return r.squaredNorm() / training;
    } catch (const DataError&) {
        return std::numeric_limits<double>::infinity();  // nothing like the model
    }
}

}  // namespace

double fitResidualRatio(const model::NodeModel& node, shape::Interpolation sampling, const cv::Mat& bgr,
                        const Landmarks& landmarks)
{
    const double training = trainingResidual(node);
    return std::isnan(training) ? kNaN : ratioAgainst(node, sampling, bgr, landmarks, training);
}

double footageFitRatio(const model::NodeModel& node, shape::Interpolation sampling, FrameSource& frames,
                       const std::vector<Landmarks>& landmarks, int samples)
{
    const double training = trainingResidual(node);
    std::vector<size_t> faces;
    for (size_t i = 0; i < landmarks.size(); ++i)
        if (landmarks[i].allFinite()) faces.push_back(i);
    if (faces.empty() || std::isnan(training) || samples < 1) return kNaN;
    std::vector<size_t> pick;
    const size_t n = std::min(faces.size(), size_t(samples));
    for (size_t k = 0; k < n; ++k) pick.push_back(faces[k * faces.size() / n]);

    cv::Mat bgr;
    double pts = 0;
    bool corrupted = false;
    std::vector<double> ratios;
    for (size_t i = 0, next = 0; next < pick.size() && frames.next(bgr, pts, corrupted); ++i) {
        if (i != pick[next]) continue;
        ++next;
        ratios.push_back(ratioAgainst(node, sampling, bgr, landmarks[i], training));
    }
    if (ratios.empty()) return kNaN;
    std::nth_element(ratios.begin(), ratios.begin() + std::ptrdiff_t(ratios.size() / 2), ratios.end());
    return ratios[ratios.size() / 2];
}

}  // namespace hf::eval
