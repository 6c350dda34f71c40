#include "hierface/render/colour_filter.hpp"

#include "hierface/core/error.hpp"
#include "hierface/render/temporal_filter.hpp"

namespace hf::render {

void filterColourTrajectory(std::vector<NodeColour>& colours)
{
    if (colours.empty()) return;
    const Eigen::Index ni = colours.front().iCoefficients.size(), nq = colours.front().qCoefficients.size();
    // Rows are frames; columns I coefficients, Q coefficients, α, β.
    Eigen::MatrixXd t(static_cast<Eigen::Index>(colours.size()), ni + nq + 2);
    for (size_t r = 0; r < colours.size(); ++r) {
        const NodeColour& c = colours[r];
        if (c.iCoefficients.size() != ni || c.qCoefficients.size() != nq)
            throw InvalidArgument("A colour trajectory changes its number of I or Q coefficients at frame " +
                                  std::to_string(r) + ".");
        const Eigen::Index row = static_cast<Eigen::Index>(r);
        t.row(row).head(ni) = c.iCoefficients.cast<double>().transpose();
        t.row(row).segment(ni, nq) = c.qCoefficients.cast<double>().transpose();
        t(row, ni + nq) = c.alpha;
        t(row, ni + nq + 1) = c.beta;
    }
    const Eigen::MatrixXd s = inverseSdFilter(t);
    for (size_t r = 0; r < colours.size(); ++r) {
        NodeColour& c = colours[r];
        const Eigen::Index row = static_cast<Eigen::Index>(r);
        c.iCoefficients = s.row(row).head(ni).transpose().cast<float>();
        c.qCoefficients = s.row(row).segment(ni, nq).transpose().cast<float>();
        c.alpha = s(row, ni + nq);
        c.beta = s(row, ni + nq + 1);
    }
}

void filterColourRuns(std::vector<std::vector<NodeColour>>& frames)
{
    for (size_t b = 0; b < frames.size();) {
        if (frames[b].empty()) {
            ++b;
            continue;
        }
        const size_t nodes = frames[b].size();
        size_t e = b;
        for (; e < frames.size() && !frames[e].empty(); ++e)
            if (frames[e].size() != nodes)
                throw InvalidArgument("Frame " + std::to_string(e) + " has colours for " + std::to_string(frames[e].size()) +
                                      " nodes, the run it belongs to " + std::to_string(nodes) + ".");
        std::vector<NodeColour> track(e - b);
        for (size_t k = 0; k < nodes; ++k) {
            for (size_t r = b; r < e; ++r) track[r - b] = std::move(frames[r][k]);
            filterColourTrajectory(track);
            for (size_t r = b; r < e; ++r) frames[r][k] = std::move(track[r - b]);
        }
        b = e;
    }
}

}  // namespace hf::render
