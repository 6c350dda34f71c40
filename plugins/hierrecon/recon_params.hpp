// What hierrecon does to parameter values between the stream and the
// Reconstructor (plain C++, no GStreamer types):
//  - bind(): checks a stream's node layout against the model (every node
//    present with the same number of modes) and maps stream floats to nodes;
//  - clean(): non-finite values → the last valid value of that float (0
//    before any), then each mode clamped to ±limit s.d. of the node's
//    appearance model (limit 3: Table 10.1);
//  - assemble(): one c per model node = the stream's slice (zeros for nodes
//    the stream lacks) + the keyframe animation's c (added, not replaced, so
//    a keyframed brow or blink rides on a speech-driven or tracked value),
//    clamped again to ±limit s.d. Nodes neither in the stream nor animated
//    stay empty (the Reconstructor renders their mean).
//
// Thread safety: not reentrant (keeps the last valid values); one per stream.
#pragma once

#include "hierface/model/speaker_model.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace hf::gst {

class ReconParams {
public:
    // Keeps a reference: `model` must outlive this object. limit > 0 (s.d.).
    explicit ReconParams(const model::SpeakerModel& model, double limit = 3.0);

    // Binds the stream layout (names and c lengths in buffer order). Returns
    // "" on success, else one sentence naming the mismatch (unknown node,
    // other number of modes, repeated node), and leaves the binding unchanged.
    std::string bind(const std::vector<std::string>& names, const std::vector<int>& dims);
    int streamDims() const { return dims_; }

    struct Counts {
        std::int64_t nonFinite = 0, clamped = 0;
    };
    // Cleans one stream frame in place (streamDims() floats, see above).
    Counts clean(Eigen::VectorXf& frame);
    // The last valid stream values (zeros before any frame): a GAP frame's.
    const Eigen::VectorXf& lastValid() const { return lastValid_; }

    // c for every model node into `out` (resized to the node count, storage
    // reused). `animation` is null or holds one c per model node (Keyframes
    // evaluated over targetsFromModel(model)); `animated[j]` says whether
    // node j is driven by it. Returns the number of values clamped.
    std::int64_t assemble(const Eigen::VectorXf& stream, const std::vector<Eigen::VectorXd>* animation,
                          const std::vector<bool>& animated, std::vector<Eigen::VectorXd>& out) const;

private:
    const model::SpeakerModel& model_;
    double limit_;
    std::vector<Eigen::VectorXd> bound_;    // per node: ±limit·s.d. per mode
    std::vector<int> offset_;               // per model node: first stream float, -1 absent
    Eigen::VectorXf low_, high_;            // per stream float: clamp range
    Eigen::VectorXf lastValid_;
    int dims_ = 0;
};

}  // namespace hf::gst
