/* Answering CAPS queries in elements with hand-written pad functions
 * (model_element.hpp builds the sink and src answers on it). */
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

/* Sets the result of the CAPS @query to @caps (consumed) intersected with
 * the query's filter, if any, keeping the filter's order. Returns TRUE. */
gboolean hf_answer_caps_query (GstQuery *query, GstCaps *caps);

G_END_DECLS
