#include "hierface/synthetic/speaker.hpp"

#include "hierface/core/error.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace hf::synthetic {

SyntheticSpeaker::SyntheticSpeaker(std::uint64_t seed, const SpeakerOptions& options)
    : seed_(seed), opt_(options), renderer_(model_, seed, options.render)
{
    if (!(opt_.fps > 0.0)) throw InvalidArgument("synthetic speaker frame rate must be positive.");
    if (!(opt_.speech.duration > 0.0)) throw InvalidArgument("synthetic clip duration must be positive.");
}

SyntheticSpeaker::~SyntheticSpeaker() = default;

SyntheticClip SyntheticSpeaker::makeClip(const GridSentence& sentence, std::uint64_t clipSeed)
{
    if (!espeak_) espeak_ = std::make_unique<Espeak>(opt_.voice);
    Rng rng(mixSeed(clipSeed, 0x5BEEC4));
    Utterance u = speakSentence(sentence, *espeak_, opt_.speech, rng);
    SyntheticClip c = makeClipFromAudio(sentence.id(), std::move(u.audio), u.sampleRate, std::move(u.align), clipSeed);
    c.sentence = sentence;
    c.speedWpm = u.speedWpm;
    return c;
}

SyntheticClip SyntheticSpeaker::makeClipFromAudio(const std::string& id, std::vector<float> audio, int sampleRate,
                                                  std::vector<AlignSegment> align, std::uint64_t clipSeed)
{
    if (sampleRate <= 0) throw InvalidArgument("clip '" + id + "' has a non-positive sample rate.");
    SyntheticClip c;
    c.id = id;
    c.seed = clipSeed;
    c.sampleRate = sampleRate;
    c.audio = std::move(audio);
    c.align = std::move(align);
    const int n = static_cast<int>(std::floor(static_cast<double>(c.audio.size()) / sampleRate * opt_.fps + 1e-6));

    const std::vector<AudioFrameFeatures> feats = analyseAudio(c.audio, sampleRate, n, opt_.fps);
    const MouthTrack mouth = mouthFromAudio(feats, opt_.mouth);
    Rng blinkRng(mixSeed(clipSeed, 0xB1));
    Rng browRng(mixSeed(clipSeed, 0xB2));
    Rng poseRng(mixSeed(clipSeed, 0xB3));
    Rng lightRng(mixSeed(clipSeed, 0xB4));
    const std::vector<double> blinks = blinkTrack(n, opt_.fps, blinkRng);
    std::vector<int> onsets;
    for (const auto& s : c.align)
        if (s.word != "sil" && s.word != "sp") onsets.push_back(static_cast<int>(s.start * opt_.fps / 25000.0) - 3);
    const auto brows = browTrack(n, opt_.fps, onsets, browRng);
    const std::vector<FacePose> poses = poseWalk(n, opt_.fps, poseRng, opt_.pose);

    // Lighting drifts slowly around a per-clip level and side light.
    const double gain0 = lightRng.uniform(0.93, 1.05), gx0 = lightRng.uniform(-0.06, 0.06),
                 gy0 = lightRng.uniform(-0.04, 0.04);
    const double period = lightRng.uniform(4.0, 10.0), phase = lightRng.uniform(0.0, 2.0 * M_PI),
                 phase2 = lightRng.uniform(0.0, 2.0 * M_PI);

    c.frames.resize(static_cast<size_t>(n));
    for (int k = 0; k < n; ++k) {
        FrameTruth& f = c.frames[static_cast<size_t>(k)];
        f.params.open = mouth.open[static_cast<size_t>(k)];
        f.params.width = mouth.width[static_cast<size_t>(k)];
        f.params.round = mouth.round[static_cast<size_t>(k)];
        f.params.eyeClose[0] = f.params.eyeClose[1] = blinks[static_cast<size_t>(k)];
        f.params.browRaise[0] = brows[static_cast<size_t>(k)][0];
        f.params.browRaise[1] = brows[static_cast<size_t>(k)][1];
        f.params.pose = poses[static_cast<size_t>(k)];
        f.landmarks = model_.shape(f.params);
        f.audio = feats[static_cast<size_t>(k)];
        f.jawDrop = FaceModel::jawDrop(f.params.open);
        const double t = k / opt_.fps;
        f.light.gain = gain0 + 0.03 * std::sin(2.0 * M_PI * t / period + phase);
        f.light.gradX = gx0 + 0.02 * std::sin(2.0 * M_PI * t / (1.7 * period) + phase2);
        f.light.gradY = gy0;
    }
    return c;
}

void SyntheticSpeaker::renderFrame(const SyntheticClip& clip, int k, cv::Mat& out)
{
    if (k < 0 || k >= static_cast<int>(clip.frames.size()))
        throw InvalidArgument("frame " + std::to_string(k) + " is outside clip '" + clip.id + "' (" +
                              std::to_string(clip.frames.size()) + " frames).");
    const FrameTruth& f = clip.frames[static_cast<size_t>(k)];
    renderer_.render(f.landmarks, f.params.pose, f.light, mixSeed(clip.seed, 0x40000 + static_cast<std::uint64_t>(k)), out);
}

LandmarkTrack SyntheticSpeaker::truthTrack(const SyntheticClip& clip, const std::string& clipFile) const
{
    LandmarkTrack t;
    t.clip = clipFile;
    t.width = opt_.render.width;
    t.height = opt_.render.height;
    t.fpsNum = static_cast<int>(std::lround(opt_.fps));
    t.fpsDen = 1;
    for (size_t k = 0; k < clip.frames.size(); ++k) {
        LandmarkFrame f;
        f.index = static_cast<int>(k);
        f.time = k / opt_.fps;
        f.confidence = 1.0;
        f.method = "truth";
        f.points = clip.frames[k].landmarks;
        t.frames.push_back(f);
    }
    return t;
}

std::string SyntheticSpeaker::paramsCsv(const SyntheticClip& clip, double fps)
{
    std::ostringstream o;
    o << "frame,time,open,width,round,jaw_drop_px,eye_close_l,eye_close_r,brow_raise_l,brow_raise_r,"
         "tx_px,ty_px,rot_deg,light_gain,light_grad_x,light_grad_y,loudness_db,centroid_hz,low_ratio\n";
    char line[512];
    for (size_t k = 0; k < clip.frames.size(); ++k) {
        const FrameTruth& f = clip.frames[k];
        const FaceParams& p = f.params;
        std::snprintf(line, sizeof line,
                      "%zu,%.4f,%.6f,%.6f,%.6f,%.4f,%.6f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%.3f,%.2f,%.5f\n", k,
                      k / fps, p.open, p.width, p.round, f.jawDrop, p.eyeClose[0], p.eyeClose[1], p.browRaise[0],
                      p.browRaise[1], p.pose.tx, p.pose.ty, p.pose.rotDeg, f.light.gain, f.light.gradX, f.light.gradY,
                      f.audio.loudnessDb, f.audio.centroidHz, f.audio.lowRatio);
        o << line;
    }
    return o.str();
}

}  // namespace hf::synthetic
