// hierface eval --corpus DIR --train LIST --test LIST --report DIR: the
// speech-driven synthesis evaluation (thesis §11; docs/method.md §13). Each
// test sentence is synthesised from its own speech by every method and
// baseline; the trajectories are scored against the sentence's real frames
// (mouth luminance / shape / parameter RMS, opening correlation and lag);
// with --redub the default method's re-dub is also rendered and judged.
// Writes index.html, summary.json and trajectory plots into the report.
#include "cli.hpp"
#include "commands.hpp"
#include "eval_report.hpp"
#include "model_input.hpp"
#include "plot.hpp"
#include "synth_training.hpp"

#include "hierface/core/corpus.hpp"
#include "hierface/core/error.hpp"
#include "hierface/core/landmark_file.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/core/word_alignment.hpp"
#include "hierface/eval/detail_meter.hpp"
#include "hierface/eval/loudness_baseline.hpp"
#include "hierface/eval/trajectory.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/speech2face/knn_regression.hpp"
#include "hierface/speech2face/synthesiser.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <set>

namespace fsys = std::filesystem;

namespace hf::cli {

namespace {

// The real frames of a test clip analysed by the model's node.
std::vector<eval::TruthFrame> analyseClip(const ClipEntry& clip, const model::NodeModel& node, const LandmarkTrack& lm)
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
                f.analysis = node.analyse(bgr, model::extendedShape(f.landmarks));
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

}  // namespace

int runEval(int argc, char** argv)
{
    ArgParser p("eval", "--corpus DIR --train LIST --test LIST --report DIR [--model M] [options]",
                "Evaluates speech-driven synthesis. MODEL must have been built on clips of the training list only\n"
                "(its appearance model; /synth is retrained on it unless --keep-synth). Every test sentence is\n"
                "synthesised from its own speech by SAM, the thesis HMCM, the default configuration and four\n"
                "baselines (mean mouth, another sentence's real trajectory, opening follows loudness, k-NN\n"
                "regression from +-80 ms of standardised speech) and scored against its real frames.");
    p.option("corpus", "DIR", "corpus folder (GRID layout)");
    p.option("train", "LIST", "id list of the training sentences");
    p.option("test", "LIST", "id list of the test sentences");
    p.option("report", "DIR", "folder for index.html, summary.json and plots");
    p.option("model", "M", "model built on the training list (appearance part; /synth trained if missing)");
    p.option("landmarks", "DIR", "landmark files <id>.landmarks of the test clips");
    p.option("knn", "K", "neighbours of the k-NN baseline", "10");
    p.flag("keep-synth", "evaluate the model's /synth as it is instead of retraining it on the training list");
    p.flag("tuning", "tuning run: the test sentences may be among the appearance model's training clips (never\n"
                     "use for reported figures); /synth and the baselines still learn from the training list only");
    addSynthOptions(p);
    p.positionals(0, 0);
    if (!p.parse(argc, argv)) return 0;
    for (const char* need : {"corpus", "train", "test", "report", "model", "landmarks"})
        if (!p.has(need)) throw UsageError(std::string("--") + need + " is required");

    const auto trainIds = readIdList(p.get("train")), testIds = readIdList(p.get("test"));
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
    plot::prepareOutputDir(p.get("report"));

    if (!p.has("keep-synth")) trainSynthInto(modelPath, *model, trainClips, synthOptionsFrom(p), true);
    io::ModelReader reader(modelPath);
    const audio::SpeechModel speech = audio::SpeechModel::load(reader);
    const speech2face::SynthModel synth = speech2face::SynthModel::load(reader, speech);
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
    const speech2face::KnnRegression knn(trainKnn, p.getInt("knn"));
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
        s.truth = analyseClip(clip, node, landmarksOf(clip, p.get("landmarks")));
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
        return [&, o](size_t i) {
            const speech2face::Synthesiser syn(synth, speech, o);
            const Eigen::MatrixXd c = syn.fromFeatures(sentences[i].features).leftCols(d);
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
        configs.push_back({"mlp", "feed-forward network over +-" + std::to_string(synth.mlp->context().frames * 20) +
                                      " ms of speech, post-filter",
                           fromSynth(mlp)});
        mlp.postFilter = false;
        configs.push_back({"mlp-raw", "the same network without the post-filter", fromSynth(mlp)});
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

    EvalReport report(p.get("report"));
    for (const auto& cfg : configs) {
        std::vector<eval::TrajectoryScores> scores;
        std::vector<Eigen::MatrixXd> trajectories;
        eval::SilenceAccumulator silence;
        for (size_t i = 0; i < sentences.size(); ++i) {
            trajectories.push_back(cfg.run(i));
            scores.push_back(eval::scoreTrajectory(node, sentences[i].truth, trajectories.back()));
            const auto& sc = scores.back();
            silence.add(sc.openingSynth, sc.openingTruth, sc.openingFrames, sentences[i].stillFrames);
        }
        report.addConfig(cfg.name, cfg.description, scores, trajectories);
        report.addSilence(cfg.name, silence.result());
        std::fprintf(stderr, "eval: %-15s %s\n", cfg.name.c_str(), report.summaryLine(cfg.name).c_str());
    }
    std::vector<std::string> ids;
    std::vector<Eigen::MatrixXd> truths;
    for (const auto& s : sentences) {
        ids.push_back(s.clip.id);
        truths.push_back(s.truthC);
    }
    report.write(ids, truths);
    std::printf("eval: %zu test sentences, %zu configurations -> %s/index.html\n", sentences.size(), configs.size(),
                p.get("report").c_str());
    return 0;
}

}  // namespace hf::cli
