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
#include "cli.hpp"
#include "commands.hpp"
#include "plot.hpp"
#include "model_input.hpp"
#include "video_output.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/core/text.hpp"
#include "hierface/eval/face_psnr.hpp"
#include "hierface/eval/ssim.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/render/colour_filter.hpp"
#include "hierface/render/compositor.hpp"
#include "hierface/render/footage_scale.hpp"
#include "hierface/render/reconstructor.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <utility>

namespace hf::cli {

namespace {

constexpr int kStripFrames = 6;

struct FrameParams {
    bool face = false;
    std::vector<Eigen::VectorXd> c;             // per node
    std::vector<render::NodeColour> colours;    // per node
};

// Mean and minimum of finite values (NaN, NaN when there are none).
std::pair<double, double> meanAndMin(const std::vector<double>& v)
{
    if (v.empty()) return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
    double sum = 0;
    for (const double x : v) sum += x;
    return {sum / static_cast<double>(v.size()), *std::min_element(v.begin(), v.end())};
}

// Another video of the same clip (a re-encode, a dub) measured over the
// same face masks as the resynthesis, so baselines share its yardstick.
struct Comparison {
    std::string path;
    std::unique_ptr<gst::VideoReader> reader;
    cv::Mat frame;
    std::vector<double> psnr;
};

// Original row over resynthesised row, cropped to the faces' common box.
cv::Mat beforeAfterStrip(const std::vector<cv::Mat>& before, const std::vector<cv::Mat>& after,
                         const std::vector<Landmarks>& shapes)
{
    const cv::Size full = before.front().size();
    cv::Rect box(0, 0, full.width, full.height);
    double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
    for (const auto& s : shapes) {
        if (!s.allFinite()) continue;
        x0 = std::min(x0, s.col(0).minCoeff());
        y0 = std::min(y0, s.col(1).minCoeff());
        x1 = std::max(x1, s.col(0).maxCoeff());
        y1 = std::max(y1, s.col(1).maxCoeff());
    }
    if (x1 > x0 && y1 > y0) {
        // Room for the virtual forehead above the brows and a margin around.
        const double w = x1 - x0, h = y1 - y0;
        box = cv::Rect(cv::Point(static_cast<int>(x0 - 0.25 * w), static_cast<int>(y0 - 0.45 * h)),
                       cv::Point(static_cast<int>(x1 + 0.25 * w), static_cast<int>(y1 + 0.15 * h))) &
              box;
    }
    constexpr int kGap = 4;
    const int n = static_cast<int>(before.size());
    cv::Mat strip(2 * box.height + kGap, n * box.width + (n - 1) * kGap, CV_8UC3, cv::Scalar::all(255));
    for (int k = 0; k < n; ++k) {
        const int x = k * (box.width + kGap);
        before[static_cast<size_t>(k)](box).copyTo(strip(cv::Rect(x, 0, box.width, box.height)));
        after[static_cast<size_t>(k)](box).copyTo(strip(cv::Rect(x, box.height + kGap, box.width, box.height)));
    }
    return strip;
}

std::string jsonString(const std::string& s)
{
    std::string o = "\"";
    for (const char ch : s) {
        if (ch == '"' || ch == '\\') o += '\\';
        if (static_cast<unsigned char>(ch) < 0x20) continue;
        o += ch;
    }
    return o + "\"";
}

std::string jsonNumber(double v)
{
    if (!std::isfinite(v)) return "null";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f", v);
    return buf;
}

}  // namespace

int runResynth(int argc, char** argv)
{
    ArgParser p("resynth", "--model MODEL CLIP -o OUT.mp4 [--psnr FILE] [--strip FILE.png] [--no-parent] [--no-filter]",
                "Re-renders a clip from its own appearance parameters: every frame is analysed at its landmarks\n"
                "into every node's c, the colours (LUT row I/Q coefficients and alpha, beta per node) are chosen\n"
                "per frame and smoothed over time with the inverse-s.d. filter (docs/method.md section 9), the face\n"
                "is reconstructed and composited onto the same frame at its own landmarks: the upper bound of\n"
                "re-dubbing quality with this model. Frames without a face are copied through. The MP4 is H.264\n"
                "at constant quantiser --quality (default 18, at least as good as x264 crf 18) with the clip's\n"
                "audio. Face PSNR: over the pixels the face replaced (render alpha >= 50 % after the fit), the\n"
                "original frame against the composited one before encoding.");
    p.option("model", "MODEL", "speaker model with an appearance part (hierface build)");
    p.option("out", "FILE", "MP4 to write (atomically)");
    p.option("landmarks", "DIR", "landmarks from DIR/<id>.landmarks (default: the track cache, else dlib)");
    p.option("predictor", "FILE", "dlib 68-point shape predictor for a clip without landmarks", track::kDefaultPredictorPath);
    p.option("quality", "Q", "x264 constant quantiser, 0-50, lower = better", std::to_string(kDefaultVideoQuantizer));
    p.option("feather", "N", "blend width at the face border, pixels", std::to_string(render::CompositorOptions{}.feather));
    p.option("photometric", "P",
             "luminance de-normalisation: lut (the chosen LUT row's alpha, beta), mean (training means) or own "
             "(the frame's own alpha, beta from the analysis)",
             "lut");
    p.flag("no-parent", "skip the parent approximation (docs/method.md section 11)");
    p.option("parent-detail", "SIGMA",
             "keep the fine luminance the parent approximation drops (its high-pass of this sigma, px), away from the "
             "children's borders; 0 = the thesis's plain projection",
             shortNumber(render::ReconstructOptions{}.parentDetailSigma));
    p.flag("no-filter", "do not smooth the colour trajectories");
    p.flag("no-colour-match", "keep the LUT's colour: do not fit the face's light to the footage's skin at the border");
    p.flag("no-scale-fit", "fit the face by rotation and translation only (the thesis's fit), at the model's size");
    p.flag("unsharp", "apply the unsharp mask of thesis eq 9.7");
    p.flag("no-detail", "leave out the model's detail layers (hierface detail)");
    p.flag("bilinear", "warp the textures bilinearly (before issue 12) instead of with cubic interpolation");
    p.flag("bilinear-paste", "paste the face into the frame with a bilinear read (before issue 12) instead of a cubic one");
    const render::ReconstructOptions defaults;
    p.option("detail-gain", "G", "scale of every detail layer's own gain", shortNumber(defaults.detailGain));
    p.option("detail-near", "D", "c distance (RMS, s.d.) up to which detail has full weight", shortNumber(defaults.detailNear));
    p.option("detail-far", "D", "c distance from which detail has none", shortNumber(defaults.detailFar));
    p.option("detail-hysteresis", "F", "keep the last frame's stored detail while within this factor of the nearest",
             shortNumber(defaults.detailHysteresis));
    p.flag("mean-face", "render every node's mean (c = 0) instead of the analysed parameters: the baseline to beat");
    p.option("psnr", "FILE", "append one JSON line for the clip (frames, face PSNR mean/min in dB) to FILE");
    p.option("compare", "V[,V...]",
             "also measure these videos of the same clip (e.g. a re-encode) against it over the same face masks");
    p.option("strip", "FILE.png", "before/after strip: 6 evenly spaced frames, original row over resynthesised row");
    p.positionals(1, 1);
    if (!p.parse(argc, argv)) return 0;
    if (!p.has("model")) throw UsageError("--model MODEL is required");
    if (!p.has("out")) throw UsageError("-o OUT.mp4 is required");
    const int quality = p.getInt("quality");
    if (quality < 0 || quality > 50) throw UsageError("--quality must be between 0 and 50");
    const int feather = p.getInt("feather");
    if (feather < 0) throw UsageError("--feather must be >= 0");
    const std::string photometric = p.get("photometric");
    if (photometric != "lut" && photometric != "mean" && photometric != "own")
        throw UsageError("--photometric must be lut, mean or own, not '" + photometric + "'");
    const std::string out = p.get("out");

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
    const size_t nodes = model->nodes.size();
    std::vector<FrameParams> frames;
    long unusable = 0, corrupted = 0;
    {
        gst::VideoReader reader(clip.videoPath);
        cv::Mat bgr, analysed;
        Landmarks analysedPoints;
        double pts = 0;
        std::vector<double> ownAlpha(nodes), ownBeta(nodes);  // the frame's own photometric normalisation
        // The landmark file knows the frame count; the container's guess can be
        // far off (GRID's program streams).
        ProgressBar bar("analyse", static_cast<long>(landmarks.size()), "frames");
        while (reader.next(bgr, pts)) {
            FrameParams f;
            const size_t i = frames.size();
            if (reader.lastFrameCorrupted()) {
                ++corrupted;  // grey before the first key frame: no face to replace
            } else if (i < landmarks.size() && landmarks[i].allFinite()) {
                try {
                    render::toModelScale(bgr, landmarks[i], faceScale(landmarks[i]), analysed, analysedPoints);
                    const shape::Shape2d ext = model::extendedShape(analysedPoints);
                    f.c.resize(nodes);
                    for (size_t k = 0; k < nodes; ++k) {
                        const model::NodeAnalysis a = model->nodes[k].analyse(analysed, ext, model->sampling);
                        f.c[k] = p.has("mean-face") ? Eigen::VectorXd() : a.c;
                        ownAlpha[k] = a.alpha;
                        ownBeta[k] = a.beta;
                    }
                    f.colours = recon.chooseColours(f.c);
                    if (photometric == "own")
                        for (size_t k = 0; k < nodes; ++k) {
                            f.colours[k].alpha = ownAlpha[k];
                            f.colours[k].beta = ownBeta[k];
                        }
                    f.face = true;
                } catch (const DataError&) {
                    f = FrameParams();  // the frame does not resemble the model: copied through
                    ++unusable;
                }
            }
            frames.push_back(std::move(f));
            if (frames.size() % 25 == 0) bar.update(static_cast<long>(frames.size()));
        }
        bar.finish();
        for (const auto& w : reader.warnings()) std::fprintf(stderr, "warning: %s\n", w.c_str());
    }
    if (frames.empty()) throw FormatError(withPath(clip.videoPath, "has no video frames."));
    if (!p.has("no-filter")) {
        for (size_t b = 0; b < frames.size();) {
            if (!frames[b].face) {
                ++b;
                continue;
            }
            size_t e = b;
            while (e < frames.size() && frames[e].face) ++e;
            std::vector<render::NodeColour> track(e - b);
            for (size_t k = 0; k < nodes; ++k) {
                for (size_t r = b; r < e; ++r) track[r - b] = std::move(frames[r].colours[k]);
                render::filterColourTrajectory(track);
                for (size_t r = b; r < e; ++r) frames[r].colours[k] = std::move(track[r - b]);
            }
            b = e;
        }
    }

    // Pass 2: compose, composite, measure, encode.
    std::vector<size_t> stripAt;
    for (int k = 0; k < kStripFrames; ++k)
        stripAt.push_back(static_cast<size_t>(std::lround(k * (frames.size() - 1) / double(kStripFrames - 1))));
    std::vector<cv::Mat> stripBefore, stripAfter;
    std::vector<Landmarks> stripShapes;
    render::Compositor compositor(co);
    render::FaceRender face;
    std::vector<double> psnr, upperSsim;
    std::vector<Comparison> compare;
    for (const auto& path : splitCommas(p.get("compare"), EmptyFields::Skip)) {
        compare.push_back({path, std::make_unique<gst::VideoReader>(path), {}, {}});
        if (compare.back().reader->width() != info.width || compare.back().reader->height() != info.height)
            throw DataError(withPath(path, "is not the size of " + clip.videoPath + ", so it cannot be compared with it."));
    }
    long noFace = 0, read = 0;
    double detailDistance = 0, detailWeight = 0;  // over nodes and frames that looked detail up
    long detailUses = 0;
    {
        gst::VideoReader reader(clip.videoPath);
        cv::Mat bgr, composed, alpha, mask;
        double pts = 0;
        ProgressBar bar("resynth", static_cast<long>(frames.size()), "frames");
        for (size_t i = 0; reader.next(bgr, pts); ++i) {
            ++read;
            const cv::Mat* outFrame = &bgr;
            for (auto& c : compare)
                if (!c.reader->next(c.frame, pts))
                    throw DataError(withPath(c.path, "has fewer frames than " + clip.videoPath + "."));
            if (i < frames.size() && frames[i].face) {
                recon.setRenderScale(faceScale(landmarks[i]));
                recon.compose(frames[i].c, frames[i].colours, face);
                for (const auto& u : recon.detailUse())
                    if (u.trainingFrame >= 0) {
                        detailDistance += u.distance;
                        detailWeight += u.weight;
                        ++detailUses;
                    }
                const render::ComposeResult r = compositor.compose(bgr, landmarks[i], face.rgba, face.shape, composed);
                eval::replacedFaceMask(face.rgba, r, bgr.size(), alpha, mask);
                const double db = eval::maskedPsnr(bgr, composed, mask);
                if (std::isfinite(db)) {
                    psnr.push_back(db);
                    const double s = eval::ssim(bgr, composed, eval::upperFaceBox(landmarks[i], bgr.size()));
                    if (std::isfinite(s)) upperSsim.push_back(s);
                    for (auto& c : compare) c.psnr.push_back(eval::maskedPsnr(bgr, c.frame, mask));
                }
                outFrame = &composed;
            } else {
                ++noFace;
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
    if (p.has("strip") && !stripBefore.empty()) plot::writePng(p.get("strip"), beforeAfterStrip(stripBefore, stripAfter, stripShapes));

    const auto [mean, minimum] = meanAndMin(psnr);
    const auto [ssimMean, ssimMin] = meanAndMin(upperSsim);
    std::string compared;
    for (const auto& c : compare) {
        const auto [m, lo] = meanAndMin(c.psnr);
        compared += std::string(compared.empty() ? "" : ",") + "{\"video\":" + jsonString(c.path) +
                    ",\"psnr_mean\":" + jsonNumber(m) + ",\"psnr_min\":" + jsonNumber(lo) + "}";
        std::printf("compare: %s: face PSNR mean %s dB, min %s dB over the same masks\n", c.path.c_str(),
                    jsonNumber(m).c_str(), jsonNumber(lo).c_str());
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (detailUses)
        std::printf("detail: %ld look-ups, mean distance to the nearest stored frame %.2f s.d., mean weight %.2f\n",
                    detailUses, detailDistance / detailUses, detailWeight / detailUses);
    if (p.has("psnr")) {
        const std::string line = std::string("{\"clip\":") + jsonString(clip.videoPath) + ",\"output\":" + jsonString(out) +
                                 ",\"frames\":" + std::to_string(frames.size()) + ",\"face_frames\":" +
                                 std::to_string(psnr.size()) + ",\"no_face\":" + std::to_string(noFace) +
                                 ",\"undecodable\":" + std::to_string(corrupted) +
                                 ",\"psnr_mean\":" + jsonNumber(mean) + ",\"psnr_min\":" + jsonNumber(minimum) +
                                 ",\"upper_ssim_mean\":" + jsonNumber(ssimMean) + ",\"upper_ssim_min\":" + jsonNumber(ssimMin) +
                                 ",\"parent\":" + (ro.parentApproximation ? "true" : "false") + ",\"filter\":" +
                                 (p.has("no-filter") ? "false" : "true") + ",\"photometric\":" + jsonString(photometric) +
                                 ",\"scale_fit\":" + (co.scaleFit ? "true" : "false") +
                                 ",\"colour_match\":" + (co.matchColour ? "true" : "false") +
                                 ",\"mean_face\":" + (p.has("mean-face") ? "true" : "false") + ",\"seconds\":" +
                                 jsonNumber(wall) + (compare.empty() ? "" : ",\"compare\":[" + compared + "]") + "}\n";
        std::ofstream f(p.get("psnr"), std::ios::app);
        if (!(f << line) || !f.flush()) throw IoError(withPath(p.get("psnr"), "cannot append the PSNR line."));
    }
    std::printf("resynth: %s: %zu frames (%ld without a usable face copied through, %ld of them not like the model, "
                "%ld not decodable; "
                "%lld background warps skipped as folding); face PSNR mean %s dB, min %s dB; upper-face SSIM mean %s; "
                "%.1f s (%.1f ms/frame) -> %s\n",
                clip.videoPath.c_str(), frames.size(), noFace, unusable, corrupted, static_cast<long long>(compositor.foldedFrames()),
                jsonNumber(mean).c_str(), jsonNumber(minimum).c_str(), jsonNumber(ssimMean).c_str(), wall, 1e3 * wall / frames.size(), out.c_str());
    return 0;
}

}  // namespace hf::cli
