// `hierface redub`'s pipeline: built from a launch description, the
// background fed through appsrc (held, looped or trimmed with its
// landmarks), run to EOS with a stall watchdog, output renamed into place.
#include "hierface/gst/redub_job.hpp"

#include "hierface/gst/hierface_elements.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/landmark_file.hpp"
#include "hierface/eval/face_fit.hpp"
#include "hierface/gst/landmarks_meta.h"
#include "hierface/gst/media_reader.hpp"
#include "hierface/render/compositor.hpp"
#include "hierface/render/footage_scale.hpp"
#include "hierface/render/reconstructor.hpp"
#include "hierface/track/footage_track.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include <gst/app/gstappsrc.h>
#include <gst/audio/audio.h>
#include <gst/gst.h>
#include <gst/video/video.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <limits>
#include <mutex>
#include <unistd.h>

namespace hf::gst {

namespace {

constexpr const char* kUnbounded = "queue max-size-buffers=0 max-size-bytes=0 max-size-time=0";
// No output frame for this long (wall) while the process all but idled
// (below kStallCpuSeconds of CPU in that time), or for this long of CPU
// time: the pipeline is stuck. A wall-clock rule alone fired on a loaded
// machine (a 2-core host at load 13 gave the job a sixth of a core: the
// first minute of a long re-dub's speech took longer than 120 s to decode).
constexpr double kStallSeconds = 120.0;
constexpr double kStallCpuSeconds = 5.0;
constexpr double kHoldMarginSeconds = 1.0;  // background frames beyond the speech's end (the face ends first)
constexpr int kAacRates[] = {8000, 11025, 12000, 16000, 22050, 24000, 32000, 44100, 48000};

std::string needElement(const std::string& out, std::initializer_list<const char*> names, const char* package)
{
    for (const char* n : names) {
        GstElementFactory* f = gst_element_factory_find(n);
        if (f) {
            gst_object_unref(f);
            return n;
        }
    }
    throw IoError(withPath(out, "cannot be written: the GStreamer element '" + std::string(*names.begin()) +
                                    "' is missing (install " + package + ")."));
}

}  // namespace

namespace {

// Background frames into the appsrc, on its need-data calls (its streaming
// thread): the clip's frames with their landmarks, then as --fit says.
class BackgroundFeeder {
public:
    // `weight` (per frame, as lm) is each frame's paste opacity, handed to
    // bgcompose (fade-by-confidence) as the landmarks' confidence.
    BackgroundFeeder(GstAppSrc* src, std::string path, const std::vector<Landmarks>& lm,
                     const std::vector<double>& weight, Fit fit, long limit, FrameRate fps, const GstVideoInfo& info)
        : src_(src), path_(std::move(path)), lm_(lm), weight_(weight), fit_(fit), limit_(limit), fps_(fps), info_(info),
          reader_(path_)
    {
        GstAppSrcCallbacks cb = {};
        cb.need_data = [](GstAppSrc*, guint, gpointer self) { static_cast<BackgroundFeeder*>(self)->feed(); };
        gst_app_src_set_callbacks(src_, &cb, this, nullptr);
    }
    std::string error() const
    {
        std::lock_guard<std::mutex> g(lock_);
        return error_;
    }
    std::vector<std::string> warnings() const { return reader_.warnings(); }

private:
    void feed()
    {
        if (done_) return;
        try {
            if (limit_ >= 0 && pushed_ >= limit_) return finish();
            if (!next()) return finish();
            push();
        } catch (const std::exception& e) {
            std::lock_guard<std::mutex> g(lock_);
            error_ = e.what();
            finish();
        }
    }
    // The frame to show next into frame_/frameLm_; false at the end.
    bool next()
    {
        double pts = 0;
        if (!ended_ && reader_.next(frame_, pts)) {
            frameLm_ = index_ < lm_.size() ? lm_[index_] : Landmarks::Constant(std::nan(""));
            frameWeight_ = index_ < weight_.size() ? weight_[index_] : 1.0;
            ++index_;
            return true;
        }
        if (index_ == 0) throw FormatError(withPath(path_, "has no video frames."));
        ended_ = true;
        if (fit_ == Fit::Trim) return false;
        if (fit_ == Fit::Loop) {
            reader_.open(path_);
            index_ = 0;
            ended_ = false;
            return next();
        }
        return true;  // hold: frame_ and frameLm_ still hold the last frame
    }
    void push()
    {
        GstBuffer* buf = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&info_), nullptr);
        GstVideoFrame vf;
        if (!gst_video_frame_map(&vf, &info_, buf, GST_MAP_WRITE)) {
            gst_buffer_unref(buf);
            throw DataError("Could not map a background buffer.");
        }
        auto* dst = static_cast<guint8*>(GST_VIDEO_FRAME_PLANE_DATA(&vf, 0));
        const int stride = GST_VIDEO_FRAME_PLANE_STRIDE(&vf, 0);
        for (int y = 0; y < frame_.rows; ++y) memcpy(dst + y * stride, frame_.ptr(y), size_t(frame_.cols) * 3);
        gst_video_frame_unmap(&vf);
        if (frameLm_.allFinite() && frameWeight_ > 0.0) {  // weight 0: faded out, passes through
            gfloat xy[2 * kNumLandmarks];
            for (int i = 0; i < kNumLandmarks; ++i) {
                xy[2 * i] = gfloat(frameLm_(i, 0));
                xy[2 * i + 1] = gfloat(frameLm_(i, 1));
            }
            hf_buffer_add_landmarks_meta(buf, xy, kNumLandmarks, gfloat(frameWeight_), "ibug68", "precomputed");
        }
        const GstClockTime t = gst_util_uint64_scale(guint64(pushed_), GST_SECOND * guint64(fps_.den), guint64(fps_.num));
        GST_BUFFER_PTS(buf) = t;
        GST_BUFFER_DURATION(buf) =
            gst_util_uint64_scale(guint64(pushed_ + 1), GST_SECOND * guint64(fps_.den), guint64(fps_.num)) - t;
        ++pushed_;
        if (gst_app_src_push_buffer(src_, buf) != GST_FLOW_OK) done_ = true;  // flushing or downstream ended
    }
    void finish()
    {
        if (done_) return;
        done_ = true;
        gst_app_src_end_of_stream(src_);
    }

