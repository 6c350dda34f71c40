// Runs a gst-launch line in-process for the launch-line tests.
#pragma once

#include <gst/gst.h>
#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace hf::test {

// Called with each buffer reaching the sink pad of the element named "out"
// (from the streaming thread), and with the pipeline after EOS before it is
// stopped (to read counters such as bgcompose's passed-through).
using BufferSeen = std::function<void(GstPad* pad, GstBuffer* buffer)>;
using AfterEos = std::function<void(GstElement* pipeline)>;

// Runs `line` to EOS within `timeoutSeconds` and returns the buffers that
// reached "out", or -1 (with a test failure naming the line) on a parse
// error, an ERROR message or no EOS (afterEos is not called then).
inline long runLine(const std::string& line, int timeoutSeconds, const BufferSeen& seen, const AfterEos& afterEos)
{
    GError* err = nullptr;
    GstElement* pipe = gst_parse_launch(line.c_str(), &err);
    if (!pipe) {
        ADD_FAILURE() << (err ? err->message : "parse error") << ": " << line;
        g_clear_error(&err);
        return -1;
    }
    struct Probe {
        long count = 0;
        const BufferSeen* seen;
    } probe{0, &seen};
    GstElement* out = gst_bin_get_by_name(GST_BIN(pipe), "out");
    GstPad* pad = gst_element_get_static_pad(out, "sink");
    gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER,
        [](GstPad* p, GstPadProbeInfo* info, gpointer data) {
            auto* pr = static_cast<Probe*>(data);
            ++pr->count;
            if (*pr->seen) (*pr->seen)(p, GST_PAD_PROBE_INFO_BUFFER(info));
            return GST_PAD_PROBE_OK;
        },
        &probe, nullptr);
    gst_object_unref(pad);
    gst_object_unref(out);
    gst_element_set_state(pipe, GST_STATE_PLAYING);
    GstBus* bus = gst_element_get_bus(pipe);
    GstMessage* m = gst_bus_timed_pop_filtered(bus, GstClockTime(timeoutSeconds) * GST_SECOND, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    long result = probe.count;
    if (!m) {
        ADD_FAILURE() << "no EOS within " << timeoutSeconds << " s: " << line;
        result = -1;
    } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
        GError* e = nullptr;
        gst_message_parse_error(m, &e, nullptr);
        ADD_FAILURE() << e->message << ": " << line;
        g_error_free(e);
        result = -1;
    } else if (afterEos) {
        afterEos(pipe);
    }
    if (m) gst_message_unref(m);
    gst_object_unref(bus);
    gst_element_set_state(pipe, GST_STATE_NULL);
    gst_object_unref(pipe);
    return result;
}

// runLine counting the buffers only.
inline long runCounting(const std::string& line, int timeoutSeconds = 30)
{
    return runLine(line, timeoutSeconds, {}, {});
}

}  // namespace hf::test
