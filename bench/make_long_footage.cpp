// Long test footage from GRID clips (issue 21): the test-split clips one
// after the other, upscaled and padded to WIDTHxHEIGHT at 30 fps, as raw BGR
// frames on stdout (bench/long_footage.sh encodes them with x264 through a
// pipe, so memory stays bounded at 1080p) and their speech as a WAV file.
//
//   make_long_footage GRID_DIR WIDTHxHEIGHT VARIANT SECONDS AUDIO.wav > frames.bgr
//
// VARIANT plain: the clips only. VARIANT events adds, at fixed times (the
// script's header lists them): a head turn, a cut to other footage, a stretch
// without a face and a second, smaller face for the last third.
//
// Each clip's audio is padded with silence (or cut) to its video's length
// first: GRID's audio is about 20 ms shorter than its video, so clips joined
// as they are drift 0.4 s a minute. Frames the decoder could not decode (the
// grey lead-in of bbizzn) are replaced by the clip's first good frame, so the
// footage has a face wherever the source had one.
#include "hierface/core/error.hpp"
#include "hierface/gst/media_reader.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace {

constexpr int kFps = 30;
constexpr int kRate = 48000;

struct Clip {
    std::vector<cv::Mat> frames;  // source frames, decodable ones only substituted
    double fps = 25;
    std::vector<float> audio;     // kRate, exactly frames / fps long
};

std::vector<std::string> ids(const std::string& grid, const std::string& split)
{
    std::ifstream in(grid + "/splits/" + split + ".txt");
    std::vector<std::string> out;
    for (std::string s; in >> s;)
        if (s[0] != '#') out.push_back(s);
    if (out.empty()) throw hf::IoError(grid + "/splits/" + split + ".txt lists no clips.");
    return out;
}

Clip readClip(const std::string& path)
{
    Clip c;
    hf::gst::VideoReader r(path);
    c.fps = r.fps() > 0 ? r.fps() : 25.0;
    cv::Mat f;
    double pts = 0;
    std::vector<bool> bad;
    while (r.next(f, pts)) {
        c.frames.push_back(f.clone());
        bad.push_back(r.lastFrameCorrupted());
    }
    size_t good = 0;
    while (good < bad.size() && bad[good]) ++good;
    // KEEP_CONCEALED=1 keeps them, as some decoders (and the footage) do.
    const char* keep = std::getenv("KEEP_CONCEALED");
    if (!(keep && *keep == '1'))
        for (size_t k = 0; k < good && good < bad.size(); ++k) c.frames[k] = c.frames[good].clone();
    c.audio = hf::gst::readAudio(path, kRate);
    c.audio.resize(size_t(std::lround(c.frames.size() / c.fps * kRate)), 0.0f);  // pad to the video's length
    return c;
}

// The source frame scaled to the canvas height, centred on a black canvas.
void place(const cv::Mat& src, cv::Mat& canvas)
{
    const double s = double(canvas.rows) / src.rows;
    const int w = int(std::lround(src.cols * s));
    canvas.setTo(cv::Scalar::all(0));
    cv::Mat scaled;
    cv::resize(src, scaled, cv::Size(w, canvas.rows), 0, 0, cv::INTER_CUBIC);
    const int x0 = (canvas.cols - w) / 2;
    const cv::Rect from(std::max(0, -x0), 0, std::min(w, canvas.cols), canvas.rows);
    scaled(from).copyTo(canvas(cv::Rect(std::max(0, x0), 0, from.width, from.height)));
}

// A yaw turn of `deg` degrees about the face centre, as a 2D warp: the face
// is foreshortened horizontally (cos yaw) and its middle (the nose) is
// pushed sideways against its outline (sin yaw), the 2D signature of a head
// turning away from the camera.
void turn(cv::Mat& frame, double deg)
{
    if (std::abs(deg) < 0.5) return;
    const double yaw = deg * M_PI / 180.0;
    const double cx = frame.cols * 0.5, cy = frame.rows * 0.47;
    const double faceW = frame.rows * 0.38;  // GRID: the face is about 110 of 288 rows wide
    const double sigma = 0.3 * faceW, push = 0.22 * faceW * std::sin(yaw);
    cv::Mat mapX(frame.size(), CV_32F), mapY(frame.size(), CV_32F);
    for (int y = 0; y < frame.rows; ++y)
        for (int x = 0; x < frame.cols; ++x) {
            const double dx = x - cx, dy = y - cy;
            const double bump = push * std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
            mapX.at<float>(y, x) = float(cx + (dx - bump) / std::cos(yaw));
            mapY.at<float>(y, x) = float(y);
        }
    cv::Mat out;
    cv::remap(frame, out, mapX, mapY, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    frame = out;
}

void colourBars(cv::Mat& frame, int k)
{
    static const cv::Scalar bars[] = {{255, 255, 255}, {0, 255, 255}, {255, 255, 0}, {0, 255, 0},
                                      {255, 0, 255},   {0, 0, 255},   {255, 0, 0}};
    const int n = 7, w = frame.cols / n;
    for (int i = 0; i < n; ++i) frame(cv::Rect(i * w, 0, i == n - 1 ? frame.cols - i * w : w, frame.rows)) = bars[i];
    cv::rectangle(frame, cv::Rect((k * 8) % frame.cols, frame.rows * 3 / 4, 40, 40), cv::Scalar(0, 0, 0), cv::FILLED);
}

void writeWav(const std::string& path, const std::vector<float>& a)
{
    std::ofstream out(path, std::ios::binary);
    auto u32 = [&](std::uint32_t v) { out.write(reinterpret_cast<const char*>(&v), 4); };
    auto u16 = [&](std::uint16_t v) { out.write(reinterpret_cast<const char*>(&v), 2); };
    const std::uint32_t bytes = std::uint32_t(a.size() * 2);
    out.write("RIFF", 4), u32(36 + bytes), out.write("WAVEfmt ", 8), u32(16), u16(1), u16(1), u32(kRate),
        u32(kRate * 2), u16(2), u16(16), out.write("data", 4), u32(bytes);
    for (float v : a) {
        const auto s = std::int16_t(std::lround(std::clamp(v, -1.0f, 1.0f) * 32767.0f));
        out.write(reinterpret_cast<const char*>(&s), 2);
    }
    if (!out) throw hf::IoError(path + " cannot be written.");
}

}  // namespace