    GstAppSrc* src_;
    std::string path_;
    const std::vector<Landmarks>& lm_;
    const std::vector<double>& weight_;
    Fit fit_;
    long limit_, pushed_ = 0;
    FrameRate fps_;
    GstVideoInfo info_;
    gst::VideoReader reader_;
    cv::Mat frame_;
    Landmarks frameLm_;
    double frameWeight_ = 1.0;
    size_t index_ = 0;
    bool ended_ = false, done_ = false;
    mutable std::mutex lock_;
    std::string error_;
};

// Drops the audio after `stop` (stream time), cutting the buffer across it
// at the sample.
GstPadProbeReturn trimAudio(GstPad* pad, GstPadProbeInfo* info, gpointer data)
{
    const auto stop = *static_cast<GstClockTime*>(data);
    GstBuffer* buf = GST_PAD_PROBE_INFO_BUFFER(info);
    if (!GST_BUFFER_PTS_IS_VALID(buf)) return GST_PAD_PROBE_OK;
    const GstClockTime pts = GST_BUFFER_PTS(buf);
    if (pts >= stop) return GST_PAD_PROBE_DROP;
    GstCaps* caps = gst_pad_get_current_caps(pad);
    GstAudioInfo ai;
    const bool ok = caps && gst_audio_info_from_caps(&ai, caps);
    if (caps) gst_caps_unref(caps);
    if (!ok || GST_AUDIO_INFO_BPF(&ai) <= 0) return GST_PAD_PROBE_OK;
    const gsize keep = gsize(gst_util_uint64_scale(stop - pts, guint64(GST_AUDIO_INFO_RATE(&ai)), GST_SECOND)) *
                       gsize(GST_AUDIO_INFO_BPF(&ai));
    if (keep >= gst_buffer_get_size(buf)) return GST_PAD_PROBE_OK;
    buf = gst_buffer_make_writable(buf);
    gst_buffer_resize(buf, 0, gssize(keep));
    GST_BUFFER_DURATION(buf) = stop - pts;
    GST_PAD_PROBE_INFO_DATA(info) = buf;
    return GST_PAD_PROBE_OK;
}

