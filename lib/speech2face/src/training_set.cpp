#include "hierface/speech2face/training_set.hpp"

#include "hierface/core/error.hpp"
#include "hierface/model/speaker_model.hpp"

#include <cmath>
#include <limits>

namespace hf::speech2face {

Eigen::MatrixXd resampleToSpeechRate(const Eigen::MatrixXd& videoParams, double fps, int frames, double speechRate)
{
    if (!(fps > 0.0) || !(speechRate > 0.0) || frames < 0)
        throw InvalidArgument("Resampling appearance parameters needs positive rates and a frame count >= 0.");
    const int n = static_cast<int>(videoParams.rows());
    Eigen::MatrixXd out(frames, videoParams.cols());
    out.setConstant(std::numeric_limits<double>::quiet_NaN());
    if (n == 0) return out;
    for (int j = 0; j < frames; ++j) {
        const double x = j * fps / speechRate;  // fractional video frame index
        const int k = static_cast<int>(std::floor(x));
        const double w = x - k;
        if (k >= n - 1) {
            // Past the last video frame: hold it for up to one frame.
            if (x < n) out.row(j) = videoParams.row(n - 1);
            continue;
        }
        if (w == 0.0) {
            out.row(j) = videoParams.row(k);
            continue;
        }
        if (!videoParams.row(k).allFinite() || !videoParams.row(k + 1).allFinite()) continue;
        out.row(j) = (1.0 - w) * videoParams.row(k) + w * videoParams.row(k + 1);
    }
    return out;
}

std::vector<Eigen::MatrixXd> appearanceByClip(const model::SpeakerModel& model, const std::vector<int>& nodes)
{
    const auto& corpus = model.corpus;
    int d = 0;
    for (int j : nodes) {
        if (j < 0 || j >= static_cast<int>(model.nodes.size())) throw InvalidArgument("Node index out of range.");
        d += static_cast<int>(model.nodes[static_cast<size_t>(j)].trainingParams().cols());
    }
    std::vector<Eigen::MatrixXd> out;
    for (size_t c = 0; c < corpus.clipIds.size(); ++c)
        out.push_back(Eigen::MatrixXd::Constant(corpus.clipFrames[c], d, std::numeric_limits<double>::quiet_NaN()));
    const size_t rows = corpus.frameClip.size();
    int offset = 0;
    for (int j : nodes) {
        const auto& params = model.nodes[static_cast<size_t>(j)].trainingParams();
        if (static_cast<size_t>(params.rows()) != rows)
            throw DataError("Node " + model.nodes[static_cast<size_t>(j)].name + " has " + std::to_string(params.rows()) +
                            " training frames; the corpus table lists " + std::to_string(rows) + ".");
        for (size_t r = 0; r < rows; ++r) {
            const int clip = corpus.frameClip[r], frame = corpus.frameIndex[r];
            if (clip < 0 || clip >= static_cast<int>(out.size()) || frame < 0 || frame >= out[static_cast<size_t>(clip)].rows())
                throw DataError("The model's corpus table names frame " + std::to_string(frame) + " of clip " +
                                std::to_string(clip) + ", which it does not hold.");
            out[static_cast<size_t>(clip)].row(frame).segment(offset, params.cols()) = params.row(static_cast<Eigen::Index>(r)).cast<double>();
        }
        offset += static_cast<int>(params.cols());
    }
    return out;
}

void stackValidFrames(const std::vector<Utterance>& utterances, Eigen::MatrixXd* speech, Eigen::MatrixXd* appearance,
                      std::vector<FrameIndex>* where)
{
    long total = 0;
    int s = 0, d = 0;
    for (const auto& u : utterances) {
        if (u.speech.rows() != u.appearance.rows())
            throw InvalidArgument("Utterance " + u.id + " has " + std::to_string(u.speech.rows()) +
                                  " speech frames but " + std::to_string(u.appearance.rows()) + " appearance frames.");
        if (total == 0 && u.frames() > 0) {
            s = static_cast<int>(u.speech.cols());
            d = static_cast<int>(u.appearance.cols());
        } else if (u.frames() > 0 && (u.speech.cols() != s || u.appearance.cols() != d)) {
            throw InvalidArgument("Utterance " + u.id + " has other dimensions than the first one.");
        }
        for (int t = 0; t < u.frames(); ++t) total += u.valid(t) ? 1 : 0;
    }
    if (speech) speech->resize(total, s);
    if (appearance) appearance->resize(total, d);
    if (where) {
        where->clear();
        where->reserve(static_cast<size_t>(total));
    }
    long r = 0;
    for (int i = 0; i < static_cast<int>(utterances.size()); ++i) {
        const auto& u = utterances[i];
        for (int t = 0; t < u.frames(); ++t) {
            if (!u.valid(t)) continue;
            if (speech) speech->row(r) = u.speech.row(t);
            if (appearance) appearance->row(r) = u.appearance.row(t);
            if (where) where->push_back({i, t});
            ++r;
        }
    }
}

std::vector<FrameRun> consecutiveRuns(const std::vector<FrameIndex>& where)
{
    std::vector<FrameRun> runs;
    const Eigen::Index n = static_cast<Eigen::Index>(where.size());
    Eigen::Index start = 0;
    for (Eigen::Index r = 0; r < n; ++r) {
        const auto& here = where[static_cast<size_t>(r)];
        const bool continues = r + 1 < n && where[static_cast<size_t>(r + 1)].utterance == here.utterance &&
                               where[static_cast<size_t>(r + 1)].frame == here.frame + 1;
        if (continues) continue;
        runs.push_back({start, r + 1 - start});
        start = r + 1;
    }
    return runs;
}

TrainingFrames trainingFrames(const std::vector<Utterance>& utterances, int minFrames, const std::string& model)
{
    TrainingFrames f;
    stackValidFrames(utterances, &f.speech, &f.appearance, &f.where);
    if (f.appearance.rows() < minFrames)
        throw DataError("The " + model + " needs at least " + std::to_string(minFrames) +
                        " frames with both speech and a tracked face; the training set has " +
                        std::to_string(f.appearance.rows()) + ".");
    return f;
}

stats::PcaModel appearanceTruncation(const Eigen::MatrixXd& appearance, double energy)
{
    stats::PcaOptions po;
    po.energy = energy;
    return stats::fitPca(appearance.transpose(), po);
}

}  // namespace hf::speech2face
