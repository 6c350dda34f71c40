// hierface eval --corpus DIR --train LIST (--test LIST | --folds N) --report DIR: the
// speech-driven synthesis evaluation (thesis §11; docs/method.md §13). The
// protocol is lib/eval's (synthesis_eval.hpp, synthesis_configs.hpp,
// cross_validation.hpp); this file reads the clips it scores (speech
// features, the real frames analysed by the model's node), trains what the
// baselines and folds need and writes the report's data (summary.json,
// trajectories.json: eval_report.hpp), then reports/eval.py makes its
// index.html and trajectory plots. --folds N cross-validates inside the
// training list (crossValidate).
#include "report_options.hpp"
#include "commands.hpp"
#include "eval_report.hpp"
#include "model_input.hpp"
#include "report_runner.hpp"
#include "synth_training.hpp"

#include "hierface/core/corpus.hpp"
#include "hierface/core/error.hpp"
#include "hierface/core/landmark_file.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/core/word_alignment.hpp"
#include "hierface/eval/cross_validation.hpp"
#include "hierface/eval/detail_meter.hpp"
#include "hierface/eval/synthesis_configs.hpp"
#include "hierface/eval/synthesis_eval.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/io/model_file.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <set>

namespace fsys = std::filesystem;

namespace hf::cli {

namespace {

// The real frames of a test clip analysed by the model's node, read as the
// model's training frames were (`sampling`).
std::vector<eval::TruthFrame> analyseClip(const ClipEntry& clip, const model::NodeModel& node,
                                          shape::Interpolation sampling, const LandmarkTrack& lm)
{
    std::vector<eval::TruthFrame> out;
    gst::VideoReader reader(clip.videoPath);
    cv::Mat bgr;
    double pts;
    size_t k = 0;
    while (reader.next(bgr, pts)) {
        eval::TruthFrame f;
        if (k < lm.frames.size() && lm.frames[k].hasFace() && lm.frames[k].points.allFinite()) {
            f.landmarks = lm.frames[k].points;
            try {
                f.analysis = node.analyse(bgr, model::extendedShape(f.landmarks), sampling);
                f.valid = true;
            } catch (const DataError&) {
                f.valid = false;  // the frame does not resemble the model: not scored
            }
        }
        out.push_back(std::move(f));
        ++k;
    }
    return out;
}

LandmarkTrack landmarksOf(const ClipEntry& clip, const std::string& dir)
{
    const std::string path = (fsys::path(dir) / (clip.id + ".landmarks")).string();
    if (!fsys::exists(path))
        throw IoError("no landmark file " + path + " for test clip " + clip.videoPath +
                      " (make them with `hierface track CLIPS --out DIR`).");
    return readLandmarkFile(path);
}

// What one evaluation needs: the appearance model, the speech model and
// /synth to evaluate, the clips the baselines learn from and the test clips.
struct EvalInputs {
    const model::SpeakerModel& model;
    const audio::SpeechModel& speech;
    const speech2face::SynthModel& synth;
    std::vector<ClipEntry> trainClips, testClips;
    std::string landmarks;
    int knn = 10;
};

// A test clip read into what the protocol scores: its speech and its real
// frames analysed by the node.
eval::EvalSentence readSentence(const ClipEntry& clip, const model::SpeakerModel& model, const model::NodeModel& node,
                                const audio::SpeechModel& speech, const std::string& landmarks)
{
    eval::EvalSentence s;
    s.id = clip.id;
    s.features = featuresOfClip(clip, speech, "eval");
    s.speech = speech.apply(s.features);
    s.truth = analyseClip(clip, node, model.sampling, landmarksOf(clip, landmarks));
    // Still stretches: GRID `sil`, 2 frames in from each edge; the words
    // for the closure and opening counts.
    s.fps = model.corpus.fps;
    if (!clip.alignPath.empty()) {
        s.words = readWordAlignment(clip.alignPath);
        s.stillFrames = eval::stillFrames(s.words, s.fps, static_cast<int>(s.truth.size()), 2);
    }
    s.truthC = eval::truthParameters(s.truth, node.appearance.modes());
    return s;
}

// Every test sentence synthesised by every configuration and baseline and
// scored against its real frames.
eval::EvalResult evaluateSentences(const EvalInputs& in)
{
    const model::SpeakerModel* model = &in.model;
    const audio::SpeechModel& speech = in.speech;
    const std::vector<ClipEntry>& trainClips = in.trainClips;
    const std::vector<int> nodes = speech2face::speechDrivenNodes(*model);
    const model::NodeModel& node = model->nodes[static_cast<size_t>(nodes.front())];

    // Training data for the baselines (speech with the model's context).
    std::vector<Eigen::MatrixXf> trainFeatures;
    auto train = trainingUtterances(*model, nodes, trainClips, speech, "eval", &trainFeatures);
    const eval::SpeechBaselines baselines(train, trainFeatures, node.appearance.modes(), eval::openingMode(node), in.knn);

    std::vector<eval::EvalSentence> sentences;
    ProgressBar bar("eval: test sentences", static_cast<long>(in.testClips.size()), "clips");
    for (const auto& clip : in.testClips) {
        sentences.push_back(readSentence(clip, *model, node, speech, in.landmarks));
        bar.update(static_cast<long>(sentences.size()), clip.id);
    }
    bar.finish("");

    const double rate = 1000.0 / speech.mfccOptions().frameShiftMs, fps = model->corpus.fps;
    const eval::ModelSynthesis methods(in.synth, speech);
    const auto configs =
        eval::standardConfigurations(methods, baselines, sentences, node.appearance.modes(), rate, fps);
    return eval::evaluate(node, configs, sentences, [](const eval::ConfigResult& r) {
        std::fprintf(stderr, "eval: %-15s %s\n", r.name.c_str(), summaryLine(r).c_str());
    });
}

// --folds N: sentence-disjoint cross-validation inside the training list.
// Fold f tests the model's training clips at positions f, f + N, f + 2N, ...
// (in the training list's order within the corpus); /synth (SAM, HMCM) and
// the k-NN and loudness baselines are retrained on the other folds' clips,
// in memory (the model file is not touched). The appearance model and
// /speech stay the ones given: they have seen every fold's frames (neither
// pairs speech with the mouth; the report says so).
int crossValidate(const ArgParser& p, const std::string& modelPath, const model::SpeakerModel& model,
                  const std::vector<ClipEntry>& trainClips, int folds, const speech2face::SynthTrainingOptions& options)
{
    if (static_cast<int>(trainClips.size()) < 2 * folds)
        throw DataError("--folds " + std::to_string(folds) + " needs at least two sentences per fold; the training list has " +
                        std::to_string(trainClips.size()) + " of the model's clips.");
    const audio::SpeechModel speech = speechModelFor(modelPath, trainClips, nullptr);
    const std::string dir = p.get("report");
    std::string table = "# Cross-validation: " + std::to_string(folds) + " folds\n\n"
                        "Sentence-disjoint folds of the training list (" + std::to_string(trainClips.size()) +
                        " sentences of model " + modelPath + "): fold f tests the sentences at positions f, f+N, f+2N, ... "
                        "Retrained per fold, on the other folds' sentences: /synth (SAM, HMCM, and with them the nn "
                        "method's candidate frames) and the k-NN and loudness baselines. Not retrained: the appearance "
                        "model and the speech PCA (/speech), which saw every fold.\n\n"
                        "| fold | test sentences | configuration | figures (means) |\n|---|---|---|---|\n";
    const std::vector<eval::Fold> split = eval::sentenceFolds(trainClips.size(), folds);
    const auto clipsAt = [&](const std::vector<size_t>& at) {
        std::vector<ClipEntry> out;
        for (const size_t i : at) out.push_back(trainClips[i]);
        return out;
    };
    const eval::EvalResult pooled = eval::crossValidate(split, [&](int f, const eval::Fold& fold) {
        const std::vector<ClipEntry> train = clipsAt(fold.train), test = clipsAt(fold.test);
        std::fprintf(stderr, "eval: fold %d/%d: %zu training sentences, %zu test sentences\n", f + 1, folds, train.size(),
                     test.size());
        const speech2face::SynthModel synth = trainSynthModelFor(model, train, speech, options, "eval");
        const eval::EvalResult r = evaluateSentences({model, speech, synth, train, test, p.get("landmarks"), p.getInt("knn")});
        writeEvalReport(r, dir + "/fold-" + std::to_string(f + 1));
        for (const auto& c : r.configs)
            table += "| " + std::to_string(f + 1) + " | " + std::to_string(test.size()) + " | " + c.name + " | " +
                     summaryLine(c) + " |\n";
        return r;
    });
    table += "\n## Pooled over the folds (" + std::to_string(pooled.ids.size()) +
             " sentences)\n\n| configuration | figures (means) |\n|---|---|\n";
    for (const auto& c : pooled.configs) {
        table += "| " + c.name + " | " + summaryLine(c) + " |\n";
        std::fprintf(stderr, "eval: pooled %-15s %s\n", c.name.c_str(), summaryLine(c).c_str());
    }
    writeEvalReport(pooled, dir);
    writeTextAtomically(dir + "/folds.md", table);
    // The pages last: every fold's data is written before the first one could fail.
    for (int f = 1; f <= folds; ++f) makeReport("eval", dir + "/fold-" + std::to_string(f));
    makeReport("eval", dir);
    std::printf("eval: %d folds, %zu sentences, %zu configurations -> %s/index.html (pooled), folds.md, fold-N/\n", folds,
                pooled.ids.size(), pooled.configs.size(), dir.c_str());
    return 0;
}

}  // namespace

int runEval(int argc, char** argv)
{
    EvalOptions o;
    Parser parser("eval", "--corpus DIR --train LIST (--test LIST | --folds N) --report DIR [--model M] [options]",
                  "Evaluates speech-driven synthesis. MODEL must have been built on clips of the training list only\n"
                  "(its appearance model; /synth is retrained on it unless --keep-synth). Every test sentence is\n"
                  "synthesised from its own speech by SAM, the thesis HMCM, the default configuration and four\n"
                  "baselines (mean mouth, another sentence's real trajectory, opening follows loudness, k-NN\n"
                  "regression from +-80 ms of standardised speech) and scored against its real frames.\n"
                  "--folds N instead of --test: sentence-disjoint N-fold cross-validation inside the training list\n"
                  "(fold f tests the model's training sentences at positions f, f+N, ...). Per fold, /synth (SAM,\n"
                  "HMCM, nn's candidates) and the k-NN and loudness baselines are retrained in memory on the other\n"
                  "folds; the appearance model and /speech stay the ones given (they saw every fold). Writes each\n"
                  "fold's report to REPORT/fold-N/, the pooled one to REPORT/ and per-fold figures to folds.md.");
    if (!parser.parse(argc, argv, o)) return 0;
    const int folds = o.folds.value_or(0);
    if (o.folds) {
        if (!o.test.empty()) throw UsageError("--folds takes its test sentences from the training list: drop --test");
        if (o.keepSynth) throw UsageError("--folds retrains /synth per fold: drop --keep-synth");
    } else if (o.test.empty()) {
        throw UsageError("--test is required (or --folds N)");
    }
    const speech2face::SynthTrainingOptions training = o.synth.resolve();  // fail before any work
    const auto synthOptionsFrom = [&](const ParsedArgs&) { return training; };  // the body's name
    const ParsedArgs p(parser.app, {});

    const auto trainIds = readIdList(p.get("train"));
    const auto testIds = folds ? std::vector<std::string>{} : readIdList(p.get("test"));
    const std::set<std::string> trainSet(trainIds.begin(), trainIds.end());
    for (const auto& id : testIds)
        if (trainSet.count(id)) throw DataError("Sentence " + id + " is in both the training and the test list.");
    const std::string modelPath = p.get("model");
    const auto model = loadAppearanceModel(modelPath);
    const std::set<std::string> testSet(testIds.begin(), testIds.end());
    for (const auto& id : model->corpus.clipIds) {
        if (testSet.count(id) && !p.has("tuning"))
            throw DataError("The model was built on test clip " + id + "; build it on the training list only.");
        if (!trainSet.count(id) && !testSet.count(id))
            throw DataError("The model was built on clip " + id + ", which is in neither list.");
    }
    const auto allClips = resolveClips({p.get("corpus")});
    std::vector<ClipEntry> trainClips;
    for (const auto& c : allClips)
        if (trainSet.count(c.id) &&
            std::find(model->corpus.clipIds.begin(), model->corpus.clipIds.end(), c.id) != model->corpus.clipIds.end())
            trainClips.push_back(c);
    std::vector<ClipEntry> testClips;
    for (const auto& id : testIds) {
        auto it = std::find_if(allClips.begin(), allClips.end(), [&](const ClipEntry& c) { return c.id == id; });
        if (it == allClips.end()) throw DataError("Test sentence " + id + " is not in the corpus " + p.get("corpus") + ".");
        testClips.push_back(*it);
    }
    const auto synthOptions = synthOptionsFrom(p);
    prepareReportDir(p.get("report"));
    if (folds) return crossValidate(p, modelPath, *model, trainClips, folds, synthOptions);

    if (!p.has("keep-synth")) trainSynthInto(modelPath, *model, trainClips, synthOptions, true);
    io::ModelReader reader(modelPath);
    const audio::SpeechModel speech = audio::SpeechModel::load(reader);
    const speech2face::SynthModel synth = speech2face::SynthModel::load(reader, speech);
    const eval::EvalResult result =
        evaluateSentences({*model, speech, synth, trainClips, testClips, p.get("landmarks"), p.getInt("knn")});
    writeEvalReport(result, p.get("report"));
    makeReport("eval", p.get("report"));
    std::printf("eval: %zu test sentences, %zu configurations -> %s/index.html\n", result.ids.size(),
                result.configs.size(), p.get("report").c_str());
    return 0;
}

}  // namespace hf::cli