GstPadProbeReturn countFrame(GstPad*, GstPadProbeInfo*, gpointer data)
{
    ++*static_cast<std::atomic<long>*>(data);
    return GST_PAD_PROBE_OK;
}

std::string sentence(std::string s)
{
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    if (!s.empty() && s.back() != '.') s += '.';
    return s;
}

// The launch description; string properties are set afterwards by name.
std::string describe(const RedubModel& m, int aacRate, const std::string& aac, FrameRate fps, cv::Size size,
                     cv::Size even, const RedubOptions& o)
{
    const std::string rate = std::to_string(m.speech.mfccOptions().sampleRate);
    const std::string fpsText = std::to_string(fps.num) + "/" + std::to_string(fps.den);
    return "clipsrc name=speech speech.audio ! audioconvert ! audio/x-raw,format=F32LE,channels=1 ! tee name=t "
           "t. ! " + std::string(kUnbounded) + " ! audioresample ! audio/x-raw,rate=" + rate +
           " ! mfcc name=mfcc ! hmcmsynth name=synth ! hierrecon name=recon ! video/x-raw,framerate=" + fpsText +
           " ! c.face "
           "t. ! " + kUnbounded + " name=aacq ! audioconvert ! audioresample ! audio/x-raw,rate=" +
           std::to_string(aacRate) + " ! " + aac + " bitrate=128000 ! aacparse ! mux. "
           "appsrc name=bg format=time caps=\"video/x-raw,format=BGR,width=" + std::to_string(size.width) +
           ",height=" + std::to_string(size.height) + ",framerate=" + fpsText + ",pixel-aspect-ratio=1/1\" ! c.background "
           "bgcompose name=c face-eos=stop feather=" + std::to_string(o.feather) +
           " ! videoconvert ! videoscale ! video/x-raw,format=I420,width=" + std::to_string(even.width) +
           ",height=" + std::to_string(even.height) + " ! x264enc pass=quant quantizer=" + std::to_string(o.quality) +
           " speed-preset=faster ! h264parse ! mux. mp4mux name=mux ! filesink name=out";
}

