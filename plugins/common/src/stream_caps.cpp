#include "hierface/gst/features_caps.hpp"

#include <cstring>

namespace hf::gst {

bool FeaturesFormat::operator==(const FeaturesFormat& o) const
{
    return kind == o.kind && dims == o.dims && rateNum * o.rateDen == o.rateNum * rateDen &&
           cmn == o.cmn && cvn == o.cvn && modelId == o.modelId;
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
    if (format.cvn != "none") gst_caps_set_simple(caps, "cvn", G_TYPE_STRING, format.cvn.c_str(), nullptr);
    if (!format.modelId.empty())
        gst_caps_set_simple(caps, "model-id", G_TYPE_STRING, format.modelId.c_str(), nullptr);
    return caps;
}

namespace {

// Sets *why (when asked) and returns false, for parseFeaturesCaps.
bool refuse(std::string* why, const std::string& reason)
{
    if (why) *why = reason;
    return false;
}

}  // namespace

bool parseFeaturesCaps(const GstCaps* caps, FeaturesFormat& format, std::string* why)
{
    if (!caps || gst_caps_is_empty(caps)) return refuse(why, "there are no caps");
    if (!gst_caps_is_fixed(caps)) return refuse(why, "the caps are not fixed");
    const GstStructure* s = gst_caps_get_structure(caps, 0);
    if (!gst_structure_has_name(s, HF_FEATURES_MEDIA_TYPE))
        return refuse(why, std::string("the media type is ") + gst_structure_get_name(s) + ", not " HF_FEATURES_MEDIA_TYPE);
    FeaturesFormat f;
    const char* kind = gst_structure_get_string(s, "kind");
    const char* cmn = gst_structure_get_string(s, "cmn");
    if (!kind) return refuse(why, "the string field kind is missing");
    if (!cmn) return refuse(why, "the string field cmn is missing");
    if (!std::strcmp(kind, "mfcc"))
        f.kind = FeatureKind::Mfcc;
    else if (!std::strcmp(kind, "speech-pca"))
        f.kind = FeatureKind::SpeechPca;
    else
        return refuse(why, "kind \"" + std::string(kind) + "\" is neither mfcc nor speech-pca");
    f.cmn = cmn;
    if (!gst_structure_get_int(s, "dims", &f.dims)) return refuse(why, "the int field dims is missing");
    if (f.dims < 1) return refuse(why, "dims " + std::to_string(f.dims) + " is not at least 1");
    if (!gst_structure_get_fraction(s, "rate", &f.rateNum, &f.rateDen))
        return refuse(why, "the fraction field rate is missing");
    if (f.rateNum <= 0 || f.rateDen <= 0)
        return refuse(why, "rate " + std::to_string(f.rateNum) + "/" + std::to_string(f.rateDen) + " is not positive");
    if (gst_structure_has_field(s, "cvn")) {
        const char* cvn = gst_structure_get_string(s, "cvn");
        if (!cvn) return refuse(why, "the field cvn is not a string");
        if (std::strcmp(cvn, "none") && std::strcmp(cvn, "utterance") && std::strcmp(cvn, "running"))
            return refuse(why, "cvn \"" + std::string(cvn) + "\" is neither none, utterance nor running");
        f.cvn = cvn;
    }
    if (const char* id = gst_structure_get_string(s, "model-id")) f.modelId = id;
    format = f;
    return true;
}

}  // namespace hf::gst
