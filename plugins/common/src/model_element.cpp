#include "hierface/gst/model_element.hpp"

#include "hierface/core/error.hpp"
#include "hierface/gst/caps_query.h"
#include "hierface/io/model_file.hpp"

GST_DEBUG_CATEGORY_STATIC(model_cache_debug);
#define GST_CAT_DEFAULT model_cache_debug

namespace hf::gst {

namespace {

void replaceCaps(std::mutex& lock, GstCaps** slot, GstCaps* caps)
{
    std::lock_guard<std::mutex> g(lock);
    gst_caps_replace(slot, caps);
}

GstCaps* refCaps(std::mutex& lock, GstCaps* const* slot)
{
    std::lock_guard<std::mutex> g(lock);
    return *slot ? gst_caps_ref(*slot) : nullptr;
}

void initCategory()
{
    static gsize once = 0;
    if (g_once_init_enter(&once)) {
        GST_DEBUG_CATEGORY_INIT(model_cache_debug, "hfmodelcache", 0, "hierface models shared by elements");
        g_once_init_leave(&once, 1);
    }
}

// cache.get(path, load), logged on behalf of `element`.
template <class T, class Load>
std::shared_ptr<const T> shared(ModelCache<T>& cache, GstObject* element, const std::string& path, Load load)
{
    initCategory();
    const auto r = cache.get(path, load);
    GST_INFO_OBJECT(element, "%s model %s", r.loaded ? "loaded" : "shared", path.c_str());
    return r.model;
}

struct Speaker {
    hf::model::SpeakerModel model;
    std::string modelId;
};

struct Synth {
    std::shared_ptr<const hf::audio::SpeechModel> speech;
    hf::speech2face::SynthModel synth;
    std::string modelId;
};

}  // namespace

// ---- PadAnswers ------------------------------------------------------------

void PadAnswers::setSinkCaps(GstCaps* caps) { replaceCaps(lock_, &sink_, caps); }
void PadAnswers::setSrcCaps(GstCaps* caps) { replaceCaps(lock_, &src_, caps); }
GstCaps* PadAnswers::sinkCaps() const { return refCaps(lock_, &sink_); }
GstCaps* PadAnswers::srcCaps() const { return refCaps(lock_, &src_); }

void PadAnswers::setLatency(const Latency& latency)
{
    std::lock_guard<std::mutex> g(lock_);
    latency_ = latency;
    haveLatency_ = true;
}

bool PadAnswers::latency(Latency& out) const
{
    std::lock_guard<std::mutex> g(lock_);
    if (haveLatency_) out = latency_;
    return haveLatency_;
}

void PadAnswers::clear()
{
    std::lock_guard<std::mutex> g(lock_);
    gst_clear_caps(&sink_);
    gst_clear_caps(&src_);
    haveLatency_ = false;
    latency_ = Latency();
}

// ---- states and errors -----------------------------------------------------

GstStateChangeReturn changeModelState(GstElement* element, GstStateChange transition, GstElementClass* parentClass,
                                      const std::function<bool()>& load, const std::function<void()>& release)
{
    if (transition == GST_STATE_CHANGE_READY_TO_PAUSED && !load()) return GST_STATE_CHANGE_FAILURE;
    const GstStateChangeReturn ret = parentClass->change_state(element, transition);
    if (transition == GST_STATE_CHANGE_PAUSED_TO_READY) release();
    return ret;
}

void addFilterPads(GstElement* element, GstStaticPadTemplate* sinkTemplate, GstStaticPadTemplate* srcTemplate,
                   const FilterPadFunctions& f, bool acceptTemplate, GstPad** sink, GstPad** src)
{
    *sink = gst_pad_new_from_static_template(sinkTemplate, "sink");
    gst_pad_set_chain_function(*sink, f.chain);
    gst_pad_set_event_function(*sink, f.sinkEvent);
    gst_pad_set_query_function(*sink, f.sinkQuery);
    if (acceptTemplate) GST_PAD_SET_ACCEPT_TEMPLATE(*sink);
    gst_element_add_pad(element, *sink);
    *src = gst_pad_new_from_static_template(srcTemplate, "src");
    gst_pad_set_query_function(*src, f.srcQuery);
    gst_pad_use_fixed_caps(*src);
    gst_element_add_pad(element, *src);
}

bool loadOrPost(GstElement* element, const std::function<void()>& load, GstResourceError ioCode,
                GstResourceError otherCode, const std::string& detail)
{
    GstResourceError code;
    std::string text;
    try {
        load();
        return true;
    } catch (const hf::IoError& e) {
        code = ioCode;
        text = e.what();
    } catch (const std::exception& e) {
        code = otherCode;
        text = e.what();
    }
    gst_element_message_full(element, GST_MESSAGE_ERROR, GST_RESOURCE_ERROR, code, g_strdup(text.c_str()),
                             detail.empty() ? nullptr : g_strdup(detail.c_str()), __FILE__, GST_FUNCTION, __LINE__);
    return false;
}

// ---- queries ---------------------------------------------------------------

gboolean answerSinkCapsQuery(GstQuery* query, GstPad* pad, const PadAnswers& answers)
{
    GstCaps* caps = answers.sinkCaps();
    if (!caps) caps = gst_pad_get_pad_template_caps(pad);
    GstCaps* filter = nullptr;
    gst_query_parse_caps(query, &filter);
    if (filter && !gst_caps_can_intersect(filter, caps)) {
        GstCaps* templ = gst_pad_get_pad_template_caps(pad);
        if (gst_caps_can_intersect(filter, templ))
            GST_INFO_OBJECT(pad, "refusing %" GST_PTR_FORMAT ": with its model the element takes only %" GST_PTR_FORMAT,
                            filter, caps);
        gst_caps_unref(templ);
    }
    return hf_answer_caps_query(query, caps);
}

gboolean answerSrcCapsQuery(GstQuery* query, GstPad* pad, const PadAnswers& answers)
{
    GstCaps* caps = gst_pad_get_current_caps(pad);
    if (!caps) caps = answers.srcCaps();
    return hf_answer_caps_query(query, caps ? caps : gst_pad_get_pad_template_caps(pad));
}

gboolean answerLatencyQuery(GstQuery* query, GstPad* sinkpad, const Latency& ours)
{
    if (!gst_pad_peer_query(sinkpad, query)) return FALSE;
    gboolean live;
    GstClockTime min, max;
    gst_query_parse_latency(query, &live, &min, &max);
    min += ours.min;
    if (ours.unbounded)
        max = GST_CLOCK_TIME_NONE;
    else if (GST_CLOCK_TIME_IS_VALID(max))
        max += ours.max;
    gst_query_set_latency(query, live, min, max);
    return TRUE;
}

bool timeSegment(GstElement* element, GstEvent* event, const char* needs, GstSegment& segment)
{
    gst_event_copy_segment(event, &segment);
    if (segment.format == GST_FORMAT_TIME) return true;
    GST_ELEMENT_ERROR(element, STREAM, FORMAT, ("%s in a TIME segment, not %s.", needs,
                                                gst_format_get_name(segment.format)), (nullptr));
    return false;
}

gboolean answerFilterSinkQuery(GstPad* pad, GstObject* parent, GstQuery* query, const PadAnswers& answers)
{
    switch (GST_QUERY_TYPE(query)) {
    case GST_QUERY_CAPS: return answerSinkCapsQuery(query, pad, answers);
    case GST_QUERY_ALLOCATION: return FALSE;
    default: return gst_pad_query_default(pad, parent, query);
    }
}

gboolean answerFilterSrcQuery(GstPad* pad, GstObject* parent, GstQuery* query, const PadAnswers& answers,
                              GstPad* sinkpad, const Latency& before)
{
    switch (GST_QUERY_TYPE(query)) {
    case GST_QUERY_CAPS: return answerSrcCapsQuery(query, pad, answers);
    case GST_QUERY_LATENCY: {
        Latency ours = before;
        answers.latency(ours);
        return answerLatencyQuery(query, sinkpad, ours);
    }
    default: return gst_pad_query_default(pad, parent, query);
    }
}

// ---- shared models ---------------------------------------------------------

SpeakerModelFile sharedSpeakerModel(GstObject* element, const std::string& path)
{
    static ModelCache<Speaker> cache(1);
    const auto m = shared(cache, element, path, [](const std::string& p) {
        const hf::io::ModelReader reader(p);
        return std::make_shared<const Speaker>(Speaker{hf::model::SpeakerModel::load(reader), reader.modelId()});
    });
    return {std::shared_ptr<const hf::model::SpeakerModel>(m, &m->model), m->modelId};
}

hf::audio::SpeechModelFile sharedSpeechModel(GstObject* element, const std::string& path)
{
    static ModelCache<hf::audio::SpeechModelFile> cache(1);
    const auto m = shared(cache, element, path, [](const std::string& p) {
        return std::make_shared<const hf::audio::SpeechModelFile>(hf::audio::loadSpeechModel(p));
    });
    return *m;
}

SynthModelFile sharedSynthModel(GstObject* element, const std::string& path)
{
    static ModelCache<Synth> cache(1);
    // Both from one reader, so /speech and /synth are of the same file.
    const auto m = shared(cache, element, path, [](const std::string& p) {
        const hf::io::ModelReader reader(p);  // throws for a missing file with the library's sentence
        auto speech = std::make_shared<const hf::audio::SpeechModel>(hf::audio::SpeechModel::load(reader));
        hf::speech2face::SynthModel synth = hf::speech2face::SynthModel::load(reader, *speech);
        return std::make_shared<const Synth>(Synth{std::move(speech), std::move(synth), reader.modelId()});
    });
    return {m->speech, std::shared_ptr<const hf::speech2face::SynthModel>(m, &m->synth), m->modelId};
}

}  // namespace hf::gst
