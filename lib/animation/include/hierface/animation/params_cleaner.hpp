// What happens to streamed appearance parameters between their source
// (keyframesrc, speech-driven synthesis, live tracking) and the
// Reconstructor:
//  - bind(): checks a stream's node layout against the model's nodes (every
//    node present with the same number of modes) and maps stream floats to
//    nodes;
//  - clean(): non-finite values → the last valid value of that float (0
//    before any), then each mode clamped to ±limit s.d. of the node's
//    appearance model (kParamLimitSd: Table 10.1);
//  - assemble(): one c per model node = the stream's slice (zeros for nodes
//    the stream lacks) + the keyframe animation's c (added, not replaced, so
//    a keyframed brow or blink rides on a speech-driven or tracked value),
//    clamped again to ±limit s.d. Nodes neither in the stream nor animated
//    stay empty (the Reconstructor renders their mean).
//
// Thread safety: not reentrant (keeps the last valid values); one per stream.
#pragma once

#include "hierface/animation/param_limit.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace hf::model {
class SpeakerModel;
}

namespace hf::animation {

// A node parameters may be streamed for: its name and the s.d. of each mode
// of its appearance model (the length of its c).
struct ParamsNode {
    std::string name;
    Eigen::VectorXd standardDeviations;
};

// The model's nodes, in its order (name, node.appearance.standardDeviations()).
std::vector<ParamsNode> paramsNodes(const model::SpeakerModel& model);

class ParamsCleaner {
public:
    // `nodes` in model order (the order of assemble()'s output). Requires
    // limitSd > 0 and finite (else hf::InvalidArgument).
    explicit ParamsCleaner(std::vector<ParamsNode> nodes, double limitSd = kParamLimitSd);

    // Binds the stream layout (names and c lengths in buffer order). Returns
    // "" on success, else one sentence naming the mismatch (unknown node,
    // other number of modes, repeated node), and leaves the binding unchanged.
    std::string bind(const std::vector<std::string>& names, const std::vector<int>& dims);
    int streamDims() const { return dims_; }

    struct Counts {
        std::int64_t nonFinite = 0, clamped = 0;
    };
    // Cleans one stream frame in place (streamDims() floats, else
    // hf::InvalidArgument; see above).
    Counts clean(Eigen::VectorXf& frame);
    // The last valid stream values (zeros before any frame): a GAP frame's.
    const Eigen::VectorXf& lastValid() const { return lastValid_; }

    // c for every node into `out` (resized to the node count, storage
    // reused). `animation` is null or holds one c per node (Keyframes
    // evaluated over targetsFromModel(model)); `animated[j]` says whether
    // node j is driven by it. Returns the number of values clamped.
    std::int64_t assemble(const Eigen::VectorXf& stream, const std::vector<Eigen::VectorXd>* animation,
                          const std::vector<bool>& animated, std::vector<Eigen::VectorXd>& out) const;

private:
    int find(const std::string& name) const;

    std::vector<ParamsNode> nodes_;
    std::vector<Eigen::VectorXd> bound_;    // per node: ±limit·s.d. per mode
    std::vector<int> offset_;               // per node: first stream float, -1 absent
    Eigen::VectorXf low_, high_;            // per stream float: clamp range
    Eigen::VectorXf lastValid_;
    int dims_ = 0;
};

}  // namespace hf::animation
