#include "hierface/speech2face/mlp_regression.hpp"

#include "hierface/core/error.hpp"

#include <cmath>

namespace hf::speech2face {

void MlpRegressionOptions::validate() const
{
    context.validate();
    net.validate();
    if (validationEvery < 0 || validationEvery == 1)
        throw InvalidArgument("The MLP's validation interval must be 0 (none) or at least 2 utterances.");
    if (ensemble < 1 || ensemble > 32) throw InvalidArgument("The MLP ensemble must have 1 to 32 networks.");
}

namespace {

// Valid frames of `utterances` (context added) split into training and
// held-out rows.
struct Frames {
    std::vector<Eigen::RowVectorXd> trainX, trainY, valX, valY;
};

Frames collect(const std::vector<Utterance>& utterances, const MlpRegressionOptions& o)
{
    Frames f;
    for (size_t i = 0; i < utterances.size(); ++i) {
        const Utterance& u = utterances[i];
        if (u.frames() == 0) continue;
        const Eigen::MatrixXd x = withContext(u.speech, o.context);
        const bool held = o.validationEvery > 0 && utterances.size() >= static_cast<size_t>(o.validationEvery) &&
                          i % static_cast<size_t>(o.validationEvery) == static_cast<size_t>(o.validationEvery - 1);
        for (int t = 0; t < u.frames(); ++t) {
            if (!x.row(t).allFinite() || !u.appearance.row(t).allFinite()) continue;
            (held ? f.valX : f.trainX).push_back(x.row(t));
            (held ? f.valY : f.trainY).push_back(u.appearance.row(t));
        }
    }
    return f;
}

Eigen::MatrixXf stack(const std::vector<Eigen::RowVectorXd>& rows, Eigen::Index cols)
{
    Eigen::MatrixXf m(static_cast<Eigen::Index>(rows.size()), cols);
    for (size_t r = 0; r < rows.size(); ++r) m.row(static_cast<Eigen::Index>(r)) = rows[r].cast<float>();
    return m;
}

}  // namespace

MlpRegression MlpRegression::train(const std::vector<Utterance>& utterances, const MlpRegressionOptions& options,
                                   const Progress& progress)
{
    options.validate();
    const Frames f = collect(utterances, options);
    if (f.trainX.empty()) throw DataError("No valid frame (finite speech and appearance) to train the MLP on.");
    const Eigen::Index S = f.trainX.front().size(), d = f.trainY.front().size();
    Eigen::MatrixXf x = stack(f.trainX, S), y = stack(f.trainY, d);
    Eigen::MatrixXf xv = stack(f.valX, S), yv = stack(f.valY, d);

    MlpRegression m;
    m.options_ = options;
    m.inputMean_ = x.colwise().mean();
    const Eigen::RowVectorXf sd = ((x.rowwise() - m.inputMean_).cwiseAbs2().colwise().mean()).cwiseSqrt();
    m.inputInvSd_ = sd.unaryExpr([](float s) { return s > 1e-8f ? 1.0f / s : 1.0f; });
    const Eigen::RowVectorXf yMean = y.colwise().mean();
    const float scale = ((y.rowwise() - yMean).cwiseAbs2().colwise().mean()).cwiseSqrt().mean();
    m.outputScale_ = scale > 1e-12f ? scale : 1.0f;
    auto inputs = [&](Eigen::MatrixXf& a) { a = (a.rowwise() - m.inputMean_).array().rowwise() * m.inputInvSd_.array(); };
    inputs(x);
    if (xv.rows() > 0) inputs(xv);
    y /= m.outputScale_;
    yv /= m.outputScale_;
    Eigen::MatrixXf averaged = Eigen::MatrixXf::Zero(xv.rows(), yv.cols());
    for (int k = 0; k < options.ensemble; ++k) {
        stats::MlpOptions net = options.net;
        net.seed = options.net.seed + static_cast<std::uint64_t>(k);
        stats::MlpFit fit = stats::trainMlp(x, y, xv, yv, net, [&](const stats::MlpEpoch& e) {
            if (progress) progress(k, e);
        });
        if (k == 0) m.bestEpoch_ = fit.bestEpoch;
        if (xv.rows() > 0) averaged += fit.net.predict(xv);
        m.nets_.push_back(std::move(fit.net));
    }
    m.validationLoss_ = xv.rows() > 0 ? (averaged / float(options.ensemble) - yv).squaredNorm() / double(xv.rows())
                                      : std::nan("");
    return m;
}

Eigen::MatrixXd MlpRegression::predict(const Eigen::MatrixXd& speech) const
{
    if (speech.cols() != speechDims())
        throw InvalidArgument("The MLP takes speech vectors of " + std::to_string(speechDims()) + " values; " +
                              std::to_string(speech.cols()) + " were given.");
    const Eigen::MatrixXf x =
        (speech.cast<float>().rowwise() - inputMean_).array().rowwise() * inputInvSd_.array();
    Eigen::MatrixXf sum = nets_.front().predict(x);
    for (size_t k = 1; k < nets_.size(); ++k) sum += nets_[k].predict(x);
    return (sum * (outputScale_ / float(nets_.size()))).cast<double>();
}

}  // namespace hf::speech2face
