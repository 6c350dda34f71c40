#include "hierface/speech2face/synthesiser.hpp"

#include "hierface/core/error.hpp"
#include "hierface/render/temporal_filter.hpp"

#include <algorithm>

namespace hf::speech2face {

std::vector<Segment> segmentAtSilences(const Eigen::VectorXd& energy, int maxFrames)
{
    if (maxFrames < 8) throw InvalidArgument("Segments must be allowed at least 8 frames.");
    const int T = static_cast<int>(energy.size());
    std::vector<Segment> out;
    int begin = 0;
    while (T - begin > maxFrames) {
        const int lo = begin + maxFrames - maxFrames / 4, hi = begin + maxFrames;
        int cut = lo;
        for (int t = lo; t < hi; ++t)
            if (std::isfinite(energy(t)) && (!std::isfinite(energy(cut)) || energy(t) < energy(cut))) cut = t;
        out.push_back({begin, cut});
        begin = cut;
    }
    if (T > begin || out.empty()) out.push_back({begin, T});
    return out;
}

Synthesiser::Synthesiser(const SynthModel& model, const audio::SpeechModel& speech, SynthesisOptions options)
    : model_(model), speech_(speech), options_(options)
{
    if (options_.method == Method::Hmcm && !model_.hmcm)
        throw InvalidArgument("This model's /synth has no HMCM; use method sam.");
    if (options_.method == Method::Sam && !model_.sam)
        throw InvalidArgument("This model's /synth has no SAM; use method hmcm.");
    if (options_.method == Method::Nn) {
        if (!model_.hmcm) throw InvalidArgument("Method nn searches the HMCM's candidate frames; this /synth has no HMCM.");
        nn_ = std::make_shared<KnnRegression>(model_.hmcm->candidateSpeech(),
                                              model_.hmcm->candidateAppearance().cast<double>(), options_.neighbours);
    }
    if (options_.method == Method::Mlp && !model_.mlp)
        throw InvalidArgument("This model's /synth has no MLP (trained before method mlp existed, or with --no-mlp); "
                              "retrain it with `hierface synth` or use method hmcm.");
    if (options_.hmcm.viterbi.beam < 1 || !(options_.hmcm.viterbi.joinWeight >= 0.0))
        throw InvalidArgument("The Viterbi search needs a beam >= 1 and a join weight >= 0.");
}

const SpeechContext& Synthesiser::context() const
{
    return options_.method == Method::Mlp ? model_.mlp->context() : model_.context;
}

Eigen::MatrixXd Synthesiser::decode(const Eigen::MatrixXd& speech) const
{
    Eigen::MatrixXd c = options_.method == Method::Sam   ? model_.sam->synthesise(speech)
                        : options_.method == Method::Nn  ? nn_->predict(speech)
                        : options_.method == Method::Mlp ? model_.mlp->predict(speech)
                                                         : model_.hmcm->synthesise(speech, options_.hmcm);
    if (options_.postFilter) c = render::inverseSdFilter(c);
    return c;
}

Eigen::MatrixXd Synthesiser::fromSpeechPca(const Eigen::MatrixXd& bm) const
{
    return decodeAll(bm, Eigen::VectorXd::Zero(bm.rows()));
}

Eigen::MatrixXd Synthesiser::speechVectors(const Eigen::MatrixXd& bm) const
{
    const Eigen::Index T = bm.rows();
    if (bm.cols() != speech_.modes())
        throw InvalidArgument("Speech-PCA input has " + std::to_string(bm.cols()) + " values per frame; the model's "
                              "speech PCA has " + std::to_string(speech_.modes()) + ".");
    // GAP / non-finite frames take the nearest valid frame's speech.
    std::vector<Eigen::Index> valid;
    for (Eigen::Index t = 0; t < T; ++t)
        if (bm.row(t).allFinite()) valid.push_back(t);
    if (valid.empty()) return {};
    Eigen::MatrixXd filled(T, bm.cols());
    size_t k = 0;
    for (Eigen::Index t = 0; t < T; ++t) {
        while (k + 1 < valid.size() && std::abs(valid[k + 1] - t) <= std::abs(valid[k] - t)) ++k;
        filled.row(t) = bm.row(valid[k]);
    }
    return withContext(filled, context());
}

Eigen::MatrixXd Synthesiser::decodeAll(const Eigen::MatrixXd& bm, const Eigen::VectorXd& energy) const
{
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(bm.rows(), outputDims());
    const Eigen::MatrixXd withCtx = speechVectors(bm);
    if (withCtx.rows() == 0) return out;
    for (const Segment& s : segmentAtSilences(energy, maxSegmentFrames))
        out.middleRows(s.begin, s.end - s.begin) = decode(withCtx.middleRows(s.begin, s.end - s.begin));
    return out;
}

Eigen::MatrixXd Synthesiser::decodeCore(const Eigen::MatrixXd& bm, Segment core) const
{
    if (core.begin < 0 || core.end <= core.begin || core.end > bm.rows())
        throw InvalidArgument("The frames to decode (" + std::to_string(core.begin) + ".." + std::to_string(core.end) +
                              ") are not within the " + std::to_string(bm.rows()) + " frames given.");
    const Eigen::MatrixXd withCtx = speechVectors(bm);
    if (withCtx.rows() == 0) return Eigen::MatrixXd::Zero(core.end - core.begin, outputDims());
    return decode(withCtx.middleRows(core.begin, core.end - core.begin));
}

Eigen::MatrixXd Synthesiser::speechPca(const Eigen::MatrixXf& features) const
{
    // Row by row: a batched product rounds a row differently depending on
    // its position in the batch, and decoding in windows must give exactly
    // the whole utterance's values.
    if (features.cols() != speech_.featureDims()) return speech_.apply(features);  // throws, naming both
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = features;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> bm(features.rows(), speech_.modes());
    for (Eigen::Index t = 0; t < features.rows(); ++t) speech_.applyFrame(rows.row(t).data(), bm.row(t).data());
    return bm;
}

Eigen::MatrixXd Synthesiser::fromFeatures(const Eigen::MatrixXf& features, Segment core) const
{
    return decodeCore(speechPca(features), core);
}

Eigen::MatrixXd Synthesiser::fromSpeechPca(const Eigen::MatrixXd& bm, Segment core) const
{
    return decodeCore(bm, core);
}

Eigen::MatrixXd Synthesiser::fromFeatures(const Eigen::MatrixXf& features) const
{
    // c0 (log energy) places the cuts in pauses.
    Eigen::VectorXd energy = Eigen::VectorXd::Zero(features.rows());
    if (features.cols() > 0) energy = features.col(0).cast<double>();
    return decodeAll(speechPca(features), energy);
}

}  // namespace hf::speech2face
