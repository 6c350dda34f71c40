#include "hierface/eval/trajectory.hpp"

#include "hierface/core/error.hpp"
#include "hierface/eval/judge.hpp"

#include <cmath>
#include <limits>

namespace hf::eval {

double nodeMouthOpening(const model::NodeModel& node, const shape::Shape2d& modelShape)
{
    Landmarks p = Landmarks::Constant(kNumLandmarks, 2, std::numeric_limits<double>::quiet_NaN());
    for (size_t k = 0; k < node.points.size(); ++k)
        if (node.points[k] < kNumLandmarks) p.row(node.points[k]) = modelShape.row(static_cast<Eigen::Index>(k));
    return mouthOpening(p);
}

Eigen::MatrixXd sampleAtVideoFrames(const Eigen::MatrixXd& x, double rate, double fps, int frames)
{
    if (!(rate > 0.0) || !(fps > 0.0) || frames < 0) throw InvalidArgument("Sampling needs positive rates.");
    Eigen::MatrixXd out(frames, x.cols());
    const Eigen::Index T = x.rows();
    for (int k = 0; k < frames; ++k) {
        if (T == 0) {
            out.row(k).setConstant(std::numeric_limits<double>::quiet_NaN());
            continue;
        }
        const double u = k * rate / fps;
        const Eigen::Index i = static_cast<Eigen::Index>(std::floor(u));
        if (i >= T - 1) {
            out.row(k) = x.row(T - 1);
            continue;
        }
        const double w = u - double(i);
        out.row(k) = (1.0 - w) * x.row(i) + w * x.row(i + 1);
    }
    return out;
}

TrajectoryScores scoreTrajectory(const model::NodeModel& node, const std::vector<TruthFrame>& truth,
                                 const Eigen::MatrixXd& synth, int maxLag)
{
    if (synth.rows() < static_cast<Eigen::Index>(truth.size()) || synth.cols() != node.appearance.modes())
        throw InvalidArgument("The synthesised trajectory has " + std::to_string(synth.rows()) + " × " +
                              std::to_string(synth.cols()) + " values for " + std::to_string(truth.size()) +
                              " frames of a node with " + std::to_string(node.appearance.modes()) + " modes.");
    TrajectoryScores s;
    Eigen::VectorXd bxS, bgS, bxT, bgT;
    std::vector<double> allSynth(truth.size(), std::nan("")), allTruth(truth.size(), std::nan(""));
    for (size_t k = 0; k < truth.size(); ++k) {
        const TruthFrame& f = truth[k];
        const Eigen::VectorXd c = synth.row(static_cast<Eigen::Index>(k)).transpose();
        if (!f.valid || !c.allFinite()) continue;
        const auto& a = f.analysis;
        const model::NodeSynthesis syn = node.synthesise(c);
        const Eigen::VectorXf lum = node.denormalise(syn.grey, a.alpha, a.beta);
        s.luminanceRms += std::sqrt((lum - a.y).squaredNorm() / double(lum.size()));
        // Real landmarks into the node's model frame.
        const shape::Shape2d real = model::selectPoints(model::extendedShape(f.landmarks), node.points);
        const shape::Shape2d realModel = a.pose.inverse().apply(real);
        s.shapeRmsPx += std::sqrt((syn.shape - realModel).squaredNorm() / double(syn.shape.size()));
        s.cRms += std::sqrt((c - a.c).squaredNorm() / double(c.size()));
        node.appearance.fromParams(c, bxS, bgS);
        node.appearance.fromParams(a.c, bxT, bgT);
        s.bxRms += std::sqrt((bxS - bxT).squaredNorm() / double(bxS.size()));
        s.blRms += std::sqrt((bgS - bgT).squaredNorm() / double(bgS.size()));
        allSynth[k] = nodeMouthOpening(node, syn.shape);
        allTruth[k] = mouthOpening(f.landmarks);
        s.openingSynth.push_back(allSynth[k]);
        s.openingTruth.push_back(allTruth[k]);
        s.openingSynthImage.push_back(allSynth[k] * a.pose.scale);
        s.openingFrames.push_back(static_cast<int>(k));
        ++s.frames;
    }
    if (s.frames < 3) throw DataError("Fewer than 3 frames have both a real face and a synthesised value.");
    for (double* v : {&s.luminanceRms, &s.shapeRmsPx, &s.cRms, &s.bxRms, &s.blRms}) *v /= s.frames;
    s.openingR0 = pearson(s.openingTruth, s.openingSynth);
    // Best lag: truth(t) against synth(t + lag) over the frames valid in both.
    double best = -2.0;
    const int n = static_cast<int>(truth.size());
    for (int lag = -maxLag; lag <= maxLag; ++lag) {
        std::vector<double> a, b;
        for (int t = 0; t < n; ++t) {
            const int u = t + lag;
            if (u < 0 || u >= n || !std::isfinite(allTruth[static_cast<size_t>(t)]) || !std::isfinite(allSynth[static_cast<size_t>(u)])) continue;
            a.push_back(allTruth[static_cast<size_t>(t)]);
            b.push_back(allSynth[static_cast<size_t>(u)]);
        }
        const double r = pearson(a, b);
        if (std::isfinite(r) && (r > best + 1e-12 || (std::abs(r - best) <= 1e-12 && std::abs(lag) < std::abs(s.openingLag)))) {
            best = r;
            s.openingLag = lag;
        }
    }
    s.openingRLag = best > -2.0 ? best : std::nan("");
    return s;
}

}  // namespace hf::eval
