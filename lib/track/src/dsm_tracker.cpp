// DsmTracker: per frame, every region is searched on its own (thesis §4.5)
// and the regions' points are merged (averaged where regions overlap).
#include "hierface/core/error.hpp"
#include "hierface/track/dsm_tracker.hpp"

#include "profile_model.hpp"
#include "region_model.hpp"
#include "region_search.hpp"

#include <algorithm>
#include <string>

namespace hf::track {

struct DsmTracker::State {
    detail::ProfileFrame frame;
    std::vector<detail::RegionSearch> searches;
    std::vector<detail::RegionSolution> solutions;
    std::vector<Eigen::VectorXd> start;
    std::vector<Eigen::VectorXd> xy;
    Landmarks last;
    bool haveLast = false;
};

DsmTracker::DsmTracker(DsmModel model) : model_(std::move(model))
{
    if (model_.empty()) throw InvalidArgument("DsmTracker needs a trained or loaded DSM model.");
    state_ = std::make_shared<State>();
    const DsmModel::Data& d = model_.data();
    state_->searches.reserve(d.regions.size());
    for (const detail::RegionModel& r : d.regions) {
        state_->searches.emplace_back(r, d.options);
        state_->solutions.emplace_back();
        state_->solutions.back().z.resize(state_->searches.back().dims());
        state_->start.emplace_back(state_->searches.back().dims());
        state_->xy.emplace_back(2 * r.pdm.points());
    }
}

void DsmTracker::reset()
{
    state_->haveLast = false;
}

TrackResult DsmTracker::track(const cv::Mat& gray, const Landmarks& initial)
{
    if (gray.empty() || gray.type() != CV_8UC1)
        throw InvalidArgument("DsmTracker::track needs an 8-bit single-channel (grey) frame.");
    if (!initial.allFinite()) throw InvalidArgument("DsmTracker::track: the initial landmarks are not finite.");
    const DsmModel::Data& d = model_.data();
    State& st = *state_;
    st.frame.prepare(gray, d.options.smoothing, d.options.patchSize / 2);
    const bool continuing = st.haveLast && initial == st.last;

    Eigen::Matrix<double, kNumLandmarks, 2> sum = Eigen::Matrix<double, kNumLandmarks, 2>::Zero();
    Eigen::Matrix<double, kNumLandmarks, 1> count = Eigen::Matrix<double, kNumLandmarks, 1>::Zero();
    TrackResult result;
    result.confidence = 1.0;
    result.regions.resize(d.regions.size());
    for (size_t i = 0; i < d.regions.size(); ++i) {
        const detail::RegionModel& rm = d.regions[i];
        detail::RegionSearch& search = st.searches[i];
        detail::RegionSolution& sol = st.solutions[i];
        if (continuing) {
            st.start[i] = sol.z;
        } else {
            shape::Shape2d pts(static_cast<Eigen::Index>(rm.indices.size()), 2);
            for (size_t j = 0; j < rm.indices.size(); ++j) pts.row(static_cast<Eigen::Index>(j)) = initial.row(rm.indices[j]);
            st.start[i] = search.encode(pts);
        }
        search.search(st.frame, st.start[i], sol);
        search.decode(sol.z, st.xy[i]);
        for (size_t j = 0; j < rm.indices.size(); ++j) {
            const int k = rm.indices[j];
            sum(k, 0) += st.xy[i](static_cast<Eigen::Index>(2 * j));
            sum(k, 1) += st.xy[i](static_cast<Eigen::Index>(2 * j + 1));
            count(k) += 1.0;
        }
        RegionTrackResult& rr = result.regions[i];
        rr.name = rm.name;
        rr.error = sol.error;
        rr.confidence = rm.confidence(sol.error);
        rr.winningStart = sol.winningStart;
        rr.evaluations = sol.evaluations;
        result.error += sol.error;
        result.confidence = std::min(result.confidence, rr.confidence);
    }
    for (int k = 0; k < kNumLandmarks; ++k)
        result.points.row(k) = count(k) > 0.0 ? Eigen::RowVector2d(sum.row(k) / count(k)) : Eigen::RowVector2d(initial.row(k));
    st.last = result.points;
    st.haveLast = true;
    return result;
}

}  // namespace hf::track
