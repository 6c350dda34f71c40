// `mfcc`: speech features (MFCC or speech-PCA) of mono F32 audio at 50 Hz.
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_MFCC (gst_mfcc_get_type())
G_DECLARE_FINAL_TYPE(GstMfcc, gst_mfcc, GST, MFCC, GstElement)

// The GType of the `cmn` property (none | utterance | running).
#define GST_TYPE_MFCC_CMN (gst_mfcc_cmn_get_type())
GType gst_mfcc_cmn_get_type(void);
// The GType of the `cvn` property (none | utterance | running | auto).
#define GST_TYPE_MFCC_CVN (gst_mfcc_cvn_get_type())
GType gst_mfcc_cvn_get_type(void);

GST_ELEMENT_REGISTER_DECLARE(mfcc);

G_END_DECLS
