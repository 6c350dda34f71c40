#include "hierface/gst/features_caps.hpp"

#include <cstring>

namespace hf::gst {

bool FeaturesFormat::operator==(const FeaturesFormat& o) const
{
    return kind == o.kind && dims == o.dims && rateNum * o.rateDen == o.rateNum * rateDen &&
           cmn == o.cmn && modelId == o.modelId;
}

const char* featureKindName(FeatureKind kind)
{
    return kind == FeatureKind::SpeechPca ? "speech-pca" : "mfcc";
}

GstCaps* makeFeaturesCaps(const FeaturesFormat& format)
{
    g_return_val_if_fail(format.dims >= 1 && format.rateNum > 0 && format.rateDen > 0, nullptr);
    GstCaps* caps = gst_caps_new_simple(HF_FEATURES_MEDIA_TYPE,  //
        "kind", G_TYPE_STRING, featureKindName(format.kind),    //
        "dims", G_TYPE_INT, format.dims,                         //
        "rate", GST_TYPE_FRACTION, format.rateNum, format.rateDen,
        "cmn", G_TYPE_STRING, format.cmn.c_str(), nullptr);
    if (!format.modelId.empty())
        gst_caps_set_simple(caps, "model-id", G_TYPE_STRING, format.modelId.c_str(), nullptr);
    return caps;
}

bool parseFeaturesCaps(const GstCaps* caps, FeaturesFormat& format)
{
    if (!caps || !gst_caps_is_fixed(caps)) return false;
    const GstStructure* s = gst_caps_get_structure(caps, 0);
    if (!gst_structure_has_name(s, HF_FEATURES_MEDIA_TYPE)) return false;
    FeaturesFormat f;
    const char* kind = gst_structure_get_string(s, "kind");
    const char* cmn = gst_structure_get_string(s, "cmn");
    if (!kind || !cmn) return false;
    if (!std::strcmp(kind, "mfcc"))
        f.kind = FeatureKind::Mfcc;
    else if (!std::strcmp(kind, "speech-pca"))
        f.kind = FeatureKind::SpeechPca;
    else
        return false;
    f.cmn = cmn;
    if (!gst_structure_get_int(s, "dims", &f.dims) || f.dims < 1) return false;
    if (!gst_structure_get_fraction(s, "rate", &f.rateNum, &f.rateDen) || f.rateNum <= 0 ||
        f.rateDen <= 0)
        return false;
    if (const char* id = gst_structure_get_string(s, "model-id")) f.modelId = id;
    format = f;
    return true;
}

}  // namespace hf::gst
