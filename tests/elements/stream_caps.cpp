// The hierface stream formats (plugins/common params_caps.hpp and
// features_caps.hpp): caps made from a format read back as that format,
// and caps that are not the format are refused with the field and value
// that are wrong, leaving the caller's format untouched.
#include "hierface/gst/features_caps.hpp"
#include "hierface/gst/params_caps.hpp"

#include <gst/gst.h>
#include <gtest/gtest.h>

#include <string>

namespace {

class GstEnv : public ::testing::Environment {
public:
    void SetUp() override { gst_init(nullptr, nullptr); }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new GstEnv);

struct Refused {
    const char* caps;
    const char* why;  // a part of the reason
};

// Each case's caps (after `mediaType, `) are refused by `parse` with its
// reason, and `f` is left as it was.
template <class Format, class Parse, size_t N>
void expectRefused(const std::string& mediaType, const Refused (&cases)[N], const Format& f, Parse parse)
{
    for (const auto& c : cases) {
        GstCaps* caps = gst_caps_from_string((mediaType + ", " + c.caps).c_str());
        ASSERT_NE(caps, nullptr) << c.caps;
        Format g = f;
        std::string why;
        EXPECT_FALSE(parse(caps, g, &why)) << c.caps;
        EXPECT_NE(why.find(c.why), std::string::npos) << c.caps << ": " << why;
        EXPECT_TRUE(g == f) << "format changed on failure";
        EXPECT_FALSE(parse(caps, g, nullptr)) << "without a reason asked for";
        gst_caps_unref(caps);
    }
}

TEST(ParamsCaps, RoundTrip)
{
    hf::gst::ParamsFormat f;
    f.nodes = {{"eye_l", 4}, {"eye_r", 3}};
    f.modelId = "abc";
    GstCaps* caps = hf::gst::makeParamsCaps(f);
    ASSERT_NE(caps, nullptr);
    const GstStructure* s = gst_caps_get_structure(caps, 0);
    EXPECT_STREQ(gst_structure_get_string(s, "nodes"), "eye_l,eye_r");
    EXPECT_STREQ(gst_structure_get_string(s, "node-dims"), "4,3");
    int dims = 0;
    EXPECT_TRUE(gst_structure_get_int(s, "dims", &dims));
    EXPECT_EQ(dims, 7);
    hf::gst::ParamsFormat g;
    std::string why = "untouched";
    EXPECT_TRUE(hf::gst::parseParamsCaps(caps, g, &why));
    EXPECT_EQ(why, "untouched") << "a reason for accepted caps";
    EXPECT_TRUE(g == f);
    EXPECT_EQ(g.offset("eye_r"), 4);
    EXPECT_EQ(g.offset("mouth"), -1);
    gst_caps_unref(caps);
    // Rates compare as fractions; node order matters.
    hf::gst::ParamsFormat r = f;
    r.rateNum = 100;
    r.rateDen = 2;
    EXPECT_TRUE(r == f);
    std::swap(r.nodes[0], r.nodes[1]);
    EXPECT_TRUE(r != f);
}

TEST(ParamsCaps, RefusedCapsSayWhichFieldAndValue)
{
    const Refused cases[] = {
        {"nodes=(string)\"eye_l,eye_r\", node-dims=(string)\"4\", dims=(int)4, rate=(fraction)50/1",
         "nodes \"eye_l,eye_r\" names 2 nodes but node-dims \"4\" gives 1 lengths"},
        {"nodes=(string)\"eye_l,eye_r\", node-dims=(string)\"4,3\", dims=(int)8, rate=(fraction)50/1",
         "dims is 8 but node-dims \"4,3\" add up to 7"},
        {"nodes=(string)\"eye_l,eye_l\", node-dims=(string)\"4,3\", dims=(int)7, rate=(fraction)50/1",
         "node eye_l is named twice"},
        {"nodes=(string)\"eye_l\", node-dims=(string)\"0\", dims=(int)0, rate=(fraction)50/1",
         "node-dims entry \"0\" of node eye_l is not a whole number of at least 1"},
        {"nodes=(string)\"eye_l\", node-dims=(string)\"4x\", dims=(int)4, rate=(fraction)50/1",
         "node-dims entry \"4x\" of node eye_l"},
        {"nodes=(string)\"eye_l,\", node-dims=(string)\"4,3\", dims=(int)7, rate=(fraction)50/1", "a node name is empty"},
        {"nodes=(string)\"eye l\", node-dims=(string)\"4\", dims=(int)4, rate=(fraction)50/1",
         "the node name \"eye l\" holds a comma or space"},
        {"node-dims=(string)\"4\", dims=(int)4, rate=(fraction)50/1", "the string field nodes is missing"},
        {"nodes=(string)\"eye_l\", dims=(int)4, rate=(fraction)50/1", "the string field node-dims is missing"},
        {"nodes=(string)\"eye_l\", node-dims=(string)\"4\", rate=(fraction)50/1", "the int field dims is missing"},
        {"nodes=(string)\"eye_l\", node-dims=(string)\"4\", dims=(int)4", "the fraction field rate is missing"},
        {"nodes=(string)\"eye_l\", node-dims=(string)\"4\", dims=(int)4, rate=(fraction)0/1", "rate 0/1 is not positive"},
    };
    hf::gst::ParamsFormat f;
    f.nodes = {{"mouth", 5}};
    expectRefused(HF_PARAMS_MEDIA_TYPE, cases, f, hf::gst::parseParamsCaps);
    GstCaps* other = gst_caps_from_string("application/x-hierface-features, nodes=(string)\"eye_l\", node-dims=(string)\"4\", "
                                          "dims=(int)4, rate=(fraction)50/1");
    std::string why;
    EXPECT_FALSE(hf::gst::parseParamsCaps(other, f, &why));
    EXPECT_NE(why.find("the media type is application/x-hierface-features"), std::string::npos) << why;
    gst_caps_unref(other);
    GstCaps* open = gst_caps_from_string(HF_PARAMS_CAPS_TEMPLATE);
    EXPECT_FALSE(hf::gst::parseParamsCaps(open, f, &why));
    EXPECT_EQ(why, "the caps are not fixed");
    gst_caps_unref(open);
    EXPECT_FALSE(hf::gst::parseParamsCaps(nullptr, f, &why));
    EXPECT_EQ(why, "there are no caps");
}

TEST(FeaturesCaps, RoundTrip)
{
    hf::gst::FeaturesFormat f;
    f.kind = hf::gst::FeatureKind::SpeechPca;
    f.dims = 12;
    f.rateNum = 11025;
    f.rateDen = 220;
    f.cmn = "running";
    f.modelId = "m1";
    GstCaps* caps = hf::gst::makeFeaturesCaps(f);
    ASSERT_NE(caps, nullptr);
    GstCaps* tmpl = gst_caps_from_string(HF_FEATURES_CAPS_TEMPLATE);
    EXPECT_TRUE(gst_caps_is_subset(caps, tmpl)) << "made caps outside the template";
    gst_caps_unref(tmpl);
    hf::gst::FeaturesFormat g;
    EXPECT_TRUE(hf::gst::parseFeaturesCaps(caps, g));
    EXPECT_TRUE(g == f);
    EXPECT_EQ(g.cvn, "none");
    EXPECT_FALSE(gst_structure_has_field(gst_caps_get_structure(caps, 0), "cvn")) << "cvn=none is the absent field";
    gst_caps_unref(caps);
    f.cvn = "running";
    caps = hf::gst::makeFeaturesCaps(f);
    hf::gst::FeaturesFormat h;
    EXPECT_TRUE(hf::gst::parseFeaturesCaps(caps, h));
    EXPECT_EQ(h.cvn, "running");
    EXPECT_TRUE(h == f);
    EXPECT_FALSE(h == g);
    gst_caps_unref(caps);
}

TEST(FeaturesCaps, RefusedCapsSayWhichFieldAndValue)
{
    const Refused cases[] = {
        {"kind=(string)lpc, dims=(int)13, rate=(fraction)50/1, cmn=(string)none", "kind \"lpc\" is neither mfcc nor speech-pca"},
        {"dims=(int)13, rate=(fraction)50/1, cmn=(string)none", "the string field kind is missing"},
        {"kind=(string)mfcc, dims=(int)13, rate=(fraction)50/1", "the string field cmn is missing"},
        {"kind=(string)mfcc, rate=(fraction)50/1, cmn=(string)none", "the int field dims is missing"},
        {"kind=(string)mfcc, dims=(int)0, rate=(fraction)50/1, cmn=(string)none", "dims 0 is not at least 1"},
        {"kind=(string)mfcc, dims=(int)13, cmn=(string)none", "the fraction field rate is missing"},
        {"kind=(string)mfcc, dims=(int)13, rate=(fraction)0/1, cmn=(string)none", "rate 0/1 is not positive"},
        {"kind=(string)mfcc, dims=(int)13, rate=(fraction)50/1, cmn=(string)none, cvn=(string)global",
         "cvn \"global\" is neither none, utterance nor running"},
    };
    hf::gst::FeaturesFormat f;
    f.dims = 3;
    expectRefused(HF_FEATURES_MEDIA_TYPE, cases, f, hf::gst::parseFeaturesCaps);
    GstCaps* audio = gst_caps_from_string("audio/x-raw, rate=(int)16000");
    std::string why;
    EXPECT_FALSE(hf::gst::parseFeaturesCaps(audio, f, &why));
    EXPECT_EQ(why, "the media type is audio/x-raw, not application/x-hierface-features");
    gst_caps_unref(audio);
}

}  // namespace
