// Cepstral variance normalisation (CVN), per coefficient, beside CMN
// (docs/method.md §7): after the mean is removed each coefficient is
// divided by an estimate of its s.d., so that another voice or channel
// whose cepstra spread wider or narrower than the training speaker's
// reaches the speech PCA at the width the models saw.
//
//   utterance  the s.d. of each coefficient over the utterance's finite
//              frames (with utterance CMN; holds the stream until its end)
//   running    a causal estimate for live input (with running CMN): the
//              s.d. over the last `window` SPEECH frames, floored at half
//              the s.d. over the last `window` frames of any kind.
//
// Why the running estimate gates: in a pause longer than the window the
// plain window s.d. shrinks to the noise floor's, and dividing by it would
// blow the pause up to unit-variance noise (the face would talk in the
// silence). A frame counts as speech when its level (c0 as mean log mel
// energy, in dB) is within kGateDb of a peak that follows the loudest recent
// frame and decays by kPeakDecayDb per frame, so a pause neither enters the
// estimate nor changes it, yet a speaker who gets quieter is followed within
// seconds (only a drop of more than kGateDb is followed slowly, at
// kPeakDecayDb). The all-frames floor bounds the start of a stream, when few
// speech frames are known: the output never exceeds what half the plain
// window s.d. would give.
//
// Thread safety: RunningCvn is not thread-safe (one per stream); the free
// functions are.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <string>

namespace hf::audio {

enum class CmnMode { None, Utterance, Running };
enum class CvnMode { None, Utterance, Running };

// "none" | "utterance" | "running"; anything else throws hf::InvalidArgument.
CvnMode parseCvnMode(const std::string& name);
const char* cvnModeName(CvnMode mode);

// Variance normalisation needs the mean removed over the same frames: CVN
// must be none or the CMN's mode (hf::InvalidArgument naming both else).
void checkCvnMode(CmnMode cmn, CvnMode cvn);

// The CVN of the same kind as `cmn` (none for none): the default, because
// the measured choice is "normalise the variance wherever the mean is"
// (docs/method.md §7: no loss for the training speaker, closer for another).
CvnMode cvnLike(CmnMode cmn);

// parseCvnMode, plus "auto" = cvnLike(cmn); the result is checked against
// `cmn` (checkCvnMode). What the command line's --cvn takes.
CvnMode resolveCvnMode(const std::string& name, CmnMode cmn);

// Divides each column by its s.d. over the finite rows (features already
// mean-normalised, e.g. by applyUtteranceCmn). A column whose s.d. is below
// kMinSd (digital silence: a constant column) is left as it is.
void applyUtteranceCvn(Eigen::MatrixXf& features);

class RunningCvn {
public:
    static constexpr double kGateDb = 30.0;       // speech: within 30 dB of the peak
    // Per frame: 1 dB/s at 50 Hz. 0.05 let a pause 32 dB below the median
    // speech in after ~3 s (LJ001-0001 with 8 s of its own background).
    static constexpr double kPeakDecayDb = 0.02;
    static constexpr double kFloorFraction = 0.5;  // of the all-frames s.d.
    static constexpr double kMinSd = 1e-4;         // below: a constant column

    // `numFilters` converts c0 (column 0) into a level in dB. Throws
    // hf::InvalidArgument unless dims, windowFrames and numFilters are >= 1.
    RunningCvn(int dims, int windowFrames, int numFilters);
    // Adds `raw` (the frame BEFORE mean removal; skipped when non-finite)
    // to the estimates.
    void update(const float* raw);
    // Divides the mean-normalised `frame` by the current s.d. estimate.
    void apply(float* frame) const;
    void reset();
    // Frames the estimate holds: speech frames, and frames of any kind.
    long speechFrames() const { return speech_.frames(); }
    long allFrames() const { return all_.frames(); }

private:
    // Sum and sum of squares of the last `window` vectors pushed.
    class Window {
    public:
        Window(int dims, int window);
        void push(const Eigen::VectorXd& x);
        void clear();
        long frames() const { return long(history_.size()); }
        double sd(int i) const;  // 0 when empty

    private:
        int window_;
        long pushesSinceResum_ = 0;
        std::deque<Eigen::VectorXd> history_;
        Eigen::VectorXd sum_, sumSq_;
    };

    int dims_;
    double dbPerC0_;  // level in dB = dbPerC0_ · c0
    double peak_;     // dB; -inf before the first frame
    Window speech_, all_;
    Eigen::VectorXd scratch_;
};

}  // namespace hf::audio
