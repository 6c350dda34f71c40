#include "hierface/gst/concealed_frames.hpp"

namespace hf::gst {

namespace {

constexpr int kGreyLo = 126, kGreyHi = 130, kNeutralChroma = 128;

inline int component(const GstVideoFrame* f, int comp, int x, int y)
{
    const guint8* row = static_cast<const guint8*>(GST_VIDEO_FRAME_COMP_DATA(f, comp)) +
                        gsize(y) * GST_VIDEO_FRAME_COMP_STRIDE(f, comp);
    return row[gsize(x) * GST_VIDEO_FRAME_COMP_PSTRIDE(f, comp)];
}

}  // namespace

double concealedFraction(const GstVideoFrame* frame)
{
    const GstVideoFormatInfo* info = frame->info.finfo;
    const bool yuv = GST_VIDEO_FORMAT_INFO_IS_YUV(info), rgb = GST_VIDEO_FORMAT_INFO_IS_RGB(info);
    if ((!yuv && !rgb) || GST_VIDEO_FORMAT_INFO_N_COMPONENTS(info) < 3 || GST_VIDEO_FORMAT_INFO_BITS(info) != 8)
        return 0.0;
    // Chroma-grid positions: one sample per chroma pixel (every pixel for
    // 4:4:4 and RGB), luma at its top-left covering pixel.
    const int cw = GST_VIDEO_FRAME_COMP_WIDTH(frame, 1), ch = GST_VIDEO_FRAME_COMP_HEIGHT(frame, 1);
    const int sx = GST_VIDEO_FRAME_COMP_WIDTH(frame, 0) / (cw > 0 ? cw : 1);
    const int sy = GST_VIDEO_FRAME_COMP_HEIGHT(frame, 0) / (ch > 0 ? ch : 1);
    if (cw <= 0 || ch <= 0) return 0.0;
    long hits = 0;
    for (int y = 0; y < ch; ++y)
        for (int x = 0; x < cw; ++x) {
            const int a = component(frame, 0, x * sx, y * sy), b = component(frame, 1, x, y),
                      c = component(frame, 2, x, y);
            const bool grey = yuv ? (a >= kGreyLo && a <= kGreyHi && b == kNeutralChroma && c == kNeutralChroma)
                                  : (a == b && b == c && a >= kGreyLo && a <= kGreyHi);
            hits += grey;
        }
    return double(hits) / (double(cw) * ch);
}

}  // namespace hf::gst
