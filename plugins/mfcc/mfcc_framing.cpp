#include "gstmfcc-private.h"

GST_DEBUG_CATEGORY_EXTERN(mfcc_debug);
#define GST_CAT_DEFAULT mfcc_debug

void gst_mfcc_reset_run(MfccPrivate* p)
{
    gst_adapter_clear(p->adapter);
    if (p->stream) p->stream->reset();
    p->ready.clear();
    p->base = GST_CLOCK_TIME_NONE;
    p->samples = 0;
    p->windows = 0;
    p->discont = true;
}

static GstClockTime frame_time(const MfccPrivate* p, long index)
{
    return p->base + gst_util_uint64_scale(guint64(index) * p->stream->frameShift(), GST_SECOND, p->rate);
}

static GstFlowReturn push_frames(GstMfcc* self)
{
    MfccPrivate* p = self->priv;
    GstFlowReturn ret = GST_FLOW_OK;
    for (const auto& f : p->ready) {
        const gsize bytes = f.values.size() * sizeof(float);
        GstBuffer* buf = gst_buffer_new_allocate(nullptr, bytes, nullptr);
        gst_buffer_fill(buf, 0, f.values.data(), bytes);
        const GstClockTime start = frame_time(p, f.index);
        GST_BUFFER_PTS(buf) = start;
        GST_BUFFER_DURATION(buf) = frame_time(p, f.index + 1) - start;
        GST_BUFFER_OFFSET(buf) = guint64(f.index);
        GST_BUFFER_OFFSET_END(buf) = guint64(f.index + 1);
        if (!f.finite) GST_BUFFER_FLAG_SET(buf, GST_BUFFER_FLAG_GAP);
        if (p->discont) GST_BUFFER_FLAG_SET(buf, GST_BUFFER_FLAG_DISCONT);
        p->discont = false;
        ret = gst_pad_push(self->srcpad, buf);
        if (ret != GST_FLOW_OK) break;
    }
    p->ready.clear();
    return ret;
}

static void warn_non_finite(GstMfcc* self)
{
    if (self->priv->warnedNonFinite) return;
    self->priv->warnedNonFinite = true;
    GST_ELEMENT_WARNING(self, STREAM, FORMAT,
        ("The input audio contains NaN or infinite samples; the affected feature frames are flagged GAP."),
        ("first seen in window %ld of the run", self->priv->windows));
}

GstFlowReturn gst_mfcc_process(GstMfcc* self, bool end_of_run)
{
    MfccPrivate* p = self->priv;
    const gsize len = gsize(p->stream->frameLength()) * sizeof(float);
    const gsize hop = gsize(p->stream->frameShift()) * sizeof(float);
    try {
        while (gst_adapter_available(p->adapter) >= len) {
            const auto* window = static_cast<const float*>(gst_adapter_map(p->adapter, len));
            const bool finite = p->stream->push(window, p->ready);
            gst_adapter_unmap(p->adapter);
            gst_adapter_flush(p->adapter, hop);
            ++p->windows;
            if (!finite) warn_non_finite(self);
        }
        if (end_of_run) {
            const long total = long((p->samples + p->stream->frameShift() - 1) / p->stream->frameShift());
            std::vector<float> padded(size_t(p->stream->frameLength()));
            while (p->windows < total) {
                const gsize avail = gst_adapter_available(p->adapter);
                std::fill(padded.begin(), padded.end(), 0.0f);
                gst_adapter_copy(p->adapter, padded.data(), 0, std::min(avail, len));
                if (!p->stream->push(padded.data(), p->ready)) warn_non_finite(self);
                gst_adapter_flush(p->adapter, std::min(avail, hop));
                ++p->windows;
            }
            p->stream->finish(p->ready);
        }
    } catch (const std::exception& e) {
        GST_ELEMENT_ERROR(self, LIBRARY, FAILED, ("Feature computation failed: %s", e.what()), (nullptr));
        return GST_FLOW_ERROR;
    }
    return push_frames(self);
}

GstFlowReturn gst_mfcc_end_run(GstMfcc* self)
{
    GstFlowReturn ret = self->priv->stream ? gst_mfcc_process(self, true) : GST_FLOW_OK;
    gst_mfcc_reset_run(self->priv);
    return ret;
}

