// Registration and transforms of HfLandmarksMeta (landmarks_meta.h).
#include "hierface/gst/landmarks_meta.h"

#include <algorithm>
#include <cstring>
#include <iterator>

namespace {

gboolean landmarks_meta_init(GstMeta* meta, gpointer, GstBuffer*)
{
    auto* m = reinterpret_cast<HfLandmarksMeta*>(meta);
    m->n_points = 0;
    std::fill(std::begin(m->points), std::end(m->points), 0.0f);
    m->confidence = 0.0f;
    m->scheme = 0;
    m->method = 0;
    return TRUE;
}

void copyFields(HfLandmarksMeta* dst, const HfLandmarksMeta* src)
{
    dst->n_points = src->n_points;
    std::memcpy(dst->points, src->points, sizeof(dst->points));
    dst->confidence = src->confidence;
    dst->scheme = src->scheme;
    dst->method = src->method;
}

HfLandmarksMeta* addTo(GstBuffer* buffer)
{
    return reinterpret_cast<HfLandmarksMeta*>(gst_buffer_add_meta(buffer, HF_LANDMARKS_META_INFO, nullptr));
}

gboolean landmarks_meta_transform(GstBuffer* dest, GstMeta* meta, GstBuffer*, GQuark type, gpointer data)
{
    const auto* src = reinterpret_cast<const HfLandmarksMeta*>(meta);
    if (GST_META_TRANSFORM_IS_COPY(type)) {
        // A region copy keeps only the points of whole-buffer copies; a
        // partial copy of a frame is not a frame.
        const auto* copy = static_cast<const GstMetaTransformCopy*>(data);
        if (copy->region) return FALSE;
        copyFields(addTo(dest), src);
        return TRUE;
    }
    if (type == gst_video_meta_transform_scale_get_quark()) {
        const auto* t = static_cast<const GstVideoMetaTransform*>(data);
        const int inW = GST_VIDEO_INFO_WIDTH(t->in_info), inH = GST_VIDEO_INFO_HEIGHT(t->in_info);
        const int outW = GST_VIDEO_INFO_WIDTH(t->out_info), outH = GST_VIDEO_INFO_HEIGHT(t->out_info);
        if (inW <= 0 || inH <= 0) return FALSE;
        // Points are pixel-centre coordinates: pixel i spans [i, i+1) in both
        // frames, so the scale maps edges to edges.
        const float sx = static_cast<float>(outW) / inW, sy = static_cast<float>(outH) / inH;
        HfLandmarksMeta* out = addTo(dest);
        copyFields(out, src);
        for (guint i = 0; i < out->n_points; ++i) {
            out->points[2 * i] = (src->points[2 * i] + 0.5f) * sx - 0.5f;
            out->points[2 * i + 1] = (src->points[2 * i + 1] + 0.5f) * sy - 0.5f;
        }
        return TRUE;
    }
    return FALSE;  // other transforms (e.g. rotations) would leave the points wrong
}

}  // namespace

GType hf_landmarks_meta_api_get_type(void)
{
    static GType type = 0;
    static const gchar* tags[] = {GST_META_TAG_VIDEO_STR, GST_META_TAG_VIDEO_SIZE_STR, nullptr};
    if (g_once_init_enter(&type)) {
        // The glue is a static library linked into both the plugin and the
        // CLI/tests: whichever copy registers first wins, the other reuses it.
        GType t = g_type_from_name("HfLandmarksMetaAPI");
        if (!t) t = gst_meta_api_type_register("HfLandmarksMetaAPI", tags);
        g_once_init_leave(&type, t);
    }
    return type;
}

const GstMetaInfo* hf_landmarks_meta_get_info(void)
{
    static const GstMetaInfo* info = nullptr;
    if (g_once_init_enter(&info)) {
        const GstMetaInfo* i = gst_meta_get_info("HfLandmarksMeta");
        if (!i)
            i = gst_meta_register(HF_LANDMARKS_META_API_TYPE, "HfLandmarksMeta", sizeof(HfLandmarksMeta),
                                  landmarks_meta_init, nullptr, landmarks_meta_transform);
        g_once_init_leave(&info, i);
    }
    return info;
}

HfLandmarksMeta* hf_buffer_add_landmarks_meta(GstBuffer* buffer, const gfloat* xy, guint n_points, gfloat confidence,
                                              const gchar* scheme, const gchar* method)
{
    g_return_val_if_fail(GST_IS_BUFFER(buffer), nullptr);
    g_return_val_if_fail(gst_buffer_is_writable(buffer), nullptr);
    g_return_val_if_fail(n_points <= HF_LANDMARKS_META_MAX_POINTS, nullptr);
    g_return_val_if_fail(xy != nullptr || n_points == 0, nullptr);
    HfLandmarksMeta* m = hf_buffer_get_landmarks_meta(buffer);
    if (!m) m = addTo(buffer);
    m->n_points = n_points;
    std::fill(std::begin(m->points), std::end(m->points), 0.0f);
    if (n_points) std::memcpy(m->points, xy, 2 * n_points * sizeof(gfloat));
    m->confidence = confidence;
    m->scheme = g_quark_from_string(scheme ? scheme : "ibug68");
    m->method = g_quark_from_string(method ? method : "none");
    return m;
}

HfLandmarksMeta* hf_buffer_get_landmarks_meta(GstBuffer* buffer)
{
    return reinterpret_cast<HfLandmarksMeta*>(gst_buffer_get_meta(buffer, HF_LANDMARKS_META_API_TYPE));
}
