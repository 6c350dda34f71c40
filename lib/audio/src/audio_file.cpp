#include "hierface/audio/audio_file.hpp"

#include "hierface/audio/resample.hpp"
#include "hierface/core/error.hpp"

#include <sndfile.h>

#include <memory>
#include <string>

namespace hf::audio {

namespace {

struct SndfileCloser {
    void operator()(SNDFILE* f) const { sf_close(f); }
};
using SndfilePtr = std::unique_ptr<SNDFILE, SndfileCloser>;

SndfilePtr open(const std::string& path, SF_INFO& info)
{
    info = SF_INFO{};
    SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
    if (!f)
        throw IoError(withPath(path, std::string("cannot read audio file: ") + sf_strerror(nullptr)));
    if (info.channels < 1 || info.samplerate < 1) {
        sf_close(f);
        throw IoError(withPath(path, "audio file has no channels or no sample rate."));
    }
    return SndfilePtr(f);
}

}  // namespace

AudioFileInfo audioFileInfo(const std::string& path)
{
    SF_INFO sf;
    open(path, sf);
    return AudioFileInfo{sf.samplerate, sf.channels, static_cast<long>(sf.frames)};
}

bool isReadableAudioFile(const std::string& path)
{
    SF_INFO sf{};
    SNDFILE* f = sf_open(path.c_str(), SFM_READ, &sf);
    if (!f) return false;
    sf_close(f);
    return sf.channels >= 1 && sf.samplerate >= 1;
}

std::vector<float> readAudioFile(const std::string& path, int targetRate, AudioFileInfo* info)
{
    if (targetRate < 0)
        throw InvalidArgument("Target sample rate " + std::to_string(targetRate) +
                              " Hz for " + path + " must be positive (or 0 to keep the file's).");
    SF_INFO sf;
    SndfilePtr file = open(path, sf);
    if (info)
        *info = AudioFileInfo{sf.samplerate, sf.channels, static_cast<long>(sf.frames)};

    const int ch = sf.channels;
    std::vector<float> mono;
    if (sf.frames > 0)
        mono.reserve(static_cast<size_t>(sf.frames));
    constexpr sf_count_t kBlock = 4096;
    std::vector<float> block(size_t(kBlock) * size_t(ch));
    for (;;) {
        const sf_count_t got = sf_readf_float(file.get(), block.data(), kBlock);
        if (got < 0 || sf_error(file.get()) != SF_ERR_NO_ERROR)
            throw IoError(withPath(path, std::string("read failed: ") + sf_strerror(file.get())));
        for (sf_count_t i = 0; i < got; ++i) {
            float s = 0.0f;
            for (int c = 0; c < ch; ++c)
                s += block[size_t(i) * size_t(ch) + size_t(c)];
            mono.push_back(s / float(ch));
        }
        if (got < kBlock)
            break;
    }
    if (targetRate == 0 || targetRate == sf.samplerate)
        return mono;
    return Resampler(sf.samplerate, targetRate).process(mono);
}

}  // namespace hf::audio
