#include "hierface/audio/speech_pca.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace hf::audio {

namespace {

void checkDims(const MfccOptions& mfcc, const stats::PcaModel& pca)
{
    const int d = mfcc.outputDims();
    if (pca.dims() != d || pca.basis().rows() != d || pca.basis().cols() != pca.modes() ||
        pca.modes() < 1 || pca.modes() > d)
        throw InvalidArgument("Speech PCA of " + std::to_string(pca.dims()) + " dims × " +
                              std::to_string(pca.modes()) + " modes does not fit MFCC features of " +
                              std::to_string(d) + " values.");
}

}  // namespace

SpeechModel::SpeechModel(const MfccOptions& mfcc, CmnMode cmn, int cmnWindowFrames,
                         stats::PcaModel pca)
    : SpeechModel(mfcc, cmn, cmnWindowFrames, Eigen::VectorXd::Ones(mfcc.outputDims()), std::move(pca))
{
}

SpeechModel::SpeechModel(const MfccOptions& mfcc, CmnMode cmn, int cmnWindowFrames, Eigen::VectorXd scale,
                         stats::PcaModel pca)
    : SpeechModel(mfcc, cmn, CvnMode::None, cmnWindowFrames, std::move(scale), std::move(pca))
{
}

SpeechModel::SpeechModel(const MfccOptions& mfcc, CmnMode cmn, CvnMode cvn, int cmnWindowFrames, Eigen::VectorXd scale,
                         stats::PcaModel pca)
    : mfcc_(mfcc), cmn_(cmn), cvn_(cvn), cmnWindowFrames_(cmnWindowFrames), scale_(std::move(scale)), pca_(std::move(pca))
{
    mfcc_.validate();
    checkCvnMode(cmn_, cvn_);
    if (cmnWindowFrames < 1)
        throw InvalidArgument("CMN window of " + std::to_string(cmnWindowFrames) +
                              " frames must be at least 1.");
    checkDims(mfcc_, pca_);
    if (scale_.size() != pca_.dims() || !scale_.allFinite() || (scale_.array() <= 0.0).any())
        throw InvalidArgument("The speech model's per-coefficient scale must hold " + std::to_string(pca_.dims()) +
                              " positive finite values.");
}

SpeechModel SpeechModel::fit(const std::vector<Eigen::MatrixXf>& features,
                             const MfccOptions& mfcc, CmnMode cmn, double energy,
                             int cmnWindowFrames, bool standardise, CvnMode cvn)
{
    mfcc.validate();
    checkCvnMode(cmn, cvn);
    const int d = mfcc.outputDims();
    Eigen::Index rows = 0;
    for (size_t i = 0; i < features.size(); ++i) {
        if (features[i].cols() != d)
            throw InvalidArgument("Speech feature matrix " + std::to_string(i) + " has " +
                                  std::to_string(features[i].cols()) + " columns; the MFCC "
                                  "options give " + std::to_string(d) + ".");
        for (Eigen::Index r = 0; r < features[i].rows(); ++r)
            rows += features[i].row(r).allFinite() ? 1 : 0;
    }
    if (rows < 2)
        throw DataError("Speech PCA needs at least two finite feature frames; got " +
                        std::to_string(rows) + ".");

    Eigen::MatrixXd data(d, rows);  // one frame per column (stats convention)
    Eigen::Index c = 0;
    for (const auto& f : features)
        for (Eigen::Index r = 0; r < f.rows(); ++r)
            if (f.row(r).allFinite())
                data.col(c++) = f.row(r).transpose().cast<double>();

    Eigen::VectorXd scale = Eigen::VectorXd::Ones(d);
    if (standardise) {
        const Eigen::VectorXd mean = data.rowwise().mean();
        const Eigen::VectorXd sd = ((data.colwise() - mean).rowwise().squaredNorm() / double(rows)).cwiseSqrt();
        for (int i = 0; i < d; ++i) scale(i) = sd(i) > 1e-12 ? 1.0 / sd(i) : 1.0;
        data = scale.asDiagonal() * data;
    }
    stats::PcaOptions options;
    options.energy = energy;
    return SpeechModel(mfcc, cmn, cvn, cmnWindowFrames, std::move(scale), stats::fitPca(data, options));
}

