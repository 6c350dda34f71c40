// `hierrecon`: appearance parameters (application/x-hierface-params) in,
// the reconstructed RGBA face with its 68-point landmarks meta out, at the
// negotiated video rate.
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_HIER_RECON (gst_hier_recon_get_type())
G_DECLARE_FINAL_TYPE(GstHierRecon, gst_hier_recon, GST, HIER_RECON, GstElement)

GST_ELEMENT_REGISTER_DECLARE(hierrecon);

G_END_DECLS
