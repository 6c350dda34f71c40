// `hierface redub`: new speech onto background footage through the
// GStreamer pipeline, in-process (docs/tutorial.md "Re-dubbing"):
//
//   speech: clipsrc ! audioconvert (mono F32) ! tee
//     tee ! queue ! audioresample ! mfcc (the model's /speech settings) ! hmcmsynth ! hierrecon ! bgcompose.face
//     tee ! queue ! audioresample ! AAC encoder ! mp4mux
//   background: clip frames (clipsrc + appsink) with their landmarks ! appsrc ! bgcompose.background
//   bgcompose (region) ! videoconvert ! x264enc ! mp4mux ! filesink (a temporary file, renamed at the end)
//
// Both tee branches have unbounded queues: hmcmsynth (and mfcc's utterance
// CMN) hold the speech until they can decode it while mp4mux waits for
// video (docs/platform.md). The background is fed by the command, not by
// landmarktrack, so that --fit can hold or loop frames together with their
// landmarks (tracked once and cached like `hierface track`, or from
// --landmarks FILE).
//
// Thread safety: one job at a time per process.
#pragma once

#include "hierface/audio/speech_pca.hpp"
#include "hierface/core/landmark_scheme.hpp"
#include "hierface/model/speaker_model.hpp"
#include "hierface/speech2face/synth_model.hpp"

#include <memory>
#include <string>
#include <vector>

namespace hf::cli {

// What the command needs of the model, loaded once for all jobs.
struct RedubModel {
    std::string path;
    std::shared_ptr<const model::SpeakerModel> appearance;
    audio::SpeechModel speech;
    speech2face::SynthModel synth;
    std::vector<int> speechNodes;  // indices in appearance->nodes
    std::string mouthRegion;       // landmarks of the speech-driven nodes, bgcompose `region` text
};

// Throws hf::IoError / hf::FormatError (no /nodes, /speech or /synth) with
// the library's sentence.
RedubModel loadRedubModel(const std::string& path);

// The paste scales redubFaceSize keeps the face drawn within, and the band
// around 1 in which it is drawn at the model's canvas size.
constexpr double kMinRedubFaceScale = 1.0 / 16, kMaxRedubFaceScale = 16.0, kRedubFaceScaleWithin = 0.1;

// The size hierrecon should draw the face at for `background`'s landmarks
// (one entry per frame, NaN without a face): the model's canvas times the
// median paste scale (render::pasteScale) of the frames with a face, or 0×0
// (the canvas as it is) when scaleFit is off, no frame has a face, or the
// scale is within kRedubFaceScaleWithin of 1. *scaleOut (if given) receives
// that median scale (1 when there is none).
cv::Size redubFaceSize(const std::shared_ptr<const model::SpeakerModel>& appearance,
                       const std::vector<Landmarks>& background, bool scaleFit, double* scaleOut = nullptr);

// How the output length follows the inputs.
enum class Fit {
    Hold,  // as long as the speech; a shorter background holds its last frame
    Loop,  // as long as the speech; a shorter background starts again
    Trim,  // as long as the shorter of the two
};
Fit parseFit(const std::string& name);  // UsageError otherwise

struct RedubOptions {
    Fit fit = Fit::Hold;
    bool wholeFace = false;  // --region face (else the speech-driven nodes' region)
    std::string keyframes;   // hierrecon keyframes (eyes/brows with --region face)
    bool blink = false;
    std::string landmarks;   // landmark file of the background ("" = cache, else dlib)
    std::string predictor;
    int quality = 18;        // x264 constant quantiser
    int feather = 10;
    // bgcompose scale-fit (and the face drawn at the paste size, redubFaceSize):
    // footage at another size than the model's.
    bool scaleFit = true;
    // bgcompose colour-match: the face's light fitted to the footage's skin.
    bool colourMatch = true;
    // hmcmsynth properties, as gst-launch values ("default" = the model's)
    std::string method = "default", search = "default", postFilter = "default";
    double joinWeight = -1.0;
    int beam = 0, maxSegment = 1500;
};

struct RedubJob {
    std::string speech, background, out;
    std::string landmarks;  // the background's landmark file ("" = RedubOptions::landmarks)
};

struct RedubResult {
    long frames = 0;            // video frames written
    long passedThrough = 0;     // of them without the face (no face found)
    double speechSeconds = 0.0;
    double outSeconds = 0.0;
    double wallSeconds = 0.0;
    // CPU time of the whole process during the job (every thread): on a
    // shared machine wall time includes waiting for a core, this does not.
    double cpuSeconds = 0.0;
    double residualRatio = 0.0;         // backgroundResidualRatio (NaN: no face)
    double faceScale = 1.0;             // median paste scale of the background (redubFaceSize)
    std::vector<std::string> warnings;  // one line each, naming the clip
};

// The background's landmarks per frame (NaN rows: no face): options.landmarks
// when set, else the cache of hierface track, else dlib (then cached).
std::vector<Landmarks> redubBackgroundLandmarks(const std::string& video, const RedubOptions& options);

// Runs one job; the output appears only when it is complete. Throws
// hf::Error (one sentence) on failure, leaving no output file.
RedubResult redub(const RedubModel& model, const RedubJob& job, const RedubOptions& options);

// The background's face against the model, over up to `samples` frames
// with landmarks: the median over frames of the speech-driven node's
// grey-level residual (the frame's normalised shape-free luminance minus
// its projection on the node's grey-level PCA, squared) divided by the
// model's own training residual (the variance its PCA leaves out). About 1
// for the model's training footage; NaN without a face or a residual.
double backgroundResidualRatio(const RedubModel& model, const std::string& video, const std::vector<Landmarks>& lm,
                               int samples = 12);
// Above this ratio the command warns that the face fits the model badly
// (chosen on GRID s1, docs/tutorial.md "Re-dubbing").
constexpr double kBadFitRatio = 4.0;

}  // namespace hf::cli