Eigen::MatrixXf SpeechModel::features(const std::vector<float>& samples) const
{
    return speechFeatures(samples, mfcc_, cmn_, cmnWindowFrames_, cvn_);
}

Eigen::MatrixXd SpeechModel::apply(const Eigen::MatrixXf& features) const
{
    if (features.cols() != featureDims())
        throw InvalidArgument("Speech features have " + std::to_string(features.cols()) +
                              " columns; the speech model expects " +
                              std::to_string(featureDims()) + ".");
    // (c - m̄)ᵀ M for all rows at once.
    Eigen::MatrixXd out =
        ((features.cast<double>() * scale_.asDiagonal()).rowwise() - pca_.mean().transpose()) * pca_.basis();
    for (Eigen::Index r = 0; r < features.rows(); ++r)
        if (!features.row(r).allFinite())
            out.row(r).setConstant(std::numeric_limits<double>::quiet_NaN());
    return out;
}

void SpeechModel::applyFrame(const float* feature, double* out) const
{
    const int d = featureDims(), k = modes();
    const Eigen::MatrixXd& basis = pca_.basis();
    const Eigen::VectorXd& mean = pca_.mean();
    for (int j = 0; j < k; ++j) {
        double acc = 0.0;
        for (int i = 0; i < d; ++i)
            acc += basis(i, j) * (double(feature[i]) * scale_(i) - mean(i));
        out[j] = acc;
    }
}

void SpeechModel::save(io::ModelWriter& w) const
{
    const std::string g = kSpeechGroup;
    w.resetGroup(g);
    w.writeVector(g + "/mean", pca_.mean());
    w.writeMatrix(g + "/basis", pca_.basis());
    w.writeVector(g + "/eigenvalues", pca_.eigenvalues());
    w.writeVector(g + "/scale", scale_);
    w.setAttribute(g, "version", std::int64_t(kSpeechModelVersion));
    w.setAttribute(g, "totalVariance", pca_.totalVariance());
    w.setAttribute(g, "count", std::int64_t(pca_.count()));
    w.setAttribute(g, "cmn", std::string(cmnModeName(cmn_)));
    w.setAttribute(g, "cvn", std::string(cvnModeName(cvn_)));
    w.setAttribute(g, "cmnWindowFrames", std::int64_t(cmnWindowFrames_));
    w.setAttribute(g, "sampleRate", std::int64_t(mfcc_.sampleRate));
    w.setAttribute(g, "frameLengthMs", mfcc_.frameLengthMs);
    w.setAttribute(g, "frameShiftMs", mfcc_.frameShiftMs);
    w.setAttribute(g, "numFilters", std::int64_t(mfcc_.numFilters));
    w.setAttribute(g, "numCeps", std::int64_t(mfcc_.numCeps));
    w.setAttribute(g, "lowFreq", mfcc_.lowFreq);
    w.setAttribute(g, "highFreq", mfcc_.highFreq);
    w.setAttribute(g, "preEmphasis", mfcc_.preEmphasis);
    w.setAttribute(g, "deltas", std::int64_t(mfcc_.deltas ? 1 : 0));
    w.setAttribute(g, "deltaDeltas", std::int64_t(mfcc_.deltaDeltas ? 1 : 0));
    w.setAttribute(g, "energyFloor", mfcc_.energyFloor);
}

