// Every element of the hierface plugin, given what it needs to stream (the
// tool-built test model, its corpus' clip and truth landmark file, test
// sources), goes NULL → READY → PAUSED → PLAYING → PAUSED → READY → NULL
// twice inside a pipeline (as gst-plugins-good's generic/states.c does):
// every state change must succeed and no ERROR may reach the bus. And the
// plugin registers exactly our elements, each with its GST_DEBUG category.
#include "test_support.hpp"
#include "tool_model.hpp"

#include <gst/gst.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <map>
#include <set>

namespace {

class GstEnv : public ::testing::Environment {
public:
    void SetUp() override { gst_init(nullptr, nullptr); }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new GstEnv);

const std::set<std::string> kOurElements = {"clipsrc",   "mfcc",      "landmarktrack", "keyframesrc",
                                            "hierrecon", "bgcompose", "hmcmsynth"};

const hf::test::LoadedToolModel& model()
{
    return hf::test::loadedToolModel("states-model");
}

// hmcmsynth needs /synth: a copy of the model with a small one trained by
// `hierface synth` (once per process; "" and a message on failure).
const std::string& synthModelPath(std::string* error)
{
    static std::string failure;
    static const std::string path = [] {
        const std::string out = model().dir + "/with-synth.hface";
        std::filesystem::copy_file(model().path, out, std::filesystem::copy_options::overwrite_existing);
        const hf::test::ToolResult r = hf::test::runTool(
            "synth " + out + " " + model().dir + "/corpus --states 8 --clusters 8 --restarts 1 --iterations 5", model().dir);
        if (r.status != 0) failure = "hierface synth failed: " + r.err;
        return r.status == 0 ? out : std::string();
    }();
    if (error) *error = failure;
    return path;
}

// A launch line per element around the element under test, named
// "subject"; each line feeds it what it needs to reach PLAYING. A pad the
// subject adds (clipsrc's video, audio) is linked to the element named
// "to-<pad>" each time it appears: the launch line's own delayed link would
// link only the first cycle's pads.
const std::map<std::string, std::function<std::string()>>& pipelines()
{
    static const std::map<std::string, std::function<std::string()>> lines = {
        {"clipsrc",
         [] {
             return "clipsrc name=subject location=" + model().clip() +
                    " queue name=to-video ! fakesink queue name=to-audio ! fakesink";
         }},
        {"mfcc", [] { return std::string("audiotestsrc num-buffers=20 ! audioconvert ! audioresample ! mfcc name=subject ! fakesink"); }},
        {"landmarktrack",
         [] {
             return "videotestsrc ! video/x-raw,format=BGR,width=360,height=288,framerate=25/1 ! "
                    "landmarktrack name=subject landmark-file=" + model().truthFor(model().clip()) + " ! fakesink";
         }},
        {"keyframesrc", [] { return "keyframesrc name=subject model=" + model().path + " blink=true ! fakesink"; }},
        {"hierrecon",
         [] {
             return "keyframesrc model=" + model().path + " blink=true ! hierrecon name=subject model=" + model().path +
                    " ! fakesink";
         }},
        {"hmcmsynth",
         [] {
             return "audiotestsrc num-buffers=60 ! audioconvert ! audioresample ! mfcc ! hmcmsynth name=subject model=" +
                    synthModelPath(nullptr) + " ! fakesink";
         }},
        {"bgcompose",
         [] {
             return std::string("bgcompose name=subject ! fakesink "
                                "videotestsrc ! video/x-raw,format=BGR,width=320,height=240 ! subject.background "
                                "videotestsrc ! video/x-raw,format=RGBA,width=160,height=120 ! subject.face");
         }},
    };
    return lines;
}

std::vector<std::string> hierfaceElements()
{
    gst_init(nullptr, nullptr);  // runs while gtest registers the cases, before any Environment
    std::vector<std::string> names;
    GList* features = gst_registry_get_feature_list_by_plugin(gst_registry_get(), "hierface");
    for (GList* l = features; l; l = l->next)
        if (GST_IS_ELEMENT_FACTORY(l->data)) names.push_back(gst_plugin_feature_get_name(GST_PLUGIN_FEATURE(l->data)));
    gst_plugin_feature_list_free(features);
    std::sort(names.begin(), names.end());
    return names;
}

bool hasDebugCategory(const std::string& name)
{
    GSList* all = gst_debug_get_all_categories();
    bool found = false;
    for (GSList* l = all; l && !found; l = l->next)
        found = name == gst_debug_category_get_name(static_cast<GstDebugCategory*>(l->data));
    g_slist_free(all);
    return found;
}

TEST(Plugin, RegistersExactlyOurElementsEachWithADebugCategory)
{
    const auto names = hierfaceElements();
    EXPECT_EQ(std::set<std::string>(names.begin(), names.end()), kOurElements);
    for (const auto& n : names) {
        GstElement* e = gst_element_factory_make(n.c_str(), nullptr);  // runs class_init
        ASSERT_NE(e, nullptr) << n;
        gst_object_unref(e);
        EXPECT_TRUE(hasDebugCategory(n)) << n << " has no GST_DEBUG category named after it";
    }
}

// The first ERROR on the bus within `wait` as "element: message (debug)",
// "" when there is none.
std::string popError(GstBus* bus, GstClockTime wait = 0)
{
    GstMessage* m = gst_bus_timed_pop_filtered(bus, wait, GST_MESSAGE_ERROR);
    if (!m) return {};
    GError* e = nullptr;
    gchar* debug = nullptr;
    gst_message_parse_error(m, &e, &debug);
    const std::string text = std::string(GST_OBJECT_NAME(GST_MESSAGE_SRC(m))) + ": " + e->message + " (" +
                             (debug ? debug : "") + ")";
    g_error_free(e);
    g_free(debug);
    gst_message_unref(m);
    return text;
}

void linkToNamedBranch(GstElement*, GstPad* pad, gpointer pipe)
{
    gchar* name = gst_pad_get_name(pad);
    GstElement* to = gst_bin_get_by_name(GST_BIN(pipe), (std::string("to-") + name).c_str());
    g_free(name);
    if (!to) return;
    GstPad* sink = gst_element_get_static_pad(to, "sink");
    EXPECT_EQ(gst_pad_link(pad, sink), GST_PAD_LINK_OK);
    gst_object_unref(sink);
    gst_object_unref(to);
}

// Sets `pipe` to `s` and waits for the change to finish (model loading and
// preroll take seconds under valgrind).
GstStateChangeReturn changeState(GstElement* pipe, GstState s)
{
    GstStateChangeReturn r = gst_element_set_state(pipe, s);
    if (r == GST_STATE_CHANGE_ASYNC) r = gst_element_get_state(pipe, nullptr, nullptr, 30 * GST_SECOND);
    return r;
}

class StateCycle : public ::testing::TestWithParam<std::string> {};

TEST_P(StateCycle, UpToPlayingAndDownTwice)
{
    const std::string element = GetParam();
    const auto line = pipelines().find(element);
    ASSERT_NE(line, pipelines().end()) << element << " has no state-cycle pipeline in tests/elements/states.cpp";
    if (element != "mfcc" && element != "bgcompose") {
        HF_REQUIRE_TOOL_MODEL(model());
    }
    if (element == "hmcmsynth") {
        std::string error;
        ASSERT_FALSE(synthModelPath(&error).empty()) << error;
    }
    GError* err = nullptr;
    GstElement* pipe = gst_parse_launch(line->second().c_str(), &err);
    ASSERT_NE(pipe, nullptr) << (err ? err->message : "parse error");
    GstElement* subject = gst_bin_get_by_name(GST_BIN(pipe), "subject");
    ASSERT_NE(subject, nullptr);
    g_signal_connect(subject, "pad-added", G_CALLBACK(linkToNamedBranch), pipe);
    EXPECT_STREQ(GST_OBJECT_NAME(gst_element_get_factory(subject)), element.c_str());
    GstBus* bus = gst_element_get_bus(pipe);
    const GstState up[] = {GST_STATE_READY, GST_STATE_PAUSED, GST_STATE_PLAYING};
    const GstState down[] = {GST_STATE_PAUSED, GST_STATE_READY, GST_STATE_NULL};
    for (int cycle = 0; cycle < 2; ++cycle) {
        for (GstState s : up) {
            const GstStateChangeReturn r = changeState(pipe, s);
            EXPECT_TRUE(r == GST_STATE_CHANGE_SUCCESS || r == GST_STATE_CHANGE_NO_PREROLL)
                << element << " cycle " << cycle << " to " << gst_element_state_get_name(s) << ": "
                << gst_element_state_change_return_get_name(r) << " " << popError(bus);
            GstState now = GST_STATE_VOID_PENDING;
            gst_element_get_state(subject, &now, nullptr, 0);
            EXPECT_EQ(now, s) << element << " cycle " << cycle;
        }
        // It streams a little in PLAYING before coming down.
        const std::string playing = popError(bus, 200 * GST_MSECOND);
        EXPECT_TRUE(playing.empty()) << element << " cycle " << cycle << " in PLAYING: " << playing;
        for (GstState s : down) {
            EXPECT_EQ(changeState(pipe, s), GST_STATE_CHANGE_SUCCESS)
                << element << " cycle " << cycle << " to " << gst_element_state_get_name(s);
        }
        const std::string error = popError(bus);
        EXPECT_TRUE(error.empty()) << element << " cycle " << cycle << ": " << error;
        gst_bus_set_flushing(bus, TRUE);
        gst_bus_set_flushing(bus, FALSE);
    }
    gst_object_unref(bus);
    gst_object_unref(subject);
    gst_object_unref(pipe);
}

INSTANTIATE_TEST_SUITE_P(Hierface, StateCycle, ::testing::ValuesIn(hierfaceElements()),
    [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
