// Cycles every element of the hierface plugin through NULL → READY →
// PAUSED → PLAYING → PAUSED → READY → NULL, twice, inside a pipeline (as
// gst-plugins-good's generic/states.c does). An upward transition may fail
// only with an ERROR on the bus (a required property is unset); the way
// down must always succeed.
#include "test_support.hpp"

#include <gst/gst.h>
#include <gtest/gtest.h>

#include <algorithm>

namespace {

class GstEnv : public ::testing::Environment {
public:
    void SetUp() override { gst_init(nullptr, nullptr); }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new GstEnv);

std::string toneFile()
{
    static const std::string path = [] {
        const std::string p = hf::test::scratchDir("states") + "/tone.wav";
        GstElement* pipe = gst_parse_launch(("audiotestsrc num-buffers=5 ! wavenc ! filesink location=" + p).c_str(),
                                            nullptr);
        gst_element_set_state(pipe, GST_STATE_PLAYING);
        GstBus* bus = gst_element_get_bus(pipe);
        gst_message_unref(gst_bus_timed_pop_filtered(bus, 30 * GST_SECOND,
            GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR)));
        gst_object_unref(bus);
        gst_element_set_state(pipe, GST_STATE_NULL);
        gst_object_unref(pipe);
        return p;
    }();
    return path;
}

std::vector<std::string> hierfaceElements()
{
    gst_init(nullptr, nullptr);  // runs while gtest registers the cases, before any Environment
    std::vector<std::string> names;
    GList* features = gst_registry_get_feature_list_by_plugin(gst_registry_get(), "hierface");
    for (GList* l = features; l; l = l->next)
        if (GST_IS_ELEMENT_FACTORY(l->data)) names.push_back(gst_plugin_feature_get_name(GST_PLUGIN_FEATURE(l->data)));
    gst_plugin_feature_list_free(features);
    return names;
}

TEST(States, PluginHasOurElements)
{
    const auto names = hierfaceElements();
    for (const char* required : {"clipsrc", "mfcc"})
        EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required << " not registered";
}

class StateCycle : public ::testing::TestWithParam<std::string> {};

TEST_P(StateCycle, UpAndDownTwice)
{
    GstElement* pipe = gst_pipeline_new("states");
    GstElement* e = gst_element_factory_make(GetParam().c_str(), nullptr);
    ASSERT_NE(e, nullptr);
    if (g_object_class_find_property(G_OBJECT_GET_CLASS(e), "location"))
        g_object_set(e, "location", toneFile().c_str(), nullptr);
    gst_bin_add(GST_BIN(pipe), e);
    GstBus* bus = gst_element_get_bus(pipe);
    const GstState up[] = {GST_STATE_READY, GST_STATE_PAUSED, GST_STATE_PLAYING};
    const GstState down[] = {GST_STATE_PAUSED, GST_STATE_READY, GST_STATE_NULL};
    for (int cycle = 0; cycle < 2; ++cycle) {
        GstState reached = GST_STATE_NULL;
        for (GstState s : up) {
            GstStateChangeReturn r = gst_element_set_state(pipe, s);
            if (r == GST_STATE_CHANGE_ASYNC) r = gst_element_get_state(pipe, nullptr, nullptr, 10 * GST_SECOND);
            if (r == GST_STATE_CHANGE_FAILURE) {
                GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
                EXPECT_NE(m, nullptr) << GetParam() << " failed to reach " << gst_element_state_get_name(s)
                                      << " without an error message";
                if (m) gst_message_unref(m);
                break;
            }
            EXPECT_NE(r, GST_STATE_CHANGE_ASYNC) << GetParam() << " stuck going to " << gst_element_state_get_name(s);
            reached = s;
        }
        // Down through the states below the one reached (setting a state
        // above it would be another upward step).
        for (GstState s : down) {
            if (s < reached || s == GST_STATE_NULL) {
                EXPECT_NE(gst_element_set_state(pipe, s), GST_STATE_CHANGE_FAILURE) << GetParam();
            }
        }
        gst_bus_set_flushing(bus, TRUE);
        gst_bus_set_flushing(bus, FALSE);
    }
    gst_object_unref(bus);
    gst_object_unref(pipe);
}

INSTANTIATE_TEST_SUITE_P(Hierface, StateCycle, ::testing::ValuesIn(hierfaceElements()),
    [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
