// `hierface render --model M --keyframes FILE -o out.mp4`: a keyframed
// expression video (thesis §10). The keyframe player's 50 Hz parameter
// frames are sampled at the output frame times (linear in between), every
// frame is reconstructed (lib/render Reconstructor) and either laid over a
// neutral grey or, with --background CLIP, put into the clip's frames with
// the Compositor (its landmarks from the cache), with the clip's audio.
#include "commands.hpp"
#include "common_options.hpp"
#include "model_input.hpp"
#include "video_output.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/render/compositor.hpp"
#include "hierface/render/reconstructor.hpp"
#include "hierface/animation/keyframe_player.hpp"
#include "hierface/animation/keyframes.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace hf::cli {

namespace {

constexpr int kNeutralGrey = 128;

// RGBA face (reconstructor canvas) over a grey BGR frame of `size`, scaled
// to fit and centred; the alpha edge is the mesh's own anti-aliasing.
void overNeutral(const cv::Mat& rgba, cv::Size size, cv::Mat& scaled, cv::Mat& out)
{
    const double s = std::min(static_cast<double>(size.width) / rgba.cols, static_cast<double>(size.height) / rgba.rows);
    const cv::Size fit(std::max(1, static_cast<int>(std::lround(rgba.cols * s))),
                       std::max(1, static_cast<int>(std::lround(rgba.rows * s))));
    if (fit == rgba.size()) scaled = rgba;
    else cv::resize(rgba, scaled, fit, 0, 0, s > 1 ? cv::INTER_CUBIC : cv::INTER_AREA);
    out.create(size, CV_8UC3);
    out.setTo(cv::Scalar::all(kNeutralGrey));
    const int x0 = (size.width - fit.width) / 2, y0 = (size.height - fit.height) / 2;
    for (int y = 0; y < fit.height; ++y) {
        const cv::Vec4b* src = scaled.ptr<cv::Vec4b>(y);
        cv::Vec3b* dst = out.ptr<cv::Vec3b>(y + y0) + x0;
        for (int x = 0; x < fit.width; ++x) {
            const int a = src[x][3];
            for (int c = 0; c < 3; ++c) {  // RGBA source, BGR destination
                const int v = src[x][2 - c];
                dst[x][c] = static_cast<uchar>((v * a + dst[x][c] * (255 - a) + 127) / 255);
            }
        }
    }
}

struct RenderOptions {
    std::string model, keyframes, out, size, background;
    bool blink = false, noParent = false, unsharp = false;
    int seed = 0, fps = 25, quality = kDefaultVideoQuantizer, feather = render::CompositorOptions{}.feather;
    std::optional<double> duration;
    LandmarkInput landmarks;
};

void declare(CLI::App& app, RenderOptions& o)
{
    option(app, "--model", o.model, "MODEL", "speaker model with an appearance part (hierface build)")->required();
    option(app, "--keyframes", o.keyframes, "FILE", "keyframe file (docs/file-formats.md, 'Keyframe files')");
    flag(app, "--blink", o.blink, "blink automatically (eye_l and eye_r), on top of the keyframes");
    option(app, "--seed", o.seed, "N", "seed of the automatic blink schedule")->check(atLeast(0));
    option(app, "--duration", o.duration, "S", "seconds to render (default: the last key + 1 s, or the background clip's length)")
        ->check(CLI::Validator(
            [](std::string& v) {
                const double s = std::strtod(v.c_str(), nullptr);
                return s > 0 && std::isfinite(s) ? "" : "must be a positive number of seconds";
            }, ""));
    option(app, "--fps", o.fps, "N", "output frame rate (the background clip's rate with --background)")->check(between(1, 120));
    option(app, "--size", o.size, "WxH", "output size (even sides); default the reconstructor's canvas, rounded up to even");
    option(app, "--background", o.background, "CLIP", "composite onto this clip's frames (and take its audio)");
    addLandmarkInput(app, o.landmarks, "DIR",
                     "--background's landmarks from DIR/<id>.landmarks (default: the track cache, else dlib)",
                     "dlib 68-point shape predictor for a background without landmarks");
    addQuality(app, o.quality);
    addFeather(app, o.feather, "--background: blend width at the face border, pixels");
    flag(app, "--no-parent", o.noParent, "skip the parent approximation (docs/method.md §11)");
    flag(app, "--unsharp", o.unsharp, "apply the unsharp mask of thesis eq 9.7");
    addOut(app, o.out, "FILE", "MP4 to write (atomically)")->required();
}

}  // namespace

