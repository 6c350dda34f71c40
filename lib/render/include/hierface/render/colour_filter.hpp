// The inverse-s.d. filter (temporal_filter.hpp) over a node's colour choices
// through consecutive frames (docs/method.md §9, §11): the I and Q
// coefficients of the chosen LUT rows and the luminance α, β are each one
// parameter trajectory, so colour flicker between frames is smoothed while
// real changes of lighting are kept.
//
// Thread safety: pure function.
#pragma once

#include "hierface/render/reconstructor.hpp"

#include <vector>

namespace hf::render {

// Smooths `colours` (one node, consecutive frames) in place: every I and Q
// coefficient and α, β per frame become the filtered values; lutRow is left
// as chosen. Requires every frame's I and Q lengths to equal the first's
// (else hf::InvalidArgument). Fewer than 3 frames are left unchanged.
void filterColourTrajectory(std::vector<NodeColour>& colours);

}  // namespace hf::render
