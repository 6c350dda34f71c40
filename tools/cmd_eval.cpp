// hierface eval --corpus DIR --train LIST (--test LIST | --folds N) --report DIR: the
// speech-driven synthesis evaluation (thesis §11; docs/method.md §13). Each
// test sentence is synthesised from its own speech by every method and
// baseline; the trajectories are scored against the sentence's real frames
// (mouth luminance / shape / parameter RMS, opening correlation and lag);
// with --redub the default method's re-dub is also rendered and judged.
// Writes index.html, summary.json and trajectory plots into the report.
// --folds N cross-validates inside the training list (crossValidate).
#include "cli.hpp"
#include "commands.hpp"
#include "eval_report.hpp"
#include "model_input.hpp"
#include "plot.hpp"
#include "synth_training.hpp"

#include "hierface/core/corpus.hpp"
#include "hierface/core/error.hpp"
#include "hierface/core/landmark_file.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/core/word_alignment.hpp"
#include "hierface/eval/detail_meter.hpp"
#include "hierface/eval/loudness_baseline.hpp"
#include "hierface/eval/silence.hpp"
#include "hierface/eval/trajectory.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/speech2face/knn_regression.hpp"
#include "hierface/speech2face/synthesiser.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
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

struct Sentence {
    ClipEntry clip;
    Eigen::MatrixXf features;  // T × D
    Eigen::MatrixXd speech;    // b_m
    std::vector<eval::TruthFrame> truth;
    Eigen::MatrixXd truthC;    // video frames × d (NaN without a face)
    std::vector<bool> stillFrames;  // per video frame: in silence (GRID sil); empty without an alignment
};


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

struct ConfigResult {
    std::string name, description;
    std::vector<eval::TrajectoryScores> scores;
    std::vector<Eigen::MatrixXd> trajectories;
    eval::SilenceAccumulator silence;  // the mouth in GRID silence, pooled over sentences
};

struct EvalResult {
    std::vector<ConfigResult> configs;
    std::vector<std::string> ids;
    std::vector<Eigen::MatrixXd> truths;

    void writeReport(const std::string& dir) const
    {
        plot::prepareOutputDir(dir);
        EvalReport report(dir);
        for (const auto& c : configs) {
            report.addConfig(c.name, c.description, c.scores, c.trajectories);
            report.addSilence(c.name, c.silence.result());
        }
        report.write(ids, truths);
    }
    std::string summaryLine(const std::string& name) const
    {
        EvalReport report("");
        for (const auto& c : configs)
            if (c.name == name) {
                report.addConfig(c.name, c.description, c.scores, c.trajectories);
                report.addSilence(c.name, c.silence.result());
            }
        return report.summaryLine(name);
    }
};