int main(int argc, char** argv)
try {
    if (argc != 6) {
        std::fprintf(stderr, "usage: make_long_footage GRID_DIR WIDTHxHEIGHT plain|events SECONDS AUDIO.wav > frames.bgr\n");
        return 2;
    }
    const std::string grid = argv[1], variant = argv[3], wav = argv[5];
    int W = 0, H = 0;
    if (std::sscanf(argv[2], "%dx%d", &W, &H) != 2 || W <= 0 || H <= 0) throw hf::InvalidArgument("bad size");
    if (variant != "plain" && variant != "events") throw hf::InvalidArgument("variant must be plain or events");
    const double seconds = std::atof(argv[4]);
    const bool events = variant == "events";
    const std::vector<std::string> test = ids(grid, "test");
    // Other footage for the cut and the second face: two training clips.
    const std::vector<std::string> train = ids(grid, "train");
    Clip other, second;
    if (events) {
        other = readClip(grid + "/video/" + train[0] + ".mpg");
        second = readClip(grid + "/video/" + train[1] + ".mpg");
    }
    const long total = std::lround(seconds * kFps);
    std::vector<float> audio;
    cv::Mat canvas(H, W, CV_8UC3), pip;
    long j = 0;
    for (size_t c = 0; j < total; c = (c + 1) % test.size()) {
        const Clip clip = readClip(grid + "/video/" + test[c] + ".mpg");
        const long n = std::lround(clip.frames.size() / clip.fps * kFps);
        long i = 0;
        for (; i < n && j < total; ++i, ++j) {
            const double t = double(j) / kFps;
            const cv::Mat& src = clip.frames[std::min(clip.frames.size() - 1, size_t(i * clip.fps / kFps + 1e-6))];
            place(src, canvas);
            if (events) {
                if (t >= 9 && t < 13) {
                    turn(canvas, 60.0 * std::sin(M_PI * (t - 9) / 4));  // out to 60° and back over 4 s
                } else if (t >= 20 && t < 23) {
                    // A cut to other footage: a training clip, mirrored, framed closer.
                    const cv::Mat& o = other.frames[size_t(j % long(other.frames.size()))];
                    cv::Mat m, big;
                    cv::flip(o, m, 1);
                    cv::resize(m, big, cv::Size(), 1.3, 1.3, cv::INTER_CUBIC);
                    place(big(cv::Rect(big.cols / 8, big.rows / 10, big.cols * 3 / 4, big.rows * 3 / 4)), canvas);
                } else if (t >= 23 && t < 24) {
                    colourBars(canvas, int(j));
                } else if (t >= 30 && t < 32) {
                    canvas.setTo(cv::Scalar::all(0));
                } else if (t >= 32 && t < 34) {
                    cv::GaussianBlur(canvas, canvas, cv::Size(0, 0), H / 30.0);
                }
                if (t >= 40) {
                    // A second face, smaller, in the top right corner (picture in picture).
                    const cv::Mat& s = second.frames[size_t(j % long(second.frames.size()))];
                    cv::resize(s, pip, cv::Size(), H / 720.0, H / 720.0, cv::INTER_AREA);
                    pip.copyTo(canvas(cv::Rect(W - pip.cols - 10, 10, pip.cols, pip.rows)));
                }
            }
            if (std::fwrite(canvas.data, 1, canvas.total() * 3, stdout) != canvas.total() * 3)
                throw hf::IoError("stdout: cannot write the frames.");
        }
        // The clip's speech for the frames shown: kRate / kFps samples each,
        // as the padded audio is exactly as long as the video.
        const size_t keep = std::min(clip.audio.size(), size_t(i) * kRate / kFps);
        audio.insert(audio.end(), clip.audio.begin(), clip.audio.begin() + long(keep));
        audio.resize(size_t(j) * kRate / kFps, 0.0f);
    }
    audio.resize(size_t(total * kRate / kFps), 0.0f);
    writeWav(wav, audio);
    std::fprintf(stderr, "make_long_footage: %ld frames %dx%d at %d fps, %s, %.2f s of audio -> %s\n", total, W, H,
                 kFps, variant.c_str(), double(audio.size()) / kRate, wav.c_str());
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "make_long_footage: %s\n", e.what());
    return 1;
}
