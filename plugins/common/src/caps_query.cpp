#include "hierface/gst/caps_query.h"

gboolean hf_answer_caps_query(GstQuery* query, GstCaps* caps)
{
    GstCaps* filter = nullptr;
    gst_query_parse_caps(query, &filter);
    if (filter) {
        GstCaps* both = gst_caps_intersect_full(filter, caps, GST_CAPS_INTERSECT_FIRST);
        gst_caps_unref(caps);
        caps = both;
    }
    gst_query_set_caps_result(query, caps);
    gst_caps_unref(caps);
    return TRUE;
}

gboolean hf_answer_src_caps_query(GstQuery* query, GstPad* pad, GstObject* owner, GstCaps* const* stored)
{
    GstCaps* caps = gst_pad_get_current_caps(pad);
    if (!caps && stored) {
        GST_OBJECT_LOCK(owner);
        if (*stored) caps = gst_caps_ref(*stored);
        GST_OBJECT_UNLOCK(owner);
    }
    return hf_answer_caps_query(query, caps ? caps : gst_pad_get_pad_template_caps(pad));
}
