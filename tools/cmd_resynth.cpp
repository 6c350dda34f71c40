// `hierface resynth --model M CLIP -o out.mp4`: the clip's own frames
// analysed into appearance parameters (every node, NodeModel::analyse at the
// frame's landmarks), re-rendered and put back into the same frames: the
// upper bound of what re-dubbing with this model can look like.
//
// Two passes over the clip, so memory does not grow with its length:
//   1. per frame: c of every node, then the colour choice (LUT row: I/Q
//      coefficients and α, β per node); the colour trajectories are then
//      smoothed with the inverse-s.d. filter (docs/method.md §9, §11) over each
//      run of consecutive frames with a face;
//   2. per frame: compose, Compositor onto the frame at its own landmarks,
//      face-region PSNR against the original, encode (with the clip's audio).
#include "before_after_strip.hpp"
#include "report_options.hpp"
#include "commands.hpp"
#include "model_input.hpp"
#include "video_output.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/core/text.hpp"
#include "hierface/eval/face_psnr.hpp"
#include "hierface/eval/resynth_figures.hpp"
#include "hierface/eval/ssim.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/png/png_writer.hpp"
#include "hierface/render/colour_filter.hpp"
#include "hierface/render/compositor.hpp"
#include "hierface/render/footage_scale.hpp"
#include "hierface/render/frame_analysis.hpp"
#include "hierface/render/reconstructor.hpp"
#include "hierface/stats/summary.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <utility>

