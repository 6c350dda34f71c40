#include "hierface/animation/params_cleaner.hpp"

#include "hierface/core/error.hpp"

#include <cmath>

namespace hf::animation {

ParamsCleaner::ParamsCleaner(std::vector<ParamsNode> nodes, double limitSd) : nodes_(std::move(nodes))
{
    if (!(limitSd > 0) || !std::isfinite(limitSd))
        throw InvalidArgument("The clamp limit must be a positive number of s.d.");
    bound_.reserve(nodes_.size());
    for (const auto& n : nodes_) bound_.push_back(limitSd * n.standardDeviations);
    offset_.assign(nodes_.size(), -1);
}

int ParamsCleaner::find(const std::string& name) const
{
    for (size_t j = 0; j < nodes_.size(); ++j)
        if (nodes_[j].name == name) return int(j);
    return -1;
}

std::string ParamsCleaner::bind(const std::vector<std::string>& names, const std::vector<int>& dims)
{
    if (names.size() != dims.size()) return "The stream's node list and node-dims differ in length.";
    std::vector<int> offset(nodes_.size(), -1);
    int total = 0;
    for (size_t i = 0; i < names.size(); ++i) {
        const int j = find(names[i]);
        if (j < 0) {
            std::string known;
            for (const auto& n : nodes_) known += (known.empty() ? "" : ", ") + n.name;
            return "The stream's node \"" + names[i] + "\" is not in the model (its nodes: " + known + ").";
        }
        const int modes = int(nodes_[size_t(j)].standardDeviations.size());
        if (dims[i] != modes)
            return "The stream has " + std::to_string(dims[i]) + " parameters for node \"" + names[i] +
                   "\" but the model's node has " + std::to_string(modes) + " modes.";
        if (offset[size_t(j)] >= 0) return "The stream names node \"" + names[i] + "\" twice.";
        offset[size_t(j)] = total;
        total += dims[i];
    }
    offset_ = std::move(offset);
    dims_ = total;
    low_.resize(total);
    high_.resize(total);
    for (size_t j = 0; j < offset_.size(); ++j) {
        if (offset_[j] < 0) continue;
        const Eigen::VectorXf b = bound_[j].cast<float>();
        high_.segment(offset_[j], b.size()) = b;
        low_.segment(offset_[j], b.size()) = -b;
    }
    lastValid_ = Eigen::VectorXf::Zero(total);
    return "";
}

ParamsCleaner::Counts ParamsCleaner::clean(Eigen::VectorXf& frame)
{
    if (frame.size() != dims_)
        throw InvalidArgument("A parameter frame has " + std::to_string(frame.size()) + " values, the stream " +
                              std::to_string(dims_) + ".");
    Counts c;
    for (int i = 0; i < dims_; ++i) {
        float& v = frame[i];
        if (!std::isfinite(v)) {
            v = lastValid_[i];
            ++c.nonFinite;
        }
        if (v < low_[i]) {
            v = low_[i];
            ++c.clamped;
        } else if (v > high_[i]) {
            v = high_[i];
            ++c.clamped;
        }
    }
    lastValid_ = frame;
    return c;
}

std::int64_t ParamsCleaner::assemble(const Eigen::VectorXf& stream, const std::vector<Eigen::VectorXd>* animation,
                                   const std::vector<bool>& animated, std::vector<Eigen::VectorXd>& out) const
{
    const size_t n = nodes_.size();
    out.resize(n);
    std::int64_t clamped = 0;
    for (size_t j = 0; j < n; ++j) {
        const bool anim = animation && animated[j];
        Eigen::VectorXd& c = out[j];
        if (offset_[j] < 0 && !anim) {
            c.resize(0);
            continue;
        }
        const Eigen::Index modes = bound_[j].size();
        if (offset_[j] >= 0)
            c = stream.segment(offset_[j], modes).cast<double>();
        else
            c.setZero(modes);
        if (!anim) continue;  // stream values were clamped by clean()
        c += (*animation)[j];
        const Eigen::VectorXd& b = bound_[j];
        clamped += ((c.array() > b.array()) || (c.array() < -b.array())).count();
        c = c.cwiseMin(b).cwiseMax(-b);
    }
    return clamped;
}

}  // namespace hf::animation