// Sets the elements' properties from the model and the options.
void configure(GstElement* pipe, const RedubModel& m, bool mfccProperties, const RedubJob& job, const std::string& tmp,
               const RedubOptions& o, cv::Size faceSize)
{
    const auto get = [pipe](const char* name) { return gst_bin_get_by_name(GST_BIN(pipe), name); };
    GstElement* e = get("speech");
    g_object_set(e, "location", job.speech.c_str(), nullptr);
    gst_object_unref(e);
    e = get("mfcc");
    if (mfccProperties) {
        const audio::MfccOptions& f = m.speech.mfccOptions();
        g_object_set(e, "n-filters", f.numFilters, "n-ceps", f.numCeps, "low-freq", f.lowFreq, "high-freq", f.highFreq,
                     "pre-emphasis", f.preEmphasis, "deltas", gboolean(f.deltas), "delta-deltas", gboolean(f.deltaDeltas),
                     "cmn-window", m.speech.cmnWindowFrames(), nullptr);
        gst_util_set_object_arg(G_OBJECT(e), "cmn", audio::cmnModeName(m.speech.cmnMode()));
        gst_util_set_object_arg(G_OBJECT(e), "cvn", audio::cvnModeName(m.speech.cvnMode()));
    } else {
        g_object_set(e, "model", m.path.c_str(), nullptr);  // kind speech-pca with every MFCC setting of the model
    }
    gst_object_unref(e);
    e = get("synth");
    g_object_set(e, "model", m.path.c_str(), "join-weight", o.joinWeight, "beam", o.beam, "max-segment", o.maxSegment,
                 nullptr);
    gst_util_set_object_arg(G_OBJECT(e), "method", o.method.c_str());
    gst_util_set_object_arg(G_OBJECT(e), "search", o.search.c_str());
    gst_util_set_object_arg(G_OBJECT(e), "post-filter", o.postFilter.c_str());
    gst_object_unref(e);
    e = get("recon");
    g_object_set(e, "model", m.path.c_str(), "blink", gboolean(o.blink), "width", faceSize.width, "height",
                 faceSize.height, nullptr);
    if (!o.keyframes.empty()) g_object_set(e, "keyframes", o.keyframes.c_str(), nullptr);
    gst_object_unref(e);
    e = get("c");
    g_object_set(e, "region", o.wholeFace ? "" : m.mouthRegion.c_str(), "scale-fit", gboolean(o.scaleFit),
                 "colour-match", gboolean(o.colourMatch), "fade-by-confidence", TRUE, nullptr);
    gst_object_unref(e);
    e = get("out");
    g_object_set(e, "location", tmp.c_str(), nullptr);
    gst_object_unref(e);
}

// The temporary output beside `out`, removed unless released.
struct TempFile {
    std::string path;
    explicit TempFile(const std::string& out)
    {
        const std::filesystem::path p(out);
        path = (p.parent_path() / ("." + p.filename().string() + "." + std::to_string(getpid()) + ".part")).string();
    }
    ~TempFile()
    {
        std::error_code ec;
        if (!path.empty()) std::filesystem::remove(path, ec);
    }
};

// The size hierrecon draws the face at: footage at another size than the
// model's gets the face drawn once at the size it is pasted at (as
// `hierface resynth` does per frame) instead of drawn at the training size
// and resampled by the paste (blurred when enlarging, aliased when reducing).
cv::Size faceDrawSize(const RedubModel& m, const std::vector<Landmarks>& background, bool scaleFit, double* scale)
{
    *scale = 1.0;
    if (!scaleFit) return {};
    render::CompositorOptions co;
    co.scaleFit = true;
    return render::streamFaceSize(render::meanFaceShape(*m.appearance), render::baseCanvasSize(*m.appearance),
                                  background, co, scale);
}

}  // namespace

