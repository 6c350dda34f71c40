// `hmcmsynth`: speech features in, the speech-driven nodes' appearance
// parameters out (hf::speech2face, decoded offline per utterance).
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_HMCM_SYNTH (gst_hmcm_synth_get_type())
G_DECLARE_FINAL_TYPE(GstHmcmSynth, gst_hmcm_synth, GST, HMCM_SYNTH, GstElement)

// The GTypes of the `method` (default | hmcm | sam | nn), `search`
// (default | thesis | viterbi) and `post-filter` (default | on | off)
// properties; `default` = what the model file stores.
#define GST_TYPE_HMCM_SYNTH_METHOD (gst_hmcm_synth_method_get_type())
GType gst_hmcm_synth_method_get_type(void);
#define GST_TYPE_HMCM_SYNTH_SEARCH (gst_hmcm_synth_search_get_type())
GType gst_hmcm_synth_search_get_type(void);
#define GST_TYPE_HMCM_SYNTH_POST_FILTER (gst_hmcm_synth_post_filter_get_type())
GType gst_hmcm_synth_post_filter_get_type(void);

GST_ELEMENT_REGISTER_DECLARE(hmcmsynth);

G_END_DECLS
