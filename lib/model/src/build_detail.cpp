// Model build stage 6, for nodes asked to have one: the detail layer
// (detail_builder.hpp) from the node's spilled shape-free patches. They are
// the very samples the model was trained on, so `hierface build` stores its
// detail without decoding the clips a second time.
#include "build_stages.hpp"

#include <algorithm>

namespace hf::model::detail {

void buildDetailFromSpill(NodeWork& w, const std::vector<std::int64_t>& used, const DetailOptions& options)
{
    DetailBuilder builder(w.model, options);
    const YiqRows yiq;
    const int n = w.model.pixels();
    std::vector<std::uint8_t> record(w.spill->recordBytes());
    Eigen::VectorXf y(n);
    for (std::int64_t j = 0; j < static_cast<std::int64_t>(used.size()); ++j) {
        if (!builder.wants(static_cast<int>(j))) continue;
        w.spill->read(used[static_cast<size_t>(j)], 1, record.data());
        for (int p = 0; p < n; ++p) y(p) = yiq.at(0, record.data() + 3 * p);
        builder.addLuminance(static_cast<int>(j), y);
    }
    w.model.detail = builder.finish();
}

}  // namespace hf::model::detail
