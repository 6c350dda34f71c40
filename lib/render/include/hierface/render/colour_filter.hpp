// The inverse-s.d. filter (temporal_filter.hpp) over a node's colour choices
// through consecutive frames (docs/method.md §9, §11): the I and Q
// coefficients of the chosen LUT rows and the luminance α, β are each one
// parameter trajectory, so colour flicker between frames is smoothed while
// real changes of lighting are kept.
//
// Thread safety: pure functions.
#pragma once

#include "hierface/render/reconstructor.hpp"

#include <vector>

namespace hf::render {

// Smooths `colours` (one node, consecutive frames) in place: every I and Q
// coefficient and α, β per frame become the filtered values; lutRow is left
// as chosen. Requires every frame's I and Q lengths to equal the first's
// (else hf::InvalidArgument). Fewer than 3 frames are left unchanged.
void filterColourTrajectory(std::vector<NodeColour>& colours);

// A clip's colours, frames[t][k] = node k's colour in frame t, an empty
// frame where there was no face: every run of consecutive frames with a
// face is filtered node by node (filterColourTrajectory), so a frame
// without a face ends a run and the light on either side is smoothed
// apart. Requires the frames of a run to hold the same number of nodes
// (else hf::InvalidArgument), and what filterColourTrajectory requires.
void filterColourRuns(std::vector<std::vector<NodeColour>>& frames);

}  // namespace hf::render
