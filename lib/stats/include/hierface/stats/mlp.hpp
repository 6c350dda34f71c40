// A feed-forward regression network (multi-layer perceptron): ReLU hidden
// layers, a linear output layer, trained by mini-batch Adam on the mean
// squared error with L2 weight decay, and early stopping on a held-out set.
//
// Why here: speech → mouth is a smooth many-to-one regression over a wide
// speech context (±300 ms); a small network models it with far fewer
// parameters than a table of training frames, and predicts in
// microseconds. The trainer is deliberately plain (no dropout, no
// batch-norm): with sentence-disjoint early stopping it generalises as well
// as those on this problem size, and each step is a handful of Eigen
// float matrix products.
//
// Rows are samples throughout (N × inputs, N × outputs), as elsewhere in
// lib/stats.
//
// Thread safety: an Mlp is immutable after construction; predict() is
// const and reentrant. trainMlp() is a pure function of its arguments and
// the seed (deterministic on one build).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <vector>

namespace hf::stats {

struct MlpLayer {
    Eigen::MatrixXf weights;  // outputs × inputs
    Eigen::VectorXf bias;     // outputs
};

class Mlp {
public:
    Mlp() = default;
    // Layer l's inputs must equal layer l−1's outputs, every value finite
    // (hf::InvalidArgument otherwise). All layers but the last are ReLU.
    explicit Mlp(std::vector<MlpLayer> layers);

    int inputDims() const;
    int outputDims() const;
    const std::vector<MlpLayer>& layers() const { return layers_; }
    bool empty() const { return layers_.empty(); }

    // inputs: N × inputDims(). Each row is computed on its own (matrix ×
    // vector), so a row's output does not depend on which rows surround it
    // — decoding in windows gives exactly the whole-input values.
    Eigen::MatrixXf predict(const Eigen::MatrixXf& inputs) const;

private:
    std::vector<MlpLayer> layers_;
};

struct MlpOptions {
    std::vector<int> hidden{256, 256};  // units per hidden layer (>= 1 layer, each >= 1)
    int maxEpochs = 30;                 // passes over the training set
    int batch = 256;                    // samples per Adam step
    double learningRate = 1e-3;         // Adam step size at the start
    double weightDecay = 1e-4;          // L2 on weights (not biases)
    // Early stopping: each epoch without a better validation loss halves
    // the learning rate; `patience` such epochs in a row end training, and
    // the best epoch's network is kept.
    int patience = 3;
    std::uint64_t seed = 1;

    void validate() const;  // hf::InvalidArgument when out of range
};

struct MlpEpoch {
    int epoch = 0;                 // 1-based
    double trainLoss = 0.0;        // mean squared error per sample (sum over outputs)
    double validationLoss = 0.0;   // the same on the held-out set (NaN without one)
    double learningRate = 0.0;     // used in this epoch
};

struct MlpFit {
    Mlp net;
    int bestEpoch = 0;
    double bestValidationLoss = 0.0;  // NaN without a validation set
    std::vector<MlpEpoch> history;
};

// x: N × I, y: N × O training pairs (N >= 1, finite); xVal/yVal the
// held-out pairs (0 rows: no early stopping, all maxEpochs are run and the
// last network kept). Throws hf::InvalidArgument on mismatched or
// non-finite input.
MlpFit trainMlp(const Eigen::MatrixXf& x, const Eigen::MatrixXf& y, const Eigen::MatrixXf& xVal,
                const Eigen::MatrixXf& yVal, const MlpOptions& options,
                const std::function<void(const MlpEpoch&)>& progress = {});

}  // namespace hf::stats
