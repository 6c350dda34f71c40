/* The hierface landmarks meta: the 68 iBUG points of the face in a video
 * buffer, with the frame's tracking confidence, point scheme and method.
 *
 * Points are in pixels of the buffer they are attached to. The meta is
 * tagged "video" and "size": videoconvert copies it, videoscale (and any
 * element that sends the "gst-video-scale" transform) scales the points
 * into the output frame; other copies keep the points as they are. This is
 * why landmarks travel in a meta of our own and not as parameters of the
 * GstVideoRegionOfInterestMeta, whose transform drops its parameters
 * (docs/platform.md); the ROI "face" box is attached beside it for other
 * elements.
 *
 * Usage (C or C++):
 *   HfLandmarksMeta *m = hf_buffer_get_landmarks_meta (buf);
 *   if (m) use m->points[2 * i], m->points[2 * i + 1] for i < m->n_points;
 */
#pragma once

#include <gst/gst.h>
#include <gst/video/video.h>

G_BEGIN_DECLS

#define HF_LANDMARKS_META_MAX_POINTS 68

typedef struct {
  GstMeta meta;
  guint n_points;                                  /* 68 for scheme "ibug68" */
  gfloat points[2 * HF_LANDMARKS_META_MAX_POINTS]; /* x0, y0, x1, y1, ... pixels */
  gfloat confidence;                               /* 0 .. 1 */
  GQuark scheme;                                   /* "ibug68" */
  GQuark method;                                   /* "dlib", "dsm", "hybrid", "manual", "truth", ... */
} HfLandmarksMeta;

GType hf_landmarks_meta_api_get_type (void);
#define HF_LANDMARKS_META_API_TYPE (hf_landmarks_meta_api_get_type ())

const GstMetaInfo *hf_landmarks_meta_get_info (void);
#define HF_LANDMARKS_META_INFO (hf_landmarks_meta_get_info ())

/* Adds (or replaces) the landmarks of @buffer, which must be writable.
 * @xy holds 2 * @n_points floats (n_points <= 68). Returns the meta. */
HfLandmarksMeta *hf_buffer_add_landmarks_meta (GstBuffer *buffer, const gfloat *xy, guint n_points,
                                               gfloat confidence, const gchar *scheme, const gchar *method);

/* The landmarks of @buffer, or NULL. */
HfLandmarksMeta *hf_buffer_get_landmarks_meta (GstBuffer *buffer);

G_END_DECLS
