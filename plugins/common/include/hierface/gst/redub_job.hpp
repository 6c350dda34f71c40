// The re-dub job of `hierface redub`: new speech onto background footage
// through one GStreamer pipeline, in-process (docs/tutorial.md "Re-dubbing"):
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
#include "hierface/render/compositor.hpp"
#include "hierface/speech2face/synth_model.hpp"
#include "hierface/speech2face/synthesiser.hpp"
#include "hierface/track/footage_track.hpp"

#include "hierface/gst/media_writer.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace hf::gst {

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

// How the output length follows the inputs.
enum class Fit {
    Hold,  // as long as the speech; a shorter background holds its last frame
    Loop,  // as long as the speech; a shorter background starts again
    Trim,  // as long as the shorter of the two
};

struct RedubOptions {
    Fit fit = Fit::Hold;
    bool wholeFace = false;  // --region face (else the speech-driven nodes' region)
    std::string keyframes;   // hierrecon keyframes (eyes/brows with --region face)
    bool blink = false;
    std::string landmarks;   // landmark file of the background ("" = cache, else dlib)
    std::string predictor;
    int quality = kDefaultVideoQuantizer;  // x264 constant quantiser
    int feather = render::CompositorOptions{}.feather;
    // bgcompose scale-fit (and the face drawn at the paste size, render::streamFaceSize):
    // footage at another size than the model's.
    bool scaleFit = true;
    // bgcompose colour-match: the face's light fitted to the footage's skin.
    bool colourMatch = true;
    // hmcmsynth properties, as gst-launch values ("default" = the model's)
    std::string method = "default", search = "default", postFilter = "default";
    double joinWeight = -1.0;
    int beam = 0, maxSegment = speech2face::Synthesiser::kDefaultMaxSegmentFrames;
    // Long footage (issue 21, hierface/track/footage_track.hpp): landmark
    // gaps up to gaps.maxGap frames are bridged, poses beyond turns.maxYaw /
    // maxPitch from the model's mean face are faded out and back in over
    // turns.fadeFrames.
    track::GapOptions gaps;
    track::TurnOptions turns;
    int face = -1;  // which face of the background (--face N, 0 = the main one); -1 = the main one
};

struct RedubJob {
    std::string speech, background, out;
    std::string landmarks;  // the background's landmark file ("" = RedubOptions::landmarks)
};

struct RedubResult {
    long frames = 0;            // video frames written
    long passedThrough = 0;     // of them without the face (no face found, or faded out)
    long bridged = 0;           // background frames whose landmarks were interpolated across a gap
    long turnedAway = 0;        // background frames faded out (a pose beyond the model's)
    long fading = 0;            // background frames pasted partly (fading out or in)
    std::string face;           // which face was re-dubbed (BackgroundTrack::face)
    double speechSeconds = 0.0;
    double outSeconds = 0.0;
    double wallSeconds = 0.0;
    // CPU time of the whole process during the job (every thread): on a
    // shared machine wall time includes waiting for a core, this does not.
    double cpuSeconds = 0.0;
    double residualRatio = 0.0;         // backgroundResidualRatio (NaN: no face)
    double faceScale = 1.0;             // median paste scale of the background (render::streamFaceSize)
    std::vector<std::string> warnings;  // one line each, naming the clip
};

// What the job asks its caller for, in this order, after it has checked
// the output's folder: the speech's length in seconds (the command line
// reads the speech anyway, to warn of silent or clipped audio) and, once the
// background is known to have video, its landmarks per frame (NaN rows: no
// face), from a file, the cache of `hierface track` or dlib. The job bridges
// short gaps in them and fades the face over turns (RedubOptions::gaps, turns).
struct BackgroundTrack {
    std::vector<Landmarks> landmarks;
    std::string face;  // which face they follow, for the output line ("main face (1 of 2)")
};
struct RedubSources {
    std::function<double(const RedubJob&)> speechSeconds;
    std::function<BackgroundTrack(const RedubJob&)> backgroundLandmarks;
};

// Runs one job; the output appears only when it is complete. Throws
// hf::Error (one sentence) on failure, leaving no output file.
RedubResult redub(const RedubModel& model, const RedubJob& job, const RedubSources& sources, const RedubOptions& options);

// The background's face against the model's first speech-driven node, over
// up to `samples` frames with landmarks (eval::footageFitRatio).
double backgroundResidualRatio(const RedubModel& model, const std::string& video, const std::vector<Landmarks>& lm,
                               int samples = 12);

}  // namespace hf::gst
