#pragma once

#include <gst/video/gstvideoaggregator.h>

G_BEGIN_DECLS

#define GST_TYPE_BG_COMPOSE (gst_bg_compose_get_type())
G_DECLARE_FINAL_TYPE(GstBgCompose, gst_bg_compose, GST, BG_COMPOSE, GstVideoAggregator)

GST_ELEMENT_REGISTER_DECLARE(bgcompose);

G_END_DECLS
