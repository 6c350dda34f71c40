// The `application/x-hierface-features` stream format: per-frame speech
// features (MFCC or speech-PCA coefficients) flowing from `mfcc` to the
// synthesis elements.
//
// Caps fields (all required except cvn and model-id):
//   kind      (string)   "mfcc" or "speech-pca"
//   dims      (int)      values per frame, >= 1
//   rate      (fraction) frames per second; 50/1 for the 20 ms hop at the
//                        usual rates (rate/hop reduced, so 11025 Hz with a
//                        220-sample hop says 11025/220)
//   cmn       (string)   cepstral mean normalisation applied upstream:
//                        "none", "utterance" or "running"
//   cvn       (string)   cepstral variance normalisation applied upstream:
//                        "utterance" or "running"; absent = "none" (so the
//                        caps of features without CVN read as before)
//   model-id  (string)   id of the .hface model whose speech PCA produced
//                        the features (kind=speech-pca only)
//
// Buffers: exactly one frame per buffer, `dims` 32-bit floats in native
// endianness (no padding), PTS = start of the frame's window, duration =
// one hop. GST_BUFFER_FLAG_GAP marks a frame whose values are not finite
// (its window held NaN/Inf samples, or a Δ neighbour did); consumers must
// not use its values.
//
// Thread safety: the functions below are pure and thread-safe.
#pragma once

#include <gst/gst.h>

#include <string>

// Template caps for pads carrying features of any shape.
#define HF_FEATURES_MEDIA_TYPE "application/x-hierface-features"
#define HF_FEATURES_CAPS_TEMPLATE                                                 \
    HF_FEATURES_MEDIA_TYPE ", kind = (string) { mfcc, speech-pca }, "             \
                           "dims = (int) [ 1, 4096 ], "                           \
                           "rate = (fraction) [ 1/1, 1000/1 ], "                  \
                           "cmn = (string) { none, utterance, running }"

namespace hf::gst {

enum class FeatureKind { Mfcc, SpeechPca };

struct FeaturesFormat {
    FeatureKind kind = FeatureKind::Mfcc;
    int dims = 0;
    int rateNum = 50;  // frames per second as a fraction
    int rateDen = 1;
    std::string cmn = "none";
    std::string cvn = "none";  // "none": no cvn field in the caps
    std::string modelId;  // empty: no model-id field

    double frameRate() const { return double(rateNum) / rateDen; }
    bool operator==(const FeaturesFormat& o) const;
};

const char* featureKindName(FeatureKind kind);  // "mfcc" | "speech-pca"

// Fixed caps describing `format`. Requires dims >= 1 and a positive rate.
// Ensures: the caller owns the returned reference.
GstCaps* makeFeaturesCaps(const FeaturesFormat& format);

// Reads fixed features caps. Returns false (leaving `format` untouched)
// when the caps are not fixed, not features, or miss a required field or
// hold a value outside the format; then `why`, when given, says which field
// and value in one phrase without a final full stop (e.g. "kind \"lpc\" is
// neither mfcc nor speech-pca").
bool parseFeaturesCaps(const GstCaps* caps, FeaturesFormat& format, std::string* why = nullptr);

}  // namespace hf::gst
