// Catmull-Rom (Keys' cubic convolution, a = -0.5) weights: the 4-tap
// interpolation the warps use where they keep fine detail. Shared so the
// shape-free warps and the compositor's paste read between pixels alike.
#pragma once

namespace hf::shape {

// Weights of the taps at offsets -1, 0, 1, 2 from floor(u) for the fraction
// t = u - floor(u) in [0, 1). They sum to 1; t = 0 gives (0, 1, 0, 0), so
// positions on the grid are read exactly.
inline void catmullRomWeights(float t, float w[4])
{
    const float t2 = t * t, t3 = t2 * t;
    w[0] = -0.5f * t3 + t2 - 0.5f * t;
    w[1] = 1.5f * t3 - 2.5f * t2 + 1.0f;
    w[2] = -1.5f * t3 + 2.0f * t2 + 0.5f * t;
    w[3] = 0.5f * t3 - 0.5f * t2;
}

}  // namespace hf::shape