// Every test sentence synthesised by every configuration and baseline and
// scored against its real frames.
EvalResult evaluateSentences(const EvalInputs& in)
{
    const model::SpeakerModel* model = &in.model;
    const audio::SpeechModel& speech = in.speech;
    const speech2face::SynthModel& synth = in.synth;
    const std::vector<ClipEntry>& trainClips = in.trainClips;
    const std::vector<ClipEntry>& testClips = in.testClips;
    const std::vector<int> nodes = speech2face::speechDrivenNodes(*model);
    const model::NodeModel& node = model->nodes[static_cast<size_t>(nodes.front())];
    const int d = node.appearance.modes();

    // Training data for the baselines (speech with the model's context).
    std::vector<Eigen::MatrixXf> trainFeatures;
    auto train = trainingUtterances(*model, nodes, trainClips, speech, "eval", &trainFeatures);
    const speech2face::SpeechContext knnContext{4, 1};  // ±80 ms at 50 Hz
    std::vector<speech2face::Utterance> trainKnn = train;
    for (auto& u : trainKnn) {
        u.speech = speech2face::withContext(u.speech, knnContext);
        u.appearance = u.appearance.leftCols(d).eval();
    }
    const speech2face::KnnRegression knn(trainKnn, in.knn);
    int openMode = 0;
    for (const auto& m : node.meanings)
        if (m.feature == model::Feature::MouthOpen) openMode = m.mode;
    std::vector<Eigen::VectorXd> energy, openValue;
    for (size_t i = 0; i < train.size(); ++i) {
        energy.push_back(trainFeatures[i].col(0).cast<double>());
        openValue.push_back(train[i].appearance.col(openMode));
    }
    const eval::LoudnessBaseline loudness(energy, openValue, openMode, d);

    // Test sentences: speech and the real frames.
    std::vector<Sentence> sentences;
    ProgressBar bar("eval: test sentences", static_cast<long>(testClips.size()), "clips");
    for (const auto& clip : testClips) {
        Sentence s;
        s.clip = clip;
        s.features = featuresOfClip(clip, speech, "eval");
        s.speech = speech.apply(s.features);
        s.truth = analyseClip(clip, node, model->sampling, landmarksOf(clip, in.landmarks));
        // Still stretches: GRID `sil`, 2 frames in from each edge.
        if (!clip.alignPath.empty())
            s.stillFrames = eval::stillFrames(readWordAlignment(clip.alignPath), model->corpus.fps,
                                              static_cast<int>(s.truth.size()), 2);
        s.truthC = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(s.truth.size()), d, std::nan(""));
        for (size_t k = 0; k < s.truth.size(); ++k)
            if (s.truth[k].valid) s.truthC.row(static_cast<Eigen::Index>(k)) = s.truth[k].analysis.c.transpose();
        sentences.push_back(std::move(s));
        bar.update(static_cast<long>(sentences.size()), clip.id);
    }
    bar.finish("");

    const double rate = 1000.0 / speech.mfccOptions().frameShiftMs, fps = model->corpus.fps;
    // Every configuration: name, what it is, and how it makes a sentence's
    // trajectory at the VIDEO rate.
    struct Config {
        std::string name, description;
        std::function<Eigen::MatrixXd(size_t)> run;
    };
    auto fromSynth = [&](speech2face::SynthesisOptions o) {
        // One synthesiser per configuration: method nn standardises its whole
        // candidate table when it is made.
        auto syn = std::make_shared<const speech2face::Synthesiser>(synth, speech, o);
        return [&, syn](size_t i) {
            const Eigen::MatrixXd c = syn->fromFeatures(sentences[i].features).leftCols(d);
            return eval::sampleAtVideoFrames(c, rate, fps, static_cast<int>(sentences[i].truth.size()));
        };
    };
    std::vector<Config> configs;
    speech2face::SynthesisOptions def = synth.defaults;
    configs.push_back({"default", std::string("default: ") + speech2face::methodName(def.method) +
                                      (def.method == speech2face::Method::Hmcm ? std::string(", search ") + speech2face::searchName(def.hmcm.search) : "") +
                                      (def.postFilter ? ", post-filter" : ""),
                       fromSynth(def)});
    speech2face::SynthesisOptions thesis;
    thesis.method = speech2face::Method::Hmcm;
    thesis.hmcm.search = speech2face::TrellisSearch::Thesis;
    configs.push_back({"hmcm-thesis", "HMCM, thesis trellis choice, post-filter", fromSynth(thesis)});
    speech2face::SynthesisOptions vit = thesis;
    vit.hmcm.search = speech2face::TrellisSearch::Viterbi;
    vit.hmcm.viterbi = def.hmcm.viterbi;
    configs.push_back({"hmcm-viterbi", "HMCM, Viterbi over the trellis, post-filter", fromSynth(vit)});
    speech2face::SynthesisOptions nn;
    nn.method = speech2face::Method::Nn;
    nn.neighbours = def.neighbours;
    configs.push_back({"nn", "nearest speech context over the HMCM candidates, mean of k, post-filter", fromSynth(nn)});
    if (synth.mlp) {
        speech2face::SynthesisOptions mlp;
        mlp.method = speech2face::Method::Mlp;
        configs.push_back({"mlp", "feed-forward networks over +-" + std::to_string(synth.mlp->context().frames * 20) +
                                      " ms of speech, averaged, post-filter",
                           fromSynth(mlp)});
        mlp.postFilter = false;
        configs.push_back({"mlp-raw", "the same networks without the post-filter", fromSynth(mlp)});
    }
    if (synth.sam) {
        speech2face::SynthesisOptions sam;
        sam.method = speech2face::Method::Sam;
        sam.postFilter = false;
        configs.push_back({"sam", "SAM, median filter (thesis)", fromSynth(sam)});
    }
    configs.push_back({"mean", "baseline: mean mouth (c = 0)", [&](size_t i) {
                           return Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(sentences[i].truth.size()), d).eval();
                       }});
    // (Needs a second test sentence; a one-sentence test list skips it.)
    if (sentences.size() > 1) {
        configs.push_back({"other-sentence", "baseline: another test sentence's real trajectory", [&](size_t i) {
                               const Sentence& o = sentences[(i + 1) % sentences.size()];
                               Eigen::MatrixXd c(static_cast<Eigen::Index>(sentences[i].truth.size()), d);
                               for (Eigen::Index k = 0; k < c.rows(); ++k) c.row(k) = o.truthC.row(std::min(k, o.truthC.rows() - 1));
                               return c;
                           }});
    }
    configs.push_back({"loudness", "baseline: mouth opening follows loudness (linear in c0)", [&](size_t i) {
                           return eval::sampleAtVideoFrames(loudness.predict(sentences[i].features.col(0).cast<double>()), rate,
                                                            fps, static_cast<int>(sentences[i].truth.size()));
                       }});
    configs.push_back({"knn", "baseline: k-NN regression from +-80 ms of standardised speech", [&](size_t i) {
                           const Eigen::MatrixXd c = knn.predict(speech2face::withContext(sentences[i].speech, knnContext));
                           return eval::sampleAtVideoFrames(c, rate, fps, static_cast<int>(sentences[i].truth.size()));
                       }});

    EvalResult result;
    for (const auto& cfg : configs) {
        ConfigResult r{cfg.name, cfg.description, {}, {}};
        for (size_t i = 0; i < sentences.size(); ++i) {
            r.trajectories.push_back(cfg.run(i));
            r.scores.push_back(eval::scoreTrajectory(node, sentences[i].truth, r.trajectories.back()));
            const auto& sc = r.scores.back();
            r.silence.add(sc.openingSynth, sc.openingTruth, sc.openingFrames, sentences[i].stillFrames);
        }
        result.configs.push_back(std::move(r));
        std::fprintf(stderr, "eval: %-15s %s\n", cfg.name.c_str(), result.summaryLine(cfg.name).c_str());
    }
    for (const auto& s : sentences) {
        result.ids.push_back(s.clip.id);
        result.truths.push_back(s.truthC);
    }
    return result;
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
    EvalResult pooled;
    std::string table = "# Cross-validation: " + std::to_string(folds) + " folds\n\n"
                        "Sentence-disjoint folds of the training list (" + std::to_string(trainClips.size()) +
                        " sentences of model " + modelPath + "): fold f tests the sentences at positions f, f+N, f+2N, ... "
                        "Retrained per fold, on the other folds' sentences: /synth (SAM, HMCM, and with them the nn "
                        "method's candidate frames) and the k-NN and loudness baselines. Not retrained: the appearance "
                        "model and the speech PCA (/speech), which saw every fold.\n\n"
                        "| fold | test sentences | configuration | figures (means) |\n|---|---|---|---|\n";
    for (int f = 0; f < folds; ++f) {
        std::vector<ClipEntry> train, test;
        for (size_t i = 0; i < trainClips.size(); ++i)
            (static_cast<int>(i % folds) == f ? test : train).push_back(trainClips[i]);
        std::fprintf(stderr, "eval: fold %d/%d: %zu training sentences, %zu test sentences\n", f + 1, folds, train.size(),
                     test.size());
        const speech2face::SynthModel synth = trainSynthModelFor(model, train, speech, options, "eval");
        const EvalResult r = evaluateSentences({model, speech, synth, train, test, p.get("landmarks"), p.getInt("knn")});
        r.writeReport(dir + "/fold-" + std::to_string(f + 1));
        for (const auto& c : r.configs)
            table += "| " + std::to_string(f + 1) + " | " + std::to_string(test.size()) + " | " + c.name + " | " +
                     r.summaryLine(c.name) + " |\n";
        // Pooled: every sentence once, configurations matched by name.
        for (const auto& c : r.configs) {
            auto it = std::find_if(pooled.configs.begin(), pooled.configs.end(),
                                   [&](const ConfigResult& x) { return x.name == c.name; });
            if (it == pooled.configs.end()) {
                pooled.configs.push_back({c.name, c.description, {}, {}});
                it = pooled.configs.end() - 1;
            }
            it->scores.insert(it->scores.end(), c.scores.begin(), c.scores.end());
            it->trajectories.insert(it->trajectories.end(), c.trajectories.begin(), c.trajectories.end());
            it->silence.merge(c.silence);
        }
        pooled.ids.insert(pooled.ids.end(), r.ids.begin(), r.ids.end());
        pooled.truths.insert(pooled.truths.end(), r.truths.begin(), r.truths.end());
    }
    table += "\n## Pooled over the folds (" + std::to_string(pooled.ids.size()) +
             " sentences)\n\n| configuration | figures (means) |\n|---|---|\n";
    for (const auto& c : pooled.configs) {
        table += "| " + c.name + " | " + pooled.summaryLine(c.name) + " |\n";
        std::fprintf(stderr, "eval: pooled %-15s %s\n", c.name.c_str(), pooled.summaryLine(c.name).c_str());
    }
    pooled.writeReport(dir);
    writeTextAtomically(dir + "/folds.md", table);
    std::printf("eval: %d folds, %zu sentences, %zu configurations -> %s/index.html (pooled), folds.md, fold-N/\n", folds,
                pooled.ids.size(), pooled.configs.size(), dir.c_str());
    return 0;
}

}  // namespace