namespace hf::cli {

namespace {

constexpr int kStripFrames = 6;

// A frame's analysis: with a face, every node's c (render::analyseFrame);
// its colours are kept beside, per frame, for render::filterColourRuns.
struct FrameParams {
    bool face = false;
    std::vector<Eigen::VectorXd> c;  // per node
};

// Another video of the same clip (a re-encode, a dub) measured over the
// same face masks as the resynthesis, so baselines share its yardstick.
struct Comparison {
    std::unique_ptr<gst::VideoReader> reader;
    cv::Mat frame;
};

// A figure as the messages print it: 3 decimals, "null" when undefined.
std::string figure(double v)
{
    if (!std::isfinite(v)) return "null";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f", v);
    return buf;
}

}  // namespace

int runResynth(int argc, char** argv)
{
    ResynthOptions o;
    Parser parser("resynth", "--model MODEL CLIP -o OUT.mp4 [--psnr FILE] [--strip FILE.png] [--no-parent] [--no-filter]",
                  "Re-renders a clip from its own appearance parameters: every frame is analysed at its landmarks\n"
                  "into every node's c, the colours (LUT row I/Q coefficients and alpha, beta per node) are chosen\n"
                  "per frame and smoothed over time with the inverse-s.d. filter (docs/method.md section 9), the face\n"
                  "is reconstructed and composited onto the same frame at its own landmarks: the upper bound of\n"
                  "re-dubbing quality with this model. Frames without a face are copied through. The MP4 is H.264\n"
                  "at constant quantiser --quality (default 18, at least as good as x264 crf 18) with the clip's\n"
                  "audio. Face PSNR: over the pixels the face replaced (render alpha >= 50 % after the fit), the\n"
                  "original frame against the composited one before encoding.");
    if (!parser.parse(argc, argv, o)) return 0;
    const ParsedArgs p(parser.app, {o.clip});
    const int quality = o.quality, feather = o.compositor.feather;
    const std::string &photometric = o.photometric, &out = o.out;

    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<ClipEntry> clips = resolveClips(p.args());
    const ClipEntry& clip = clips.front();
    const gst::ClipInfo info = gst::probeClip(clip.videoPath);
    if (!info.hasVideo) throw FormatError(withPath(clip.videoPath, "has no video stream to resynthesise."));
    const FrameRate fps = frameRateOf(info.fps);
    const auto model = loadAppearanceModel(p.get("model"));
    render::ReconstructOptions ro;
    ro.parentApproximation = !p.has("no-parent");
    ro.parentDetailSigma = p.getDouble("parent-detail");
    if (!(ro.parentDetailSigma >= 0)) throw UsageError("--parent-detail must be >= 0");
    ro.unsharp = p.has("unsharp");
    ro.detail = !p.has("no-detail");
    ro.interpolation = p.has("bilinear") ? shape::Interpolation::Bilinear : shape::Interpolation::Cubic;
    ro.detailGain = p.getDouble("detail-gain");
    ro.detailNear = p.getDouble("detail-near");
    ro.detailFar = p.getDouble("detail-far");
    ro.detailHysteresis = p.getDouble("detail-hysteresis");
    ro.photometric = photometric == "mean" ? render::Photometric::TrainingMean : render::Photometric::LutRow;
    render::Reconstructor recon(model, ro);
    const std::vector<Landmarks> landmarks = clipLandmarks(clip, p.get("landmarks"), p.get("predictor"));

    std::vector<float> audio;
    if (info.hasAudio) audio = gst::readAudio(clip.videoPath, info.sampleRate);
    // Opened before the work so an unwritable output fails at once.
    Mp4Output writer(out, cv::Size(info.width, info.height), fps, quality, std::move(audio), info.sampleRate);

    render::CompositorOptions co;
    co.feather = feather;
    co.scaleFit = !p.has("no-scale-fit");
    co.matchColour = !p.has("no-colour-match");
    co.interpolation = p.has("bilinear-paste") ? shape::Interpolation::Bilinear : shape::Interpolation::Cubic;
    // The face's size in the footage over the model's (1 without scale fit):
    // footage at another size is analysed at the model's scale and the face
    // rendered at the footage's (docs/method.md §11, §12).
    const Landmarks meanFace = recon.meanFaceShape();
    const auto faceScale = [&](const Landmarks& at) { return render::pasteScale(meanFace, at, co); };

    // Pass 1: parameters and colours.
    std::vector<FrameParams> frames;
    std::vector<std::vector<render::NodeColour>> colours;  // per frame, per node (empty: no face)
    eval::ResynthFigures figures;
    long unusable = 0;
    const render::FrameAnalysisOptions analysis{p.has("mean-face"), photometric == "own"};
    {
        gst::VideoReader reader(clip.videoPath);
        cv::Mat bgr;
        double pts = 0;
        // The landmark file knows the frame count; the container's guess can be
        // far off (GRID's program streams).
        ProgressBar bar("analyse", static_cast<long>(landmarks.size()), "frames");
        while (reader.next(bgr, pts)) {
            FrameParams f;
            std::vector<render::NodeColour> fc;
            const size_t i = frames.size();
            if (reader.lastFrameCorrupted()) {
                ++figures.undecodable;  // grey before the first key frame: no face to replace
            } else if (i < landmarks.size() && landmarks[i].allFinite()) {
                try {
                    render::FrameAnalysis a = render::analyseFrame(recon, bgr, landmarks[i], faceScale(landmarks[i]), analysis);
                    f = {true, std::move(a.c)};
                    fc = std::move(a.colours);
                } catch (const DataError&) {
                    ++unusable;  // the frame does not resemble the model: copied through
                }
            }
            frames.push_back(std::move(f));
            colours.push_back(std::move(fc));
            if (frames.size() % 25 == 0) bar.update(static_cast<long>(frames.size()));
        }
        bar.finish();
        for (const auto& w : reader.warnings()) std::fprintf(stderr, "warning: %s\n", w.c_str());
    }
    if (frames.empty()) throw FormatError(withPath(clip.videoPath, "has no video frames."));
    if (!p.has("no-filter")) render::filterColourRuns(colours);

    // Pass 2: compose, composite, measure, encode.
    std::vector<size_t> stripAt;
    for (int k = 0; k < kStripFrames; ++k)
        stripAt.push_back(static_cast<size_t>(std::lround(k * (frames.size() - 1) / double(kStripFrames - 1))));
    std::vector<cv::Mat> stripBefore, stripAfter;
    std::vector<Landmarks> stripShapes;
    render::Compositor compositor(co);
    render::FaceRender face;
    std::vector<Comparison> compare;  // as figures.compared
    for (const auto& path : splitCommas(p.get("compare"), EmptyFields::Skip)) {
        compare.push_back({std::make_unique<gst::VideoReader>(path), {}});
        figures.compared.push_back({path, {}});
        if (compare.back().reader->width() != info.width || compare.back().reader->height() != info.height)
            throw DataError(withPath(path, "is not the size of " + clip.videoPath + ", so it cannot be compared with it."));
    }
    long read = 0;
    {
        gst::VideoReader reader(clip.videoPath);
        cv::Mat bgr, composed, alpha, mask;
        double pts = 0;
        ProgressBar bar("resynth", static_cast<long>(frames.size()), "frames");
        for (size_t i = 0; reader.next(bgr, pts); ++i) {
            ++read;
            const cv::Mat* outFrame = &bgr;
            for (size_t v = 0; v < compare.size(); ++v)
                if (!compare[v].reader->next(compare[v].frame, pts))
                    throw DataError(withPath(figures.compared[v].path, "has fewer frames than " + clip.videoPath + "."));
            if (i < frames.size() && frames[i].face) {
                recon.setRenderScale(faceScale(landmarks[i]));
                recon.compose(frames[i].c, colours[i], face);
                for (const auto& u : recon.detailUse())
                    if (u.trainingFrame >= 0) figures.addDetailUse(u.distance, u.weight);
                const render::ComposeResult r = compositor.compose(bgr, landmarks[i], face.rgba, face.shape, composed);
                eval::replacedFaceMask(face.rgba, r, bgr.size(), alpha, mask);
                const double db = eval::maskedPsnr(bgr, composed, mask);
                if (std::isfinite(db)) {
                    figures.psnr.push_back(db);
                    const double s = eval::ssim(bgr, composed, eval::upperFaceBox(landmarks[i], bgr.size()));
                    if (std::isfinite(s)) figures.upperSsim.push_back(s);
                    for (size_t v = 0; v < compare.size(); ++v)
                        figures.compared[v].psnr.push_back(eval::maskedPsnr(bgr, compare[v].frame, mask));
                }
                outFrame = &composed;
            } else {
                ++figures.noFace;
            }
            writer.write(*outFrame);
            if (p.has("strip") && std::find(stripAt.begin(), stripAt.end(), i) != stripAt.end()) {
                stripBefore.push_back(bgr.clone());
                stripAfter.push_back(outFrame->clone());
                stripShapes.push_back(i < landmarks.size() ? landmarks[i] : Landmarks::Constant(NAN));
            }
            if ((i + 1) % 25 == 0) bar.update(static_cast<long>(i + 1));
        }
        bar.finish();
    }
    if (static_cast<size_t>(read) != frames.size())
        throw FormatError(withPath(clip.videoPath, "gave " + std::to_string(frames.size()) + " frames on the first read and " +
                                                       std::to_string(read) + " on the second."));
    writer.finish();
    if (p.has("strip") && !stripBefore.empty()) png::writePng(p.get("strip"), beforeAfterStrip(stripBefore, stripAfter, stripShapes));

    figures.frames = static_cast<long>(frames.size());
    for (const auto& c : figures.compared) {
        const stats::Summary psnr = stats::summarise(c.psnr);
        std::printf("compare: %s: face PSNR mean %s dB, min %s dB over the same masks\n", c.path.c_str(),
                    figure(psnr.mean).c_str(), figure(psnr.min).c_str());
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (figures.detailUses)
        std::printf("detail: %ld look-ups, mean distance to the nearest stored frame %.2f s.d., mean weight %.2f\n",
                    figures.detailUses, figures.meanDetailDistance(), figures.meanDetailWeight());
    if (p.has("psnr")) {
        const eval::ResynthSettings settings{clip.videoPath, out,  photometric,      ro.parentApproximation, !p.has("no-filter"),
                                             co.scaleFit,    co.matchColour, p.has("mean-face"), wall};
        std::ofstream f(p.get("psnr"), std::ios::app);
        if (!(f << eval::toJsonLine(figures, settings) << "\n") || !f.flush())
            throw IoError(withPath(p.get("psnr"), "cannot append the PSNR line."));
    }
    const stats::Summary psnr = stats::summarise(figures.psnr), ssim = stats::summarise(figures.upperSsim);
    std::printf("resynth: %s: %zu frames (%ld without a usable face copied through, %ld of them not like the model, "
                "%ld not decodable; "
                "%lld background warps skipped as folding); face PSNR mean %s dB, min %s dB; upper-face SSIM mean %s; "
                "%.1f s (%.1f ms/frame) -> %s\n",
                clip.videoPath.c_str(), frames.size(), figures.noFace, unusable, figures.undecodable,
                static_cast<long long>(compositor.foldedFrames()), figure(psnr.mean).c_str(), figure(psnr.min).c_str(),
                figure(ssim.mean).c_str(), wall, 1e3 * wall / frames.size(), out.c_str());
    return 0;
}

}  // namespace hf::cli
