// The `application/x-hierface-params` stream format: per-frame appearance
// parameters c of one or more model nodes, flowing from the synthesis
// elements (keyframesrc, hmcmsynth) to hierrecon.
//
// Caps fields (all required except model-id):
//   nodes      (string)   comma list of node names in buffer order, e.g.
//                         "mouth" or "eye_l,eye_r,brow_l,brow_r"; no spaces,
//                         no empty or repeated names
//   node-dims  (string)   comma list of each node's c length, same order,
//                         e.g. "12,12,9,9"; each >= 1
//   dims       (int)      floats per frame = the sum of node-dims
//   rate       (fraction) frames per second; 50/1 (docs/method.md: synthesis
//                         runs at 50 Hz)
//   model-id   (string)   id of the .hface model the parameters belong to
//
// Buffers: exactly one frame per buffer, `dims` 32-bit floats in native
// endianness (no padding) = the nodes' c vectors concatenated in `nodes`
// order, in the model's own units (not s.d.). PTS = frame start, duration =
// one frame. GST_BUFFER_FLAG_GAP marks an invalid frame (consumers must not
// use its values; hierrecon renders the node means or repeats the last
// frame).
//
// Thread safety: the functions below are pure and thread-safe.
#pragma once

#include <gst/gst.h>

#include <string>
#include <vector>

#define HF_PARAMS_MEDIA_TYPE "application/x-hierface-params"
// Template caps for pads carrying parameters of any nodes (string fields
// cannot be ranges, so nodes/node-dims/model-id are left open).
#define HF_PARAMS_CAPS_TEMPLATE                        \
    HF_PARAMS_MEDIA_TYPE ", dims = (int) [ 1, 65536 ], " \
                         "rate = (fraction) [ 1/1, 1000/1 ]"

namespace hf::gst {

// The rate of parameter streams: synthesis runs at 50 Hz (docs/method.md),
// one frame per 20 ms MFCC hop. keyframesrc plays its keyframes at it.
constexpr int kParamsRateNum = 50;
constexpr int kParamsRateDen = 1;

struct ParamsNode {
    std::string name;
    int dims = 0;  // length of the node's c
    bool operator==(const ParamsNode& o) const { return name == o.name && dims == o.dims; }
};

struct ParamsFormat {
    std::vector<ParamsNode> nodes;  // buffer order
    int rateNum = kParamsRateNum;   // frames per second as a fraction
    int rateDen = kParamsRateDen;
    std::string modelId;            // empty: no model-id field

    int dims() const;                               // sum of node dims
    int offset(const std::string& node) const;      // first float of `node`, -1 if absent
    double frameRate() const { return double(rateNum) / rateDen; }
    // Same nodes in the same order, equal rates (as fractions) and model-id.
    bool operator==(const ParamsFormat& o) const;
    bool operator!=(const ParamsFormat& o) const { return !(*this == o); }
};

// Fixed caps describing `format`. Requires at least one node, unique
// non-empty names without ',' and each dims >= 1, and a positive rate
// (else g_return_val_if_fail → nullptr).
// Ensures: the caller owns the returned reference.
GstCaps* makeParamsCaps(const ParamsFormat& format);

// Reads fixed params caps. Returns false (leaving `format` untouched) when
// the caps are not fixed, not params, miss a required field, or the fields
// disagree (node and node-dims counts differ, dims is not their sum, a name
// is empty or repeated); then `why`, when given, says which field and value
// in one phrase without a final full stop (e.g. "dims is 8 but node-dims
// \"4,3\" add up to 7").
bool parseParamsCaps(const GstCaps* caps, ParamsFormat& format, std::string* why = nullptr);

}  // namespace hf::gst
