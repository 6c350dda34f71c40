// Speech context for synthesis (beyond the thesis; its §11.5 names the
// missing look-ahead as a cause of late onsets): each frame's speech
// vector b_m,t is extended with its neighbours b_m,t±s·k (k = 1..frames)
// so that a model sees where the speech is going and where it came from.
// frames = 0 gives the thesis's input, the frame alone.
//
// Edges repeat the first/last frame. A non-finite frame makes every
// vector that includes it non-finite.
//
// Thread safety: value type and pure functions.
#pragma once

#include <Eigen/Core>

namespace hf::speech2face {

struct SpeechContext {
    int frames = 0;  // neighbours on each side (>= 0)
    int step = 1;    // distance between neighbours, in 20 ms frames (>= 1)

    int width(int speechDims) const { return speechDims * (2 * frames + 1); }
    // Throws hf::InvalidArgument when out of range.
    void validate() const;
};

// T × S → T × S·(2·frames + 1), columns ordered from the earliest
// neighbour to the latest (the frame itself in the middle).
Eigen::MatrixXd withContext(const Eigen::MatrixXd& speech, const SpeechContext& context);

}  // namespace hf::speech2face
