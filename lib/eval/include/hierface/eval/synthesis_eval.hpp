// The evaluation protocol of speech-driven synthesis (thesis §11;
// docs/method.md §13), as `hierface eval` runs it: every test sentence is
// synthesised from its own speech by every configuration (the methods and
// the baselines, synthesis_configs.hpp), each trajectory is scored against
// the sentence's real frames (trajectory.hpp) and the mouth in silence is
// pooled over the sentences (silence.hpp), and with a word alignment the
// bilabial closures and wide openings are counted (articulation.hpp).
//
// Reading clips is the caller's: a sentence arrives as data (its speech
// features, its real frames analysed by the node, its still frames), so the
// protocol never decodes media.
//
// Thread safety: value types; evaluate() is reentrant when the
// configurations' `run` functions are.
#pragma once

#include "hierface/core/word_alignment.hpp"
#include "hierface/eval/articulation.hpp"
#include "hierface/eval/silence.hpp"
#include "hierface/eval/trajectory.hpp"

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace hf::eval {

// One test sentence.
struct EvalSentence {
    std::string id;
    Eigen::MatrixXf features;        // T × D at 50 Hz: speech features after the model's CMN
    Eigen::MatrixXd speech;          // T × speech-PCA modes: b_m of `features`
    std::vector<TruthFrame> truth;   // per video frame: the real frame analysed by the node
    std::vector<bool> stillFrames;   // per video frame: in silence (stillFrames of detail_meter.hpp); empty without an alignment
    Eigen::MatrixXd truthC;          // video frames × d: truth's c, NaN rows without a face (truthParameters)
    std::vector<WordSegment> words;  // the word alignment; empty without one (no articulation scores)
    double fps = 25.0;               // video frames per second (the words' times → frames)
};

// Rows of every truth frame's c (dims columns), NaN rows where the frame is
// not valid. Requires each valid frame's c to have `dims` values (else
// hf::InvalidArgument).
Eigen::MatrixXd truthParameters(const std::vector<TruthFrame>& truth, int dims);

// A configuration: its name, what it is, and the trajectory it makes for
// sentence i of all the test sentences at the VIDEO rate (rows >=
// truth.size(), one column per mode of c).
struct Configuration {
    std::string name, description;
    std::function<Eigen::MatrixXd(const std::vector<EvalSentence>& sentences, size_t i)> run;
};

struct ConfigResult {
    std::string name, description;
    std::vector<TrajectoryScores> scores;       // per sentence
    std::vector<Eigen::MatrixXd> trajectories;  // per sentence, video frames × d
    SilenceAccumulator silence;                 // the mouth in silence, pooled over sentences
    ArticulationScores articulation;            // bilabial closures and wide openings, summed over sentences
};

struct EvalResult {
    std::vector<ConfigResult> configs;    // in the order evaluated
    std::vector<std::string> ids;         // the sentences, in order
    std::vector<Eigen::MatrixXd> truths;  // their truthC

    // nullptr when there is no configuration `name`.
    const ConfigResult* find(const std::string& name) const;
    // Appends another evaluation's sentences (cross-validation folds):
    // configurations matched by name, a name new to this result appended
    // with the other's description.
    void pool(const EvalResult& other);
};

// Scores every configuration on every sentence with `node` (the first
// speech-driven node). `done` is called after each configuration.
// Throws what scoreTrajectory throws (hf::DataError: a sentence with fewer
// than 3 scorable frames).
EvalResult evaluate(const model::NodeModel& node, const std::vector<Configuration>& configurations,
                    const std::vector<EvalSentence>& sentences,
                    const std::function<void(const ConfigResult&)>& done = {});

}  // namespace hf::eval
