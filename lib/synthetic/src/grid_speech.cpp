#include "hierface/synthetic/grid_speech.hpp"

#include "hierface/core/error.hpp"
#include "hierface/audio/resample.hpp"

#include <sndfile.h>
#include <sys/wait.h>
#include <unistd.h>
#include <fcntl.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

namespace hf::synthetic {

namespace {

const std::vector<std::string> kCommands = {"bin", "lay", "place", "set"};
const std::vector<std::string> kColours = {"blue", "green", "red", "white"};
const std::vector<std::string> kPrepositions = {"at", "by", "in", "with"};
const std::vector<std::string> kDigits = {"zero", "one", "two", "three", "four",
                                          "five", "six", "seven", "eight", "nine"};
const std::vector<std::string> kAdverbs = {"again", "now", "please", "soon"};

const std::vector<std::string>& letters()
{
    static const std::vector<std::string> l = [] {
        std::vector<std::string> v;
        for (char c = 'a'; c <= 'z'; ++c)
            if (c != 'w') v.emplace_back(1, c);
        return v;
    }();
    return l;
}

const std::string& pick(const std::vector<std::string>& v, Rng& rng)
{
    return v[static_cast<size_t>(rng.below(static_cast<int>(v.size())))];
}

std::string byInitial(const std::vector<std::string>& v, char c, const std::string& id, const char* what)
{
    for (const auto& w : v)
        if (w[0] == c) return w;
    throw InvalidArgument("clip id '" + id + "' is not a GRID sentence: '" + std::string(1, c) + "' is no " + what + ".");
}

std::vector<float> readWav(const std::string& path, int* rate)
{
    SF_INFO info{};
    SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
    if (!f) throw IoError(path + ": cannot read the WAV espeak-ng wrote: " + sf_strerror(nullptr));
    std::vector<float> inter(static_cast<size_t>(info.frames) * info.channels);
    const sf_count_t got = sf_readf_float(f, inter.data(), info.frames);
    sf_close(f);
    std::vector<float> mono(static_cast<size_t>(got));
    for (sf_count_t i = 0; i < got; ++i) {
        float s = 0.0f;
        for (int c = 0; c < info.channels; ++c) s += inter[static_cast<size_t>(i * info.channels + c)];
        mono[static_cast<size_t>(i)] = s / info.channels;
    }
    *rate = info.samplerate;
    return mono;
}

// Cuts leading/trailing silence (40 dB below the word's peak) with a
// little margin so plosive bursts and releases survive, and fades the cut
// ends over 2 ms so joins never click.
std::vector<float> trimWord(const std::vector<float>& x, int rate)
{
    float peak = 0.0f;
    for (float v : x) peak = std::max(peak, std::abs(v));
    if (peak <= 0.0f) return {};
    const float thr = peak * 0.01f;
    long first = 0, last = static_cast<long>(x.size()) - 1;
    while (first < last && std::abs(x[static_cast<size_t>(first)]) < thr) ++first;
    while (last > first && std::abs(x[static_cast<size_t>(last)]) < thr) --last;
    first = std::max(0L, first - rate / 200);
    last = std::min(static_cast<long>(x.size()) - 1, last + rate * 15 / 1000);
    std::vector<float> y(x.begin() + first, x.begin() + last + 1);
    const int fade = std::min(static_cast<int>(y.size() / 2), rate / 500);
    for (int i = 0; i < fade; ++i) {
        const float g = 0.5f - 0.5f * std::cos(static_cast<float>(M_PI) * (i + 0.5f) / fade);
        y[static_cast<size_t>(i)] *= g;
        y[y.size() - 1 - static_cast<size_t>(i)] *= g;
    }
    return y;
}

}  // namespace

std::string GridSentence::id() const
{
    std::string id;
    id += words[0][0];
    id += words[1][0];
    id += words[2][0];
    id += words[3];
    const auto d = std::find(kDigits.begin(), kDigits.end(), words[4]);
    id += static_cast<char>('0' + (d - kDigits.begin()));
    id += words[5][0];
    return id;
}

std::string GridSentence::text() const
{
    std::string t;
    for (const auto& w : words) t += (t.empty() ? "" : " ") + w;
    return t;
}

GridSentence randomSentence(Rng& rng)
{
    GridSentence s;
    s.words = {pick(kCommands, rng), pick(kColours, rng), pick(kPrepositions, rng),
               pick(letters(), rng), pick(kDigits, rng), pick(kAdverbs, rng)};
    return s;
}

GridSentence sentenceFromId(const std::string& id)
{
    if (id.size() != 6) throw InvalidArgument("clip id '" + id + "' is not a GRID sentence: it must have 6 characters.");
    GridSentence s;
    s.words[0] = byInitial(kCommands, id[0], id, "command");
    s.words[1] = byInitial(kColours, id[1], id, "colour");
    s.words[2] = byInitial(kPrepositions, id[2], id, "preposition");
    if (id[3] < 'a' || id[3] > 'z' || id[3] == 'w')
        throw InvalidArgument("clip id '" + id + "' is not a GRID sentence: '" + std::string(1, id[3]) + "' is no letter.");
    s.words[3] = std::string(1, id[3]);
    if (id[4] < '0' || id[4] > '9')
        throw InvalidArgument("clip id '" + id + "' is not a GRID sentence: '" + std::string(1, id[4]) + "' is no digit.");
    s.words[4] = kDigits[static_cast<size_t>(id[4] - '0')];
    s.words[5] = byInitial(kAdverbs, id[5], id, "adverb");
    return s;
}

std::string formatAlign(const std::vector<AlignSegment>& segments)
{
    std::ostringstream o;
    for (const auto& s : segments) o << s.start << ' ' << s.end << ' ' << s.word << '\n';
    return o.str();
}

std::string Espeak::findExecutable()
{
    const char* path = std::getenv("PATH");
    std::istringstream dirs(path ? path : "/usr/bin:/bin");
    std::string d;
    while (std::getline(dirs, d, ':')) {
        if (d.empty()) continue;
        const std::string f = d + "/espeak-ng";
        if (::access(f.c_str(), X_OK) == 0) return f;
    }
    return {};
}

Espeak::Espeak(std::string voice) : exe_(findExecutable()), voice_(std::move(voice))
{
    if (exe_.empty())
        throw IoError("espeak-ng was not found on PATH; install it (Debian package espeak-ng, see "
                      "scripts/install-deps.sh) to generate synthetic speech.");
    std::string tmpl = (std::filesystem::temp_directory_path() / "hierface-espeak-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw IoError("cannot create a temporary folder for espeak-ng: " + std::string(std::strerror(errno)) + ".");
    tmpDir_ = tmpl;
}

Espeak::~Espeak()
{
    std::error_code ec;
    std::filesystem::remove_all(tmpDir_, ec);
}

const std::vector<float>& Espeak::speak(const std::string& text, int speedWpm, int pitch, int* rate)
{
    const auto key = std::make_tuple(text, speedWpm, pitch);
    auto it = cache_.find(key);
    if (it == cache_.end()) {
        const std::string out = tmpDir_ + "/word.wav";
        const std::string speed = std::to_string(speedWpm), pit = std::to_string(pitch);
        std::vector<const char*> argv = {exe_.c_str(), "-v", voice_.c_str(), "-s", speed.c_str(), "-p", pit.c_str(),
                                         "-w", out.c_str(), "--", text.c_str(), nullptr};
        const pid_t pid = ::fork();
        if (pid < 0) throw IoError("cannot start espeak-ng: " + std::string(std::strerror(errno)) + ".");
        if (pid == 0) {
            const int devnull = ::open("/dev/null", O_WRONLY);
            if (devnull >= 0) {
                ::dup2(devnull, 1);
                ::dup2(devnull, 2);
            }
            ::execv(exe_.c_str(), const_cast<char* const*>(argv.data()));
            ::_exit(127);
        }
        int status = 0;
        while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
        }
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
            throw IoError("espeak-ng failed to speak '" + text + "' (voice " + voice_ + ", exit status " +
                          std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ").");
        int r = 0;
        std::vector<float> samples = readWav(out, &r);
        std::filesystem::remove(out);
        it = cache_.emplace(key, std::make_pair(r, std::move(samples))).first;
    }
    *rate = it->second.first;
    return it->second.second;
}

Utterance speakSentence(const GridSentence& s, Espeak& espeak, const UtteranceOptions& o, Rng& rng)
{
    const int rate = o.sampleRate;
    if (rate <= 0 || o.duration <= 0.0) throw InvalidArgument("utterance needs a positive sample rate and duration.");
    // The boundary grid: the shortest of 10/20/40 ms that is a whole number
    // of samples and of 1/25000 s units.
    long gridSamples = 0, gridUnits = 0;
    for (int ms : {10, 20, 40}) {
        if ((static_cast<long>(rate) * ms) % 1000 == 0) {
            gridSamples = static_cast<long>(rate) * ms / 1000;
            gridUnits = 25L * ms;
            break;
        }
    }
    if (!gridSamples)
        throw InvalidArgument("sample rate " + std::to_string(rate) + " Hz has no whole-sample 10/20/40 ms grid for exact alignments.");
    const long totalGrid = std::lround(o.duration * 1000.0 / (gridUnits / 25.0));
    const auto toGrid = [&](double seconds) { return std::lround(seconds * rate / gridSamples); };

    long lead = toGrid(rng.uniform(o.minLeadSilence, o.maxLeadSilence));
    const long minLead = toGrid(o.minLeadSilence), minTrail = std::max(1L, toGrid(o.minTrailSilence));
    std::array<long, 5> pause{};
    for (auto& p : pause) p = rng.chance(0.35) ? toGrid(rng.uniform(0.03, 0.1)) : 0;
    std::array<double, 6> gainDb{};
    for (auto& g : gainDb) g = rng.uniform(-2.0, 2.0);
    int speed = o.speedWpm + 10 * (rng.below(5) - 2);

    std::array<std::vector<float>, 6> words;
    std::array<long, 6> wordGrid{};
    while (true) {
        long speech = 0;
        for (size_t i = 0; i < 6; ++i) {
            int srcRate = 0;
            const std::vector<float>& raw = espeak.speak(s.words[i], speed, o.pitch, &srcRate);
            words[i] = trimWord(audio::resample(raw, srcRate, rate), rate);
            if (words[i].empty())
                throw DataError("espeak-ng produced silence for the word '" + s.words[i] + "'.");
            wordGrid[i] = (static_cast<long>(words[i].size()) + gridSamples - 1) / gridSamples;
            words[i].resize(static_cast<size_t>(wordGrid[i] * gridSamples), 0.0f);
            speech += wordGrid[i];
        }
        for (long p : pause) speech += p;
        const long room = totalGrid - minTrail;
        if (lead + speech <= room) break;
        if (minLead + speech <= room) {
            lead = room - speech;
            break;
        }
        const double factor = static_cast<double>(speech) / std::max(1L, room - minLead);
        speed = static_cast<int>(std::ceil(speed * factor * 1.03 / 10.0)) * 10;
        if (speed > 450)
            throw DataError("the sentence '" + s.text() + "' does not fit into " + std::to_string(o.duration) +
                            " s even at 450 words per minute.");
    }

    Utterance u;
    u.sampleRate = rate;
    u.speedWpm = speed;
    u.audio.assign(static_cast<size_t>(totalGrid * gridSamples), 0.0f);
    long at = lead;
    u.align.push_back({0, lead * gridUnits, "sil"});
    for (size_t i = 0; i < 6; ++i) {
        const float g = static_cast<float>(std::pow(10.0, gainDb[i] / 20.0));
        const size_t off = static_cast<size_t>(at * gridSamples);
        for (size_t j = 0; j < words[i].size(); ++j) u.audio[off + j] = g * words[i][j];
        u.align.push_back({at * gridUnits, (at + wordGrid[i]) * gridUnits, s.words[i]});
        at += wordGrid[i];
        if (i < 5 && pause[i] > 0) {
            u.align.push_back({at * gridUnits, (at + pause[i]) * gridUnits, "sp"});
            at += pause[i];
        }
    }
    u.align.push_back({at * gridUnits, totalGrid * gridUnits, "sil"});

    // Level: the loudest 40 ms window to o.peakDb.
    const size_t win = static_cast<size_t>(rate / 25);
    double loudest = 0.0;
    for (size_t i = 0; i + win <= u.audio.size(); i += win / 2) {
        double e = 0.0;
        for (size_t j = i; j < i + win; ++j) e += static_cast<double>(u.audio[j]) * u.audio[j];
        loudest = std::max(loudest, e / win);
    }
    if (loudest > 0.0) {
        const float g = static_cast<float>(std::pow(10.0, o.peakDb / 20.0) / std::sqrt(loudest));
        for (float& v : u.audio) v = std::max(-1.0f, std::min(1.0f, v * g));
    }
    return u;
}

}  // namespace hf::synthetic