int runEval(int argc, char** argv)
{
    ArgParser p("eval", "--corpus DIR --train LIST (--test LIST | --folds N) --report DIR [--model M] [options]",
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
    p.option("corpus", "DIR", "corpus folder (GRID layout)");
    p.option("train", "LIST", "id list of the training sentences");
    p.option("test", "LIST", "id list of the test sentences");
    p.option("folds", "N", "cross-validate in N sentence-disjoint folds of the training list instead of --test");
    p.option("report", "DIR", "folder for index.html, summary.json and plots");
    p.option("model", "M", "model built on the training list (appearance part; /synth trained if missing)");
    p.option("landmarks", "DIR", "landmark files <id>.landmarks of the test clips");
    p.option("knn", "K", "neighbours of the k-NN baseline", "10");
    p.flag("keep-synth", "evaluate the model's /synth as it is instead of retraining it on the training list (not with --folds)");
    p.flag("tuning", "tuning run: the test sentences may be among the appearance model's training clips (never\n"
                     "use for reported figures); /synth and the baselines still learn from the training list only");
    addSynthOptions(p);
    p.positionals(0, 0);
    if (!p.parse(argc, argv)) return 0;
    for (const char* need : {"corpus", "train", "report", "model", "landmarks"})
        if (!p.has(need)) throw UsageError(std::string("--") + need + " is required");
    const int folds = p.has("folds") ? p.getInt("folds") : 0;
    if (p.has("folds")) {
        if (folds < 2) throw UsageError("--folds must be at least 2");
        if (p.has("test")) throw UsageError("--folds takes its test sentences from the training list: drop --test");
        if (p.has("keep-synth")) throw UsageError("--folds retrains /synth per fold: drop --keep-synth");
    } else if (!p.has("test")) {
        throw UsageError("--test is required (or --folds N)");
    }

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
    plot::prepareOutputDir(p.get("report"));
    if (folds) return crossValidate(p, modelPath, *model, trainClips, folds, synthOptions);

    if (!p.has("keep-synth")) trainSynthInto(modelPath, *model, trainClips, synthOptions, true);
    io::ModelReader reader(modelPath);
    const audio::SpeechModel speech = audio::SpeechModel::load(reader);
    const speech2face::SynthModel synth = speech2face::SynthModel::load(reader, speech);
    const EvalResult result =
        evaluateSentences({*model, speech, synth, trainClips, testClips, p.get("landmarks"), p.getInt("knn")});
    result.writeReport(p.get("report"));
    std::printf("eval: %zu test sentences, %zu configurations -> %s/index.html\n", result.ids.size(),
                result.configs.size(), p.get("report").c_str());
    return 0;
}

}  // namespace hf::cli
