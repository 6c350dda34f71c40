#include "hierface/speech2face/speech_context.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <string>

namespace hf::speech2face {

void SpeechContext::validate() const
{
    if (frames < 0 || frames > 50 || step < 1 || step > 50)
        throw InvalidArgument("Speech context of " + std::to_string(frames) + " frames every " + std::to_string(step) +
                              " is out of range (0..50 frames, step 1..50).");
}

Eigen::MatrixXd withContext(const Eigen::MatrixXd& speech, const SpeechContext& context)
{
    context.validate();
    if (context.frames == 0) return speech;
    const Eigen::Index T = speech.rows(), S = speech.cols();
    const int n = 2 * context.frames + 1;
    Eigen::MatrixXd out(T, S * n);
    for (int k = 0; k < n; ++k) {
        const Eigen::Index offset = static_cast<Eigen::Index>(k - context.frames) * context.step;
        for (Eigen::Index t = 0; t < T; ++t) {
            const Eigen::Index src = std::clamp<Eigen::Index>(t + offset, 0, T - 1);
            out.block(t, k * S, 1, S) = speech.row(src);
        }
    }
    return out;
}

}  // namespace hf::speech2face
