// hierface mcgurk stimuli --model M --corpus DIR -o DIR: the McGurk test's
// clips (docs/mcgurk.md "Making the stimuli"). The words are found in the
// corpus's word alignments and cut as lib/eval plans (mcgurk_stimuli.hpp);
// a real clip is the video word's footage with the audio word's sound, a
// synthetic one the model's re-dub of the video word's sentence (driven by
// its own speech) cut the same way, with the same sound; each at every size.
// Writes the clips, manifest.json + manifest.js, the tuple table and the web
// runner into the folder.
#include "commands.hpp"
#include "common_options.hpp"
#include "mcgurk_clips.hpp"
#include "audio_input.hpp"
#include "resources.hpp"
#include "video_output.hpp"

#include "hierface/core/corpus.hpp"
#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/core/word_alignment.hpp"
#include "hierface/eval/mcgurk.hpp"
#include "hierface/eval/mcgurk_stimuli.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/gst/redub_job.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

namespace fsys = std::filesystem;

namespace hf::cli {

using namespace eval::mcgurk;

namespace {

// The sound of every clip: mono at 48 kHz, what browsers play natively.
constexpr int kAudioRate = 48000;

// The corpus's clips in the order words are looked for: --ids FILE in its
// order; else the test split first (sentences the model was not trained on,
// so the synthetic clips show synthesis, not recall), then the others by id.
std::vector<ClipEntry> sentenceOrder(const std::string& corpus, const std::string& ids)
{
    if (!ids.empty()) return findClips(corpus, ids);
    std::vector<ClipEntry> all = findClips(corpus);
    const std::string test = corpus + "/splits/test.txt";
    if (!fsys::is_regular_file(test) || readIdList(test).empty()) return all;
    std::vector<ClipEntry> ordered = findClips(corpus, test);
    std::set<std::string> seen;
    for (const ClipEntry& c : ordered) seen.insert(c.id);
    for (const ClipEntry& c : all)
        if (!seen.count(c.id)) ordered.push_back(c);
    return ordered;
}

std::string spokenText(const std::vector<WordSegment>& words)
{
    std::string text;
    for (const WordSegment& w : words)
        if (w.word != "sil" && w.word != "sp") text += (text.empty() ? "" : " ") + w.word;
    return text;
}

void copyInto(const std::string& from, const std::string& dir)
{
    std::error_code ec;
    fsys::copy_file(from, dir + "/" + fsys::path(from).filename().string(), fsys::copy_options::overwrite_existing, ec);
    if (ec) throw IoError(dir + ": cannot copy " + from + " into it (" + ec.message() + ").");
}

struct Inputs {
    std::map<std::string, ClipEntry> clips;                  // by id
    std::map<std::string, std::vector<WordSegment>> words;   // by id
    std::map<std::string, std::vector<float>> audio;         // by id, at kAudioRate, read on first use
    const std::vector<float>& audioOf(const std::string& id)
    {
        auto it = audio.find(id);
        if (it == audio.end()) it = audio.emplace(id, gst::readAudio(clips.at(id).videoPath, kAudioRate)).first;
        return it->second;
    }
};

struct McgurkStimuliOptions {
    std::string model, corpus, out, tuples, ids, sizes = "72x75,361x289,720x576", title = "Listening test";
    CutOptions cut;
    double fade = 0.1;
    LandmarkInput landmarks;
    int quality = kDefaultVideoQuantizer;
    bool turing = false;
};

void declare(CLI::App& app, McgurkStimuliOptions& o)
{
    option(app, "--model", o.model, "MODEL", "speaker model with /speech and /synth (hierface build, hierface synth)")
        ->required();
    option(app, "--corpus", o.corpus, "DIR", "corpus folder with clips and their GRID word alignments")->required();
    addOut(app, o.out, "DIR", "output folder")->required();
    option(app, "--tuples", o.tuples, "FILE", "tuple table (default: the shipped grid-letters.tsv)");
    option(app, "--ids", o.ids, "FILE", "only these corpus ids, in this order (one per line)");
    option(app, "--sizes", o.sizes, "LIST", "clip sizes");
    option(app, "--pad", o.cut.pad, "S", "seconds of video before and after the words")->check(atLeast(0));
    option(app, "--fade", o.fade, "S", "seconds of video fade from and to black at each end")->check(atLeast(0));
    option(app, "--audio-fade", o.cut.audioFade, "S", "seconds of sound fade at each end of the audio word")->check(atLeast(0));
    addLandmarkInput(app, o.landmarks, "DIR",
                     "landmark files <id>.landmarks of the corpus (default: hierface track's cache, else dlib)",
                     "dlib 68-point shape predictor");
    addQuality(app, o.quality, "x264 constant quantiser, 0-50");
    option(app, "--title", o.title, "TEXT", "the test's title on the page");
    flag(app, "--turing", o.turing,
         "add the Turing block: each re-dubbed sentence whole, real and synthetic, at the largest size");
}

}  // namespace

int runMcgurkStimuli(int argc, char** argv)
{
    McgurkStimuliOptions o;
    Parser p("mcgurk stimuli", "--model MODEL --corpus DIR -o DIR [options]",
             "Makes the McGurk test's clips (docs/mcgurk.md). Each tuple word is taken from the first corpus\n"
             "sentence whose word alignment (<id>.align) holds it (letter names as GRID's letters: \"bee\" = b),\n"
             "looking in --ids FILE's order, else the test split (splits/test.txt) first and then the other clips\n"
             "by id. A REAL clip shows the video word's footage with --pad seconds of context, fading from and to\n"
             "black, and plays only the audio word (aligned at the video word's onset, --audio-fade ramps); a\n"
             "SYNTHETIC clip is cut the same way from the model's re-dub of the video word's sentence, driven by\n"
             "that sentence's own speech. Each is written at every --sizes size (odd sides are padded to even by\n"
             "repeating the last row or column: H.264 4:2:0). Practice tuples get one real clip at the largest\n"
             "size. The folder gets clips/, sentences/ (the re-dubbed sentences), manifest.json, manifest.js,\n"
             "the tuple table and the web runner (index.html): open it, or hierface mcgurk serve DIR.");
    if (!p.parse(argc, argv, o)) return 0;
    const std::vector<StimulusSize> sizes = parseStimulusSizes(o.sizes, "sizes");
    const CutOptions cut = o.cut;
    const double fade = o.fade;
    const int quality = o.quality;
    const auto t0 = std::chrono::steady_clock::now();

    // Plan first: a word missing from the corpus is reported before any work.
    const std::string tuplesPath =
        !o.tuples.empty() ? o.tuples : findResourceDir("data/mcgurk", "mcgurk") + "/grid-letters.tsv";
    const TupleTable table = loadTuples(tuplesPath);
    Inputs in;
    std::vector<SentenceWords> sentences;
    for (const ClipEntry& c : sentenceOrder(o.corpus, o.ids)) {
        if (c.alignPath.empty()) continue;
        in.clips[c.id] = c;
        in.words[c.id] = readWordAlignment(c.alignPath);
        sentences.push_back({c.id, in.words[c.id], 0.0});
    }
    if (sentences.empty()) throw DataError(o.corpus + ": no clip has a word alignment (<id>.align).");
    const std::vector<TupleCut> cuts = planStimuli(table, sentences, cut);
    const gst::RedubModel model = [&] {
        try {
            return gst::loadRedubModel(o.model);
        } catch (const FormatError& e) {
            std::string why = e.what();
            if (!why.empty() && why.back() == '.') why.pop_back();
            throw FormatError(why + "; the synthetic clips need a model with /speech and /synth (hierface build "
                                    "trains both, hierface synth adds /synth).");
        }
    }();

    const std::string& out = o.out;
    for (const char* sub : {"clips", "sentences"}) {
        std::error_code ec;
        fsys::create_directories(out + "/" + sub, ec);
        if (ec || !isWritableDir(out + "/" + sub)) throw IoError(out + ": cannot create or write the output folder.");
    }
    std::set<std::string> printed;
    for (const TupleCut& c : cuts)
        for (const WordSpan* w : {&c.video, &c.audio})
            if (printed.insert(w->word).second)
                std::printf("word '%s': %s, '%s' at %.2f-%.2f s\n", w->word.c_str(), w->sentence.c_str(),
                            w->token.c_str(), w->start, w->end);

    // One re-dub per video sentence, by its own speech: the whole sentence,
    // so the synthesis sees the word in its context as the real face did.
    gst::RedubOptions ro;
    ro.quality = quality;
    ro.predictor = o.landmarks.predictor;
    std::map<std::string, std::string> redubbed;  // sentence id -> re-dub
    for (const TupleCut& c : cuts) {
        const ClipEntry& clip = in.clips.at(c.video.sentence);
        if (redubbed.count(clip.id)) continue;
        const std::string path = out + "/sentences/" + clip.id + "-synthetic.mp4";
        const gst::RedubSources sources{
            [&](const gst::RedubJob& j) {
                return double(readSpeech(j.speech, model.speech.mfccOptions().sampleRate, "mcgurk stimuli").size()) /
                       model.speech.mfccOptions().sampleRate;
            },
            [&](const gst::RedubJob&) { return gst::BackgroundTrack{clipLandmarks(clip, o.landmarks.landmarks, ro.predictor), {}}; }};
        const gst::RedubResult r = gst::redub(model, {clip.videoPath, clip.videoPath, path, ""}, sources, ro);
        for (const std::string& w : r.warnings) std::fprintf(stderr, "hierface mcgurk stimuli: warning: %s\n", w.c_str());
        std::printf("re-dubbed %s by its own speech: %ld frames in %.1f s -> %s\n", clip.id.c_str(), r.frames,
                    r.wallSeconds, path.c_str());
        redubbed[clip.id] = path;
    }

    Manifest manifest;
    manifest.title = o.title;
    manifest.tuples = fsys::path(tuplesPath).filename().string();
    int clips = 0;
    for (const TupleCut& c : cuts) {
        const Tuple& tuple = *table.find(c.tuple);
        for (VideoType type : {VideoType::Real, VideoType::Synthetic}) {
            if (tuple.practice && type == VideoType::Synthetic) continue;
            const std::string video = type == VideoType::Real ? in.clips.at(c.video.sentence).videoPath
                                                              : redubbed.at(c.video.sentence);
            const Footage footage = readFootage(video, c.cutStart, c.cutEnd);
            const std::vector<float> sound = dubbedAudio(c, cut, in.audioOf(c.audio.sentence), kAudioRate,
                                                         double(footage.frames.size()) / footage.fps.value());
            std::vector<StimulusSize> these = sizes;
            if (tuple.practice) these = {sizes.back()};
            auto fileOf = [&](const StimulusSize& s) {
                return "clips/" + c.tuple + "-" + toString(type) + "-" + s.label + ".mp4";
            };
            writeStimulusClips(footage, sound, kAudioRate, these, fade, quality,
                               [&](const StimulusSize& s) { return out + "/" + fileOf(s); });
            for (const StimulusSize& s : these) {
                Stimulus st;
                st.id = c.tuple + "/" + toString(type) + "/" + s.label;
                st.tuple = c.tuple;
                st.type = type;
                st.size = s.label;
                st.file = fileOf(s);
                st.practice = tuple.practice;
                manifest.stimuli.push_back(st);
                ++clips;
            }
        }
    }
    if (o.turing) {
        // The whole sentences: does the re-dub pass for real footage?
        const StimulusSize& s = sizes.back();
        for (const auto& [id, synthetic] : redubbed)
            for (VideoType type : {VideoType::Real, VideoType::Synthetic}) {
                const std::string video = type == VideoType::Real ? in.clips.at(id).videoPath : synthetic;
                Footage footage = readFootage(video, 0.0, 1e9);
                std::vector<float> sound = in.audioOf(id);
                sound.resize(size_t(double(footage.frames.size()) / footage.fps.value() * kAudioRate), 0.0f);
                const std::string file = "clips/turing-" + id + "-" + toString(type) + "-" + s.label + ".mp4";
                writeStimulusClips(footage, sound, kAudioRate, {s}, fade, quality,
                                   [&](const StimulusSize&) { return out + "/" + file; });
                Stimulus st;
                st.id = "turing/" + id + "/" + toString(type);
                st.block = Block::Turing;
                st.type = type;
                st.size = s.label;
                st.file = file;
                st.sentence = spokenText(in.words.at(id));
                manifest.stimuli.push_back(st);
                ++clips;
            }
    }
    checkManifest(manifest, table);
    writeTextAtomically(out + "/manifest.json", manifestJson(manifest));
    writeTextAtomically(out + "/manifest.js", manifestScript(manifest));
    copyInto(tuplesPath, out);
    const std::string web = findResourceDir("web/mcgurk", "web/mcgurk");
    for (const char* f : {"index.html", "mcgurk.js", "mcgurk.css"}) copyInto(web + "/" + f, out);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("mcgurk stimuli: %d clips of %zu tuples at %zu sizes in %.1f s -> %s/index.html\n", clips, cuts.size(),
                sizes.size(), wall, out.c_str());
    return 0;
}

}  // namespace hf::cli
