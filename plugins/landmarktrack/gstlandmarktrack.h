#pragma once

#include <gst/video/gstvideofilter.h>

G_BEGIN_DECLS

#define GST_TYPE_LANDMARK_TRACK (gst_landmark_track_get_type())
G_DECLARE_FINAL_TYPE(GstLandmarkTrack, gst_landmark_track, GST, LANDMARK_TRACK, GstVideoFilter)

GST_ELEMENT_REGISTER_DECLARE(landmarktrack);

G_END_DECLS
