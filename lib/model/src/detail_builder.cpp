#include "hierface/model/detail_builder.hpp"

#include "hierface/core/error.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace hf::model {

void DetailOptions::validate() const
{
    if (stride < 1 || !(highPassSigma >= 0) || !(step > 0) || !(gain > 0))
        throw InvalidArgument("detail options: stride must be >= 1, the high-pass sigma >= 0, the step and the gain > 0.");
}

Eigen::VectorXf highPass(const shape::PiecewiseAffineWarp& warp, const Eigen::VectorXf& r, double sigma)
{
    if (!(sigma > 0)) return r;
    const cv::Mat img = warp.scatter(r, CV_32FC1);
    cv::Mat mask;
    warp.mask().convertTo(mask, CV_32F, 1.0 / 255.0);
    cv::Mat blur, weight;
    // Normalised convolution: pixels outside the mask are 0 in both, so the
    // blur near the border averages mask pixels only.
    cv::GaussianBlur(img, blur, cv::Size(0, 0), sigma, sigma, cv::BORDER_CONSTANT);
    cv::GaussianBlur(mask, weight, cv::Size(0, 0), sigma, sigma, cv::BORDER_CONSTANT);
    cv::divide(blur, cv::max(weight, 1e-6), blur);
    return r - warp.gather(blur);
}

DetailBuilder::DetailBuilder(const NodeModel& node, const DetailOptions& options) : node_(node), options_(options)
{
    options_.validate();
    if (!node.warp || node.lut.empty() || node.trainingParams().rows() != node.lut.rows())
        throw InvalidArgument("node " + node.name + " has no training parameters and colour table to build detail from.");
}

bool DetailBuilder::wants(int j) const
{
    return j >= 0 && j < node_.trainingParams().rows() && j % options_.stride == 0;
}

void DetailBuilder::add(int j, const cv::Mat& bgr, const shape::Shape2d& extended)
{
    if (!wants(j)) throw InvalidArgument("detail builder: training frame " + std::to_string(j) + " is not one it keeps.");
    NodeAnalysis a;
    try {
        a = node_.analyse(bgr, extended, shape::Interpolation::Cubic);
    } catch (const DataError&) {
        ++skipped_;
        return;
    }
    addLuminance(j, a.y);
}

void DetailBuilder::addLuminance(int j, const Eigen::VectorXf& y)
{
    if (!wants(j)) throw InvalidArgument("detail builder: training frame " + std::to_string(j) + " is not one it keeps.");
    if (y.size() != node_.pixels())
        throw InvalidArgument("detail builder: a luminance of " + std::to_string(y.size()) + " values for node " +
                              node_.name + " of " + std::to_string(node_.pixels()) + " pixels.");
    // What the renderer gives this frame: its own c with its own α, β.
    const NodeSynthesis s = node_.synthesise(node_.trainingParams().row(j).transpose().cast<double>());
    const Eigen::VectorXf rendered = node_.denormalise(s.grey, node_.lut.alpha()(j), node_.lut.beta()(j));
    const Eigen::VectorXf r = highPass(*node_.warp, y - rendered, options_.highPassSigma);
    const float inv = static_cast<float>(1.0 / options_.step);
    Eigen::Matrix<std::int8_t, 1, Eigen::Dynamic> q(r.size());
    for (Eigen::Index k = 0; k < r.size(); ++k)
        q(k) = static_cast<std::int8_t>(std::clamp(std::lround(r(k) * inv), -127L, 127L));
    rows_.emplace_back(j, std::move(q));
}

DetailLayer DetailBuilder::finish() const
{
    std::vector<std::pair<int, const Eigen::Matrix<std::int8_t, 1, Eigen::Dynamic>*>> order;
    for (const auto& r : rows_) order.emplace_back(r.first, &r.second);
    std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    order.erase(std::unique(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first == b.first; }),
                order.end());
    std::vector<int> frames;
    io::Int8Rows residual(static_cast<Eigen::Index>(order.size()), node_.pixels());
    Eigen::MatrixXf keys(static_cast<Eigen::Index>(order.size()), node_.trainingParams().cols());
    for (size_t k = 0; k < order.size(); ++k) {
        frames.push_back(order[k].first);
        residual.row(static_cast<Eigen::Index>(k)) = *order[k].second;
        keys.row(static_cast<Eigen::Index>(k)) = node_.trainingParams().row(order[k].first);
    }
    return DetailLayer(std::move(frames), std::move(residual), options_.step, options_.highPassSigma, keys,
                       node_.appearance.standardDeviations(), options_.gain);
}

}  // namespace hf::model
