/* Answering CAPS queries in elements with hand-written pad functions. */
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

/* Sets the result of the CAPS @query to @caps (consumed) intersected with
 * the query's filter, if any, keeping the filter's order. Returns TRUE. */
gboolean hf_answer_caps_query (GstQuery *query, GstCaps *caps);

/* The CAPS query of a source pad whose caps the element decides: the pad's
 * current caps, else *@stored (read under @owner's object lock; @stored
 * may be NULL), else the pad template. Returns TRUE. */
gboolean hf_answer_src_caps_query (GstQuery *query, GstPad *pad, GstObject *owner,
    GstCaps *const *stored);

G_END_DECLS
