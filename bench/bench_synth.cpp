// Speed of speech → appearance parameters on one core (issue 11 target:
// ≥ 100× real time): the speech features of the clips given (MFCC + the
// model's CMN, computed once, not timed) through the Synthesiser for each
// method — nn (k-NN regression), hmcm with the thesis search, hmcm with
// the Viterbi search, sam — timed in this thread's CPU time (on a shared
// machine it, not the wall clock, says what the code costs).
//
//   meson setup --buildtype=release build-rel && meson compile -C build-rel bench/bench_synth
//   taskset -c 0 build-rel/bench/bench_synth MODEL CLIP|AUDIO... [--repeat N] [--dump PREFIX]
// (--dump writes each method's parameters of all clips, row by row, as raw
// doubles to PREFIX<method>.f64: to compare two builds' results exactly.)
// (bench/synth_speed.sh picks the GRID model and clips, or builds the
// synthetic speaker's model when GRID is absent.)
#include "hierface/audio/audio_file.hpp"
#include "hierface/audio/speech_pca.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/speech2face/synth_model.hpp"
#include "hierface/speech2face/synthesiser.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include <time.h>

namespace {

double cpuSeconds()
{
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::vector<float> samplesOf(const std::string& path, int rate)
{
    if (hf::audio::isReadableAudioFile(path)) return hf::audio::readAudioFile(path, rate);
    return hf::gst::readAudio(path, rate, nullptr);
}

struct Config {
    const char* name;
    hf::speech2face::Method method;
    hf::speech2face::TrellisSearch search;
};

}  // namespace

int main(int argc, char** argv)
{
    if (argc < 3) {
        std::fprintf(stderr, "usage: bench_synth MODEL CLIP|AUDIO... [--repeat N]\n");
        return 2;
    }
    int repeat = 1;
    std::string dump;
    std::vector<std::string> inputs;
    for (int a = 2; a < argc; ++a) {
        if (!std::strcmp(argv[a], "--repeat") && a + 1 < argc) {
            repeat = std::max(1, std::atoi(argv[++a]));
            continue;
        }
        if (!std::strcmp(argv[a], "--dump") && a + 1 < argc) {
            dump = argv[++a];
            continue;
        }
        inputs.emplace_back(argv[a]);
    }
    try {
        const hf::io::ModelReader reader(argv[1]);
        const hf::audio::SpeechModel speech = hf::audio::SpeechModel::load(reader);
        const hf::speech2face::SynthModel synth = hf::speech2face::SynthModel::load(reader, speech);
        std::vector<Eigen::MatrixXf> features;
        long frames = 0;
        for (const auto& path : inputs) {
            features.push_back(speech.features(samplesOf(path, speech.mfccOptions().sampleRate)));
            frames += features.back().rows();
        }
        const double rate = 1000.0 / speech.mfccOptions().frameShiftMs;
        const double audioSeconds = frames / rate * repeat;
        std::printf("model %s: %d speech dims x %d context frames each side, %d HMCM candidates\n", argv[1],
                    speech.modes(), synth.context.frames, synth.hmcm ? synth.hmcm->candidates() : 0);
        std::printf("input: %zu clips, %ld frames, %.1f s of speech%s\n", inputs.size(), frames, audioSeconds,
                    repeat > 1 ? (" (" + std::to_string(repeat) + " passes)").c_str() : "");
        using hf::speech2face::Method;
        using hf::speech2face::TrellisSearch;
        const Config configs[] = {{"mlp", Method::Mlp, TrellisSearch::Viterbi},
                                  {"nn", Method::Nn, TrellisSearch::Viterbi},
                                  {"hmcm-thesis", Method::Hmcm, TrellisSearch::Thesis},
                                  {"hmcm-viterbi", Method::Hmcm, TrellisSearch::Viterbi},
                                  {"sam", Method::Sam, TrellisSearch::Viterbi}};
        std::printf("%-14s %10s %12s %10s\n", "method", "cpu s", "x real time", "checksum");
        for (const Config& c : configs) {
            const bool have = c.method == Method::Sam ? bool(synth.sam) : c.method == Method::Mlp ? bool(synth.mlp)
                                                                                                 : bool(synth.hmcm);
            if (!have) continue;
            hf::speech2face::SynthesisOptions o = synth.defaults;
            o.method = c.method;
            o.hmcm.search = c.search;
            const hf::speech2face::Synthesiser s(synth, speech, o);  // once per model load: not timed
            const double t0 = cpuSeconds();
            double checksum = 0;
            for (int r = 0; r < repeat; ++r)
                for (const auto& f : features) checksum += s.fromFeatures(f).sum();
            const double cpu = cpuSeconds() - t0;
            std::printf("%-14s %10.3f %12.1f %10.4g\n", c.name, cpu, audioSeconds / cpu, checksum);
            if (!dump.empty()) {
                std::ofstream out(dump + c.name + ".f64", std::ios::binary);
                for (const auto& f : features) {
                    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> p = s.fromFeatures(f);
                    out.write(reinterpret_cast<const char*>(p.data()), static_cast<std::streamsize>(p.size() * sizeof(double)));
                }
            }
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_synth: %s\n", e.what());
        return 1;
    }
    return 0;
}
