#include "hierface/stats/mlp.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <string>

namespace hf::stats {

Mlp::Mlp(std::vector<MlpLayer> layers) : layers_(std::move(layers))
{
    for (size_t l = 0; l < layers_.size(); ++l) {
        const auto& L = layers_[l];
        if (L.weights.rows() < 1 || L.weights.cols() < 1 || L.bias.size() != L.weights.rows())
            throw InvalidArgument("MLP layer " + std::to_string(l) + " has a weight matrix and bias of different sizes.");
        if (l > 0 && L.weights.cols() != layers_[l - 1].weights.rows())
            throw InvalidArgument("MLP layer " + std::to_string(l) + " takes " + std::to_string(L.weights.cols()) +
                                  " inputs but the layer before gives " + std::to_string(layers_[l - 1].weights.rows()) + ".");
        if (!L.weights.allFinite() || !L.bias.allFinite())
            throw InvalidArgument("MLP layer " + std::to_string(l) + " holds non-finite values.");
    }
}

int Mlp::inputDims() const { return layers_.empty() ? 0 : static_cast<int>(layers_.front().weights.cols()); }
int Mlp::outputDims() const { return layers_.empty() ? 0 : static_cast<int>(layers_.back().weights.rows()); }

Eigen::MatrixXf Mlp::predict(const Eigen::MatrixXf& inputs) const
{
    if (inputs.cols() != inputDims())
        throw InvalidArgument("The network takes " + std::to_string(inputDims()) + " inputs per row; " +
                              std::to_string(inputs.cols()) + " were given.");
    Eigen::MatrixXf out(inputs.rows(), outputDims());
    // Two buffers as wide as the widest layer, swapped layer by layer: no
    // allocation per row on the decoding path.
    Eigen::Index widest = inputs.cols();
    for (const auto& L : layers_) widest = std::max(widest, L.weights.rows());
    Eigen::VectorXf a(widest), z(widest);
    for (Eigen::Index r = 0; r < inputs.rows(); ++r) {
        Eigen::Index width = inputs.cols();
        a.head(width) = inputs.row(r).transpose();
        for (size_t l = 0; l < layers_.size(); ++l) {
            const auto& L = layers_[l];
            const Eigen::Index n = L.weights.rows();
            z.head(n) = L.bias;
            z.head(n).noalias() += L.weights * a.head(width);
            if (l + 1 < layers_.size()) z.head(n) = z.head(n).cwiseMax(0.0f);
            a.swap(z);
            width = n;
        }
        out.row(r) = a.head(width).transpose();
    }
    return out;
}

void MlpOptions::validate() const
{
    if (hidden.empty()) throw InvalidArgument("An MLP needs at least one hidden layer.");
    for (int h : hidden)
        if (h < 1) throw InvalidArgument("Every hidden layer needs at least one unit.");
    if (maxEpochs < 1 || batch < 1 || patience < 1)
        throw InvalidArgument("MLP training needs at least one epoch, a batch of at least one and a patience of at least one.");
    if (!(learningRate > 0.0) || !(weightDecay >= 0.0))
        throw InvalidArgument("MLP training needs a positive learning rate and a non-negative weight decay.");
}

namespace {

// Adam's running moments for one parameter block.
struct Moments {
    Eigen::MatrixXf m, v;
    explicit Moments(Eigen::Index rows, Eigen::Index cols) : m(Eigen::MatrixXf::Zero(rows, cols)), v(m) {}
};

void adamStep(Eigen::Ref<Eigen::MatrixXf> param, const Eigen::MatrixXf& grad, Moments& mo, float lr, float c1, float c2)
{
    constexpr float b1 = 0.9f, b2 = 0.999f, eps = 1e-8f;
    mo.m = b1 * mo.m + (1.0f - b1) * grad;
    mo.v = b2 * mo.v + (1.0f - b2) * grad.cwiseAbs2();
    // c1, c2: the bias corrections 1 − β^t.
    param.array() -= lr * (mo.m.array() / c1) / ((mo.v.array() / c2).sqrt() + eps);
}

// Forward pass of column-major samples (inputs × B), keeping every layer's
// activation for back-propagation: acts[0] = x, acts[l+1] = layer l's output.
void forward(const std::vector<MlpLayer>& layers, const Eigen::MatrixXf& x, std::vector<Eigen::MatrixXf>& acts)
{
    acts.resize(layers.size() + 1);
    acts[0] = x;
    for (size_t l = 0; l < layers.size(); ++l) {
        auto& a = acts[l + 1];
        a.noalias() = layers[l].weights * acts[l];
        a.colwise() += layers[l].bias;
        if (l + 1 < layers.size()) a = a.cwiseMax(0.0f);
    }
}

double meanSquaredError(const std::vector<MlpLayer>& layers, const Eigen::MatrixXf& xCols, const Eigen::MatrixXf& yCols)
{
    if (xCols.cols() == 0) return std::numeric_limits<double>::quiet_NaN();
    std::vector<Eigen::MatrixXf> acts;
    double sum = 0.0;
    constexpr Eigen::Index kChunk = 4096;
    for (Eigen::Index c = 0; c < xCols.cols(); c += kChunk) {
        const Eigen::Index n = std::min(kChunk, xCols.cols() - c);
        forward(layers, xCols.middleCols(c, n), acts);
        sum += (acts.back() - yCols.middleCols(c, n)).squaredNorm();
    }
    return sum / static_cast<double>(xCols.cols());
}

void checkPairs(const Eigen::MatrixXf& x, const Eigen::MatrixXf& y, const char* what)
{
    if (x.rows() != y.rows())
        throw InvalidArgument(std::string("MLP ") + what + " inputs and targets have different numbers of rows.");
    if (!x.allFinite() || !y.allFinite()) throw InvalidArgument(std::string("MLP ") + what + " data holds non-finite values.");
}

}  // namespace

MlpFit trainMlp(const Eigen::MatrixXf& x, const Eigen::MatrixXf& y, const Eigen::MatrixXf& xVal,
                const Eigen::MatrixXf& yVal, const MlpOptions& options, const std::function<void(const MlpEpoch&)>& progress)
{
    options.validate();
    if (x.rows() < 1 || x.cols() < 1 || y.cols() < 1) throw InvalidArgument("MLP training needs at least one sample.");
    checkPairs(x, y, "training");
    checkPairs(xVal, yVal, "validation");
    if (xVal.rows() > 0 && (xVal.cols() != x.cols() || yVal.cols() != y.cols()))
        throw InvalidArgument("MLP validation data has other dimensions than the training data.");

    std::mt19937_64 rng(options.seed);
    std::normal_distribution<float> gauss(0.0f, 1.0f);
    std::vector<int> sizes{static_cast<int>(x.cols())};
    sizes.insert(sizes.end(), options.hidden.begin(), options.hidden.end());
    sizes.push_back(static_cast<int>(y.cols()));
    std::vector<MlpLayer> layers;
    std::vector<Moments> mw, mb;
    for (size_t l = 0; l + 1 < sizes.size(); ++l) {
        // He initialisation keeps ReLU activations' variance through depth.
        const float sd = std::sqrt(2.0f / static_cast<float>(sizes[l]));
        MlpLayer L;
        L.weights = Eigen::MatrixXf::NullaryExpr(sizes[l + 1], sizes[l], [&] { return sd * gauss(rng); });
        L.bias = Eigen::VectorXf::Zero(sizes[l + 1]);
        layers.push_back(std::move(L));
        mw.emplace_back(sizes[l + 1], sizes[l]);
        mb.emplace_back(sizes[l + 1], 1);
    }

    // Column-major sample tables: a batch is a gather of contiguous columns.
    const Eigen::MatrixXf xCols = x.transpose(), yCols = y.transpose();
    const Eigen::MatrixXf xValCols = xVal.transpose(), yValCols = yVal.transpose();
    const Eigen::Index N = xCols.cols();
    std::vector<Eigen::Index> order(static_cast<size_t>(N));
    std::iota(order.begin(), order.end(), Eigen::Index(0));

    MlpFit fit;
    fit.bestValidationLoss = std::numeric_limits<double>::infinity();
    std::vector<MlpLayer> best = layers;
    const bool stopEarly = xValCols.cols() > 0;
    float lr = static_cast<float>(options.learningRate);
    const float decay = static_cast<float>(options.weightDecay);
    long step = 0;
    int stale = 0;
    std::vector<Eigen::MatrixXf> acts;
    Eigen::MatrixXf xb, yb, delta, back, gw;
    for (int epoch = 1; epoch <= options.maxEpochs; ++epoch) {
        std::shuffle(order.begin(), order.end(), rng);
        double sum = 0.0;
        for (Eigen::Index start = 0; start < N; start += options.batch) {
            const Eigen::Index B = std::min<Eigen::Index>(options.batch, N - start);
            xb.resize(xCols.rows(), B);
            yb.resize(yCols.rows(), B);
            for (Eigen::Index j = 0; j < B; ++j) {
                xb.col(j) = xCols.col(order[static_cast<size_t>(start + j)]);
                yb.col(j) = yCols.col(order[static_cast<size_t>(start + j)]);
            }
            forward(layers, xb, acts);
            delta = acts.back() - yb;
            sum += delta.squaredNorm();
            delta *= 2.0f / static_cast<float>(B);
            ++step;
            const float c1 = 1.0f - std::pow(0.9f, static_cast<float>(step));
            const float c2 = 1.0f - std::pow(0.999f, static_cast<float>(step));
            for (size_t l = layers.size(); l-- > 0;) {
                gw.noalias() = delta * acts[l].transpose();
                gw += decay * layers[l].weights;
                const Eigen::MatrixXf gb = delta.rowwise().sum();
                if (l > 0) {
                    // δ_{l−1} = (W_lᵀ δ_l) ⊙ [a_{l−1} > 0], with W_l before its update.
                    back.noalias() = layers[l].weights.transpose() * delta;
                    delta = back.cwiseProduct((acts[l].array() > 0.0f).cast<float>().matrix());
                }
                adamStep(layers[l].weights, gw, mw[l], lr, c1, c2);
                adamStep(layers[l].bias, gb, mb[l], lr, c1, c2);
            }
        }
        MlpEpoch e;
        e.epoch = epoch;
        e.trainLoss = sum / static_cast<double>(N);
        e.validationLoss = meanSquaredError(layers, xValCols, yValCols);
        e.learningRate = lr;
        fit.history.push_back(e);
        if (progress) progress(e);
        if (!std::isfinite(e.trainLoss)) throw DataError("MLP training diverged (non-finite loss): lower the learning rate.");
        if (!stopEarly) continue;
        if (e.validationLoss < fit.bestValidationLoss) {
            fit.bestValidationLoss = e.validationLoss;
            fit.bestEpoch = epoch;
            best = layers;
            stale = 0;
        } else {
            lr *= 0.5f;
            if (++stale >= options.patience) break;
        }
    }
    if (!stopEarly) {
        best = layers;
        fit.bestEpoch = options.maxEpochs;
        fit.bestValidationLoss = std::numeric_limits<double>::quiet_NaN();
    }
    fit.net = Mlp(std::move(best));
    return fit;
}

}  // namespace hf::stats