SpeechModel SpeechModel::load(const io::ModelReader& r)
{
    const std::string g = kSpeechGroup;
    r.require(g);
    auto fail = [&](const std::string& msg) -> FormatError {
        return FormatError(withPath(r.path(), "group " + g + ": " + msg));
    };
    auto need = [&](const char* name) {
        if (!r.hasAttribute(g, name))
            throw fail(std::string("attribute '") + name + "' is missing.");
    };
    auto integer = [&](const char* name) {
        need(name);
        return r.intAttribute(g, name);
    };
    auto real = [&](const char* name) {
        need(name);
        return r.doubleAttribute(g, name);
    };
    auto flag = [&](const char* name) {
        const std::int64_t v = integer(name);
        if (v != 0 && v != 1)
            throw fail(std::string("attribute '") + name + "' = " + std::to_string(v) +
                       " is not 0 or 1.");
        return v == 1;
    };
    auto smallInt = [&](const char* name) {
        const std::int64_t v = integer(name);
        if (v < 0 || v > 1000000)
            throw fail(std::string("attribute '") + name + "' = " + std::to_string(v) +
                       " is out of range.");
        return static_cast<int>(v);
    };

    const std::int64_t version = integer("version");
    // Version 1 had no per-coefficient scale (all ones), version 2 no CVN.
    if (version < 1 || version > kSpeechModelVersion)
        throw fail("unknown speech model version " + std::to_string(version) + " (this build reads 1 to " +
                   std::to_string(kSpeechModelVersion) + ").");

    MfccOptions m;
    m.sampleRate = smallInt("sampleRate");
    m.frameLengthMs = real("frameLengthMs");
    m.frameShiftMs = real("frameShiftMs");
    m.numFilters = smallInt("numFilters");
    m.numCeps = smallInt("numCeps");
    m.lowFreq = real("lowFreq");
    m.highFreq = real("highFreq");
    m.preEmphasis = real("preEmphasis");
    m.deltas = flag("deltas");
    m.deltaDeltas = flag("deltaDeltas");
    m.energyFloor = real("energyFloor");
    try {
        m.validate();
    } catch (const InvalidArgument& e) {
        throw fail(e.what());
    }
    need("cmn");
    CmnMode cmn;
    try {
        cmn = parseCmnMode(r.stringAttribute(g, "cmn"));
    } catch (const InvalidArgument& e) {
        throw fail(e.what());
    }
    CvnMode cvn = CvnMode::None;
    if (version >= 3) {
        need("cvn");
        try {
            cvn = parseCvnMode(r.stringAttribute(g, "cvn"));
            checkCvnMode(cmn, cvn);
        } catch (const InvalidArgument& e) {
            throw fail(e.what());
        }
    }
    const int window = smallInt("cmnWindowFrames");
    if (window < 1)
        throw fail("attribute 'cmnWindowFrames' must be at least 1.");

    const int d = m.outputDims();
    for (const char* name : {"mean", "basis", "eigenvalues"})
        if (!r.has(g + "/" + name))
            throw fail(std::string("dataset '") + name + "' is missing.");
    Eigen::VectorXd mean = r.readVector(g + "/mean", d);
    Eigen::VectorXd eig = r.readVector(g + "/eigenvalues");
    if (eig.size() < 1 || eig.size() > d)
        throw fail("has " + std::to_string(eig.size()) + " eigenvalues for " + std::to_string(d) +
                   "-dimensional features.");
    Eigen::MatrixXd basis = r.readMatrix(g + "/basis", d, static_cast<int>(eig.size()));
    const double total = real("totalVariance");
    const std::int64_t count = integer("count");
    if (!mean.allFinite() || !basis.allFinite() || !eig.allFinite() || !std::isfinite(total) ||
        count < 2)
        throw fail("holds non-finite values or a sample count below 2.");
    Eigen::VectorXd scale = Eigen::VectorXd::Ones(d);
    if (version >= 2) {
        if (!r.has(g + "/scale")) throw fail("dataset 'scale' is missing.");
        scale = r.readVector(g + "/scale", d);
        if (!scale.allFinite() || (scale.array() <= 0.0).any())
            throw fail("dataset 'scale' holds values that are not positive and finite.");
    }
    return SpeechModel(m, cmn, cvn, window, std::move(scale),
                       stats::PcaModel(std::move(mean), std::move(basis), std::move(eig), total,
                                       count));
}

}  // namespace hf::audio