int runRender(int argc, char** argv)
{
    RenderOptions o;
    Parser p("render", "--model MODEL [--keyframes FILE] [--blink] -o OUT.mp4 [--duration S] [--fps N] "
             "[--size WxH | --background CLIP]",
             "Renders a keyframed expression video: the keyframe file's keys and presets (and --blink's\n"
             "automatic blinking) are played at 50 Hz, sampled at the output frame times with linear\n"
             "interpolation, reconstructed from the model and laid over neutral grey at the canvas size\n"
             "(or --size, scaled to fit). With --background CLIP the face is put into the clip's frames\n"
             "instead (fitted to its landmarks, background warped, feathered) and the clip's audio is muxed.\n"
             "The MP4 is H.264 at constant quantiser --quality (default 18, at least as good as x264 crf 18)\n"
             "with AAC audio.");
    if (!p.parse(argc, argv, o)) return 0;
    if (o.keyframes.empty() && !o.blink) throw UsageError("give --keyframes FILE, --blink or both");
    if (!o.size.empty() && !o.background.empty())
        throw UsageError("--size does not apply with --background (the clip's size is used)");
    const int quality = o.quality, feather = o.feather, seed = o.seed, fpsOption = o.fps;
    double duration = o.duration.value_or(-1.0);
    FrameRate rateOut{fpsOption, 1};
    const std::string& out = o.out;

    const auto t0 = std::chrono::steady_clock::now();
    const auto model = loadAppearanceModel(o.model);
    render::ReconstructOptions ro;
    ro.parentApproximation = !o.noParent;
    ro.unsharp = o.unsharp;
    render::Reconstructor recon(model, ro);

    const std::vector<animation::KeyframeTarget> targets = animation::targetsFromModel(*model);
    animation::Keyframes kf = animation::openKeyframes(o.keyframes, targets, {}, o.blink, o.blink ? seed : -1, "--blink");
    for (const auto& w : kf.warnings()) std::fprintf(stderr, "warning: %s\n", w.c_str());

    // Background clip: its frames, landmarks, rate and audio.
    std::unique_ptr<gst::VideoReader> bgReader;
    std::vector<Landmarks> bgLandmarks;
    std::vector<float> audio;
    int sampleRate = 0;
    cv::Size size;
    if (!o.background.empty()) {
        const std::vector<ClipEntry> clips = resolveClips({o.background});
        const ClipEntry& clip = clips.front();
        const gst::ClipInfo info = gst::probeClip(clip.videoPath);
        if (!info.hasVideo) throw FormatError(withPath(clip.videoPath, "has no video stream to composite onto."));
        if (info.fps > 0) {
            rateOut = frameRateOf(info.fps);
            if (p.app.count("--fps") > 0 && std::lround(info.fps) != fpsOption)
                throw UsageError("--fps " + std::to_string(fpsOption) + " differs from the background clip's rate");
        }
        bgLandmarks = clipLandmarks(clip, o.landmarks.landmarks, o.landmarks.predictor);
        bgReader = std::make_unique<gst::VideoReader>(clip.videoPath);
        size = cv::Size(info.width, info.height);
        if (info.hasAudio) {
            sampleRate = info.sampleRate;
            audio = gst::readAudio(clip.videoPath, sampleRate);
        }
        if (duration < 0 && kf.lastKeyTime() <= 0) {
            // The landmark file lists every frame; a container's own count can
            // be far off (GRID's program streams announce 40 of 75).
            const long n = !bgLandmarks.empty() ? static_cast<long>(bgLandmarks.size()) : bgReader->frameCount();
            duration = static_cast<double>(n) / rateOut.value();
        }
    } else {
        size = !o.size.empty() ? parseFrameSize(o.size, "size")
                             : cv::Size(recon.canvasSize().width + recon.canvasSize().width % 2,
                                        recon.canvasSize().height + recon.canvasSize().height % 2);
    }

    animation::KeyframePlayerOptions po;
    po.duration = duration;
    animation::KeyframePlayer player(std::move(kf), po);
    if (player.frameCount() < 0)
        throw UsageError("nothing is keyed but blinking never ends: give --duration S");
    const double seconds = player.durationSeconds();
    const double fps = rateOut.value();
    const long frames = static_cast<long>(std::ceil(seconds * fps - 1e-9));
    if (frames < 1) throw UsageError("the animation is shorter than one output frame; give --duration S");

    Mp4Output writer(out, size, rateOut, quality, std::move(audio), sampleRate);

    std::vector<Eigen::VectorXd> params(model->nodes.size());
    const std::vector<int>& outTargets = player.outputTargets();
    const std::vector<int> dims = player.outputDims();
    std::vector<float> a(static_cast<size_t>(player.dims())), b(a.size());
    render::FaceRender face;
    render::CompositorOptions co;
    co.feather = feather;
    render::Compositor compositor(co);
    cv::Mat bg, frame, scaled;
    double pts = 0;
    long noFace = 0;
    const double rate = static_cast<double>(po.rateNum) / po.rateDen;
    ProgressBar bar("render", frames, "frames");
    for (long i = 0; i < frames; ++i) {
        // Player frame k covers [k/rate, (k+1)/rate): interpolate between
        // the frames either side of this output frame's time.
        const double k = static_cast<double>(i) / fps * rate;
        const std::int64_t k0 = std::min<std::int64_t>(static_cast<std::int64_t>(std::floor(k)), player.frameCount() - 1);
        const std::int64_t k1 = std::min<std::int64_t>(k0 + 1, player.frameCount() - 1);
        const float w = static_cast<float>(std::clamp(k - static_cast<double>(k0), 0.0, 1.0));
        player.frame(k0, a.data());
        player.frame(k1, b.data());
        int offset = 0;
        for (size_t t = 0; t < outTargets.size(); ++t) {
            Eigen::VectorXd& c = params[static_cast<size_t>(outTargets[t])];
            c.resize(dims[t]);
            for (int j = 0; j < dims[t]; ++j) {
                const size_t idx = static_cast<size_t>(offset + j);
                c(j) = (1.0f - w) * a[idx] + w * b[idx];
            }
            offset += dims[t];
        }
        if (bgReader) {
            // A background shorter than the animation holds its last frame.
            if (!bgReader->next(bg, pts) && bg.empty())
                throw FormatError(withPath(o.background, "has no frames to composite onto."));
            const long f = std::min<long>(bgReader->framesRead() - 1, static_cast<long>(bgLandmarks.size()) - 1);
            if (f >= 0 && bgLandmarks[static_cast<size_t>(f)].allFinite() && !bgReader->lastFrameCorrupted()) {
                // Drawn at the footage's size, so the paste is about 1:1.
                const Landmarks& at = bgLandmarks[static_cast<size_t>(f)];
                recon.setRenderScale(render::pasteScale(recon.meanFaceShape(), at, co));
                recon.render(params, face);
                compositor.compose(bg, at, face.rgba, face.shape, frame);
                writer.write(frame);
            } else {
                ++noFace;
                writer.write(bg);
            }
        } else {
            recon.render(params, face);
            overNeutral(face.rgba, size, scaled, frame);
            writer.write(frame);
        }
        if ((i + 1) % 25 == 0 || i + 1 == frames) bar.update(i + 1);
    }
    writer.finish();
    bar.finish();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("render: %ld frames (%.2f s at %.3g fps, %dx%d), %zu nodes animated", frames, frames / fps,
                fps, size.width, size.height, outTargets.size());
    if (bgReader)
        std::printf(", background %s (%ld frames without a face copied, %lld warps skipped as folding)",
                    o.background.c_str(), noFace, static_cast<long long>(compositor.foldedFrames()));
    std::printf("; %.1f s (%.1f ms/frame) -> %s\n", wall, 1e3 * wall / frames, out.c_str());
    return 0;
}

}  // namespace hf::cli