RedubResult redub(const RedubModel& m, const RedubJob& job, const RedubSources& sources, const RedubOptions& o)
{
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t cpu0 = std::clock();  // process CPU time: all pipeline threads
    RedubResult result;
    requireHierfaceElements();
    const std::filesystem::path outDir = std::filesystem::path(job.out).parent_path();
    if (!outDir.empty() && !std::filesystem::is_directory(outDir))
        throw IoError(withPath(job.out, "cannot be written: its folder does not exist."));

    result.speechSeconds = sources.speechSeconds(job);
    const gst::ClipInfo speechInfo = gst::probeClip(job.speech);
    const gst::ClipInfo bg = gst::probeClip(job.background);
    if (!bg.hasVideo) throw FormatError(withPath(job.background, "has no video stream to re-dub."));
    const FrameRate fps = frameRateOf(bg.fps);
    BackgroundTrack background = sources.backgroundLandmarks(job);
    result.face = background.face;
    std::vector<Landmarks>& lm = background.landmarks;
    // The long-footage decisions (lib/track footage_track.hpp), applied:
    // short gaps bridged, poses the model was not built on faded out.
    result.bridged = track::bridgeGaps(lm, o.gaps).frames;
    const track::HeadPose reference = track::headPose(render::meanFaceShape(*m.appearance));
    const std::vector<double> weight = track::fadeWeights(track::inModelRange(lm, reference, o.turns), o.turns.fadeFrames);
    for (size_t k = 0; k < lm.size(); ++k) {
        if (!lm[k].allFinite()) continue;
        result.turnedAway += weight[k] == 0.0;
        result.fading += weight[k] > 0.0 && weight[k] < 1.0;
    }
    if (std::none_of(lm.begin(), lm.end(), [](const Landmarks& l) { return l.allFinite(); })) {
        result.residualRatio = std::numeric_limits<double>::quiet_NaN();
        result.warnings.push_back(job.background + ": no face found in the background: the footage passes through "
                                  "unchanged.");
    } else {
        const double ratio = result.residualRatio = backgroundResidualRatio(m, job.background, lm);
        if (std::isfinite(ratio) ? ratio > eval::kBadFitRatio : !std::isnan(ratio)) {
            char buf[64];
            std::snprintf(buf, sizeof buf, "%.1f", ratio);
            result.warnings.push_back(job.background + ": the face fits the model badly (" + m.synth.nodes.front() +
                                      " residual " + buf + " times the model's training residual): expect seams.");
        }
    }

    const std::string aac = needElement(job.out, {"avenc_aac", "voaacenc"}, "gstreamer1.0-libav");
    needElement(job.out, {"x264enc"}, "gstreamer1.0-plugins-ugly");
    needElement(job.out, {"mp4mux"}, "gstreamer1.0-plugins-good");
    const int nativeRate = speechInfo.sampleRate > 0 ? speechInfo.sampleRate : 48000;
    const int aacRate = std::find(std::begin(kAacRates), std::end(kAacRates), nativeRate) != std::end(kAacRates)
                            ? nativeRate
                            : 48000;
    const audio::MfccOptions defaults;
    const audio::MfccOptions& f = m.speech.mfccOptions();
    const bool mfccProperties = f.frameLengthMs == defaults.frameLengthMs && f.frameShiftMs == defaults.frameShiftMs &&
                                f.energyFloor == defaults.energyFloor;
    const cv::Size size(bg.width, bg.height), even((bg.width + 1) / 2 * 2, (bg.height + 1) / 2 * 2);

    GError* err = nullptr;
    GstElement* pipe = gst_parse_launch(describe(m, aacRate, aac, fps, size, even, o).c_str(), &err);
    if (err) {
        const std::string msg = err->message;
        g_error_free(err);
        if (pipe) gst_object_unref(pipe);
        throw IoError(withPath(job.out, "the re-dub pipeline could not be built: " + sentence(msg)));
    }
    TempFile tmp(job.out);
    configure(pipe, m, mfccProperties, job, tmp.path, o, faceDrawSize(m, lm, o.scaleFit, &result.faceScale));

    // Frames: the face ends the output (face-eos=stop) for hold and loop; a
    // limit guards against a face that never ends.
    const long bgFrames = long(lm.size());
    const long speechFrames = long(std::ceil(result.speechSeconds * fps.value()));
    const long limit = o.fit == Fit::Trim ? -1 : speechFrames + long(std::ceil(kHoldMarginSeconds * fps.value()));
    GstVideoInfo info;
    gst_video_info_set_format(&info, GST_VIDEO_FORMAT_BGR, guint(bg.width), guint(bg.height));
    GstElement* src = gst_bin_get_by_name(GST_BIN(pipe), "bg");
    BackgroundFeeder feeder(GST_APP_SRC(src), job.background, lm, weight, o.fit, limit, fps, info);
    gst_object_unref(src);

    GstClockTime audioStop = GST_CLOCK_TIME_NONE;
    if (o.fit == Fit::Trim && bgFrames > 0 && bgFrames < speechFrames) {
        audioStop = gst_util_uint64_scale(guint64(bgFrames), GST_SECOND * guint64(fps.den), guint64(fps.num));
        GstElement* q = gst_bin_get_by_name(GST_BIN(pipe), "aacq");
        GstPad* pad = gst_element_get_static_pad(q, "src");
        gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, trimAudio, &audioStop, nullptr);
        gst_object_unref(pad);
        gst_object_unref(q);
    }
    std::atomic<long> frames{0};
    GstElement* comp = gst_bin_get_by_name(GST_BIN(pipe), "c");
    {
        GstPad* pad = gst_element_get_static_pad(comp, "src");
        gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, countFrame, &frames, nullptr);
        gst_object_unref(pad);
    }

    std::string failure;
    GstBus* bus = gst_element_get_bus(pipe);
    if (gst_element_set_state(pipe, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
        // The element that refused says why on the bus.
        GstMessage* msg = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
        failure = "the pipeline did not start";
        if (msg) {
            GError* e = nullptr;
            gst_message_parse_error(msg, &e, nullptr);
            failure = e->message;
            g_error_free(e);
            gst_message_unref(msg);
        }
    }
    long lastFrames = -1;
    auto lastProgress = std::chrono::steady_clock::now();
    std::clock_t cpuAtProgress = std::clock();
    while (failure.empty()) {
        GstMessage* msg = gst_bus_timed_pop_filtered(
            bus, GST_SECOND / 2, GstMessageType(GST_MESSAGE_ERROR | GST_MESSAGE_EOS | GST_MESSAGE_WARNING));
        if (!msg) {
            const auto now = std::chrono::steady_clock::now();
            const double cpuSince = double(std::clock() - cpuAtProgress) / CLOCKS_PER_SEC;
            if (frames != lastFrames) {
                lastFrames = frames;
                lastProgress = now;
                cpuAtProgress = std::clock();
            } else if ((std::chrono::duration<double>(now - lastProgress).count() > kStallSeconds &&
                        cpuSince < kStallCpuSeconds) ||
                       cpuSince > kStallSeconds) {
                failure = "the pipeline stalled (no frame for " + std::to_string(int(kStallSeconds)) + " s)";
            }
            continue;
        }
        const GstMessageType type = GST_MESSAGE_TYPE(msg);
        if (type == GST_MESSAGE_EOS) {
            gst_message_unref(msg);
            break;
        }
        GError* e = nullptr;
        gchar* dbg = nullptr;
        if (type == GST_MESSAGE_ERROR) gst_message_parse_error(msg, &e, &dbg);
        else gst_message_parse_warning(msg, &e, &dbg);
        const std::string text = sentence(e->message);
        if (type == GST_MESSAGE_ERROR) failure = text;
        else result.warnings.push_back(std::string(GST_OBJECT_NAME(GST_MESSAGE_SRC(msg))) + ": " + text);
        g_error_free(e);
        g_free(dbg);
        gst_message_unref(msg);
    }
    if (failure.empty()) failure = feeder.error();
    guint64 passed = 0;
    g_object_get(comp, "passed-through", &passed, nullptr);
    gst_object_unref(comp);
    gst_element_set_state(pipe, GST_STATE_NULL);
    gst_object_unref(bus);
    gst_object_unref(pipe);
    for (const auto& w : feeder.warnings()) result.warnings.push_back(job.background + ": " + w);
    if (!failure.empty())
        throw DataError(job.speech + " onto " + job.background + ": " + sentence(failure));

    std::error_code ec;
    std::filesystem::rename(tmp.path, job.out, ec);
    if (ec) throw IoError(withPath(job.out, "cannot be written: " + ec.message() + "."));
    tmp.path.clear();
    result.frames = frames;
    result.passedThrough = long(passed);
    result.outSeconds = double(result.frames) / fps.value();
    result.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    result.cpuSeconds = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
    return result;
}

}  // namespace hf::gst
