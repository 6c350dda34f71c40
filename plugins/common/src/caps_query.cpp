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
