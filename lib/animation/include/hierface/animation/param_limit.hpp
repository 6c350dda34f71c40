// The bound on appearance parameters over time (thesis Table 10.1): every
// mode of a node's c is kept within ±kParamLimitSd standard deviations of
// that node's appearance model. The keyframe animator clamps key values to
// it (KeyframeOptions::limit), ParamsCleaner clamps streamed parameters to
// it, and the elements and tools take it from here.
#pragma once

namespace hf::animation {

inline constexpr double kParamLimitSd = 3.0;  // s.d. (Table 10.1)

}  // namespace hf::animation
