// Mel-frequency cepstral coefficients (docs/method.md §7) and cepstral mean
// normalisation, framed for streaming: the caller feeds exactly one frame
// of samples at a time (the GStreamer element cuts them with a GstAdapter)
// or a whole signal at once.
//
// Analysis (validated against sphinx_fe -transform dct, tests/data/mfcc):
//   symmetric Hamming window 0.54 - 0.46 cos(2πn/(L-1)) of L = frameLength()
//   samples, zero-padded to fftSize(); POWER spectrum |X_k|² (k = 0..fft/2);
//   numFilters triangular filters of peak 1, edges equally spaced on the
//   HTK mel scale 2595 log10(1 + f/700) between lowFreq and highFreq;
//   natural log of max(energy, energyFloor); orthonormal DCT-II
//   c_i = sqrt((2 - δ_i0)/M) Σ_m log E_m cos(π i (m + ½) / M); c0 included.
//   Samples are expected in [-1, 1] (not int16 units: sphinx_fe's c0 is
//   larger by sqrt(M)·ln(32768²)).
//
// Thread safety: an Mfcc object keeps scratch buffers; use one per thread.
#pragma once

#include "hierface/audio/cvn.hpp"

#include <Eigen/Core>
#include <deque>
#include <memory>
#include <string>
#include <vector>

namespace hf::audio {

struct MfccOptions {
    int sampleRate = 16000;       // Hz; 8000..96000
    double frameLengthMs = 20.0;  // analysis window (Hamming)
    double frameShiftMs = 20.0;   // hop; 20 ms = 50 Hz
    int numFilters = 26;          // triangular mel filters
    int numCeps = 13;             // cepstra kept, c0 included
    double lowFreq = 0.0;         // lowest filter edge, Hz
    double highFreq = 0.0;        // highest filter edge, Hz; 0 = Nyquist
    double preEmphasis = 0.0;     // y[n] = x[n] - k x[n-1]; 0 = off
    bool deltas = false;          // append Δ (regression over ±2 frames)
    bool deltaDeltas = false;     // append ΔΔ (needs deltas)
    // Floor on filter energies before the log. 1e-10 is below the
    // quantisation noise of 16-bit audio, so it only bites on digital silence.
    double energyFloor = 1e-10;

    int frameLength() const;   // samples per window
    int frameShift() const;    // samples per hop
    int fftSize() const;       // next power of two >= frameLength()
    // Values per output frame: numCeps × (1 + deltas + deltaDeltas).
    int outputDims() const;
    // Throws hf::InvalidArgument naming the first bad field.
    void validate() const;
};

// HTK mel scale.
double hzToMel(double hz);
double melToHz(double mel);

// Static (no Δ) MFCC of single frames.
class Mfcc {
public:
    // Validates the options (hf::InvalidArgument) and precomputes tables.
    explicit Mfcc(const MfccOptions& options);
    Mfcc(const Mfcc&) = delete;
    Mfcc& operator=(const Mfcc&) = delete;

    const MfccOptions& options() const { return options_; }

    // `frame` holds frameLength() samples in [-1, 1]; writes numCeps values.
    // Returns false (and writes NaN) when a sample is NaN or Inf.
    // With preEmphasis > 0 the sample before the window is remembered from
    // the previous call (sample frameShift()-1 of that frame), so feeding
    // consecutive windows one hop apart equals computeAll(); call reset()
    // when a new stream starts. Allocates nothing.
    bool compute(const float* frame, float* ceps);

    // As compute() but stops after the log: writes numFilters values.
    bool computeLogMel(const float* frame, float* logMel);

    // Forgets the pre-emphasis history (start of a new stream).
    void reset() { previousSample_ = 0.0f; }

    // Centre frequency of each mel filter, Hz (numFilters values).
    std::vector<double> filterCentresHz() const;

    // Whole signal: ⌈N / frameShift⌉ frames (the last partial window is
    // zero-padded), numCeps columns (plus Δ/ΔΔ when enabled). Rows whose
    // window held non-finite samples are NaN (and so are the Δ of their
    // neighbours). Resets the pre-emphasis history before and after.
    Eigen::MatrixXf computeAll(const std::vector<float>& samples);

private:
    MfccOptions options_;
    // precomputed: window, mel filterbank, DCT matrix; scratch buffers
    struct Tables;
    std::shared_ptr<const Tables> tables_;
    std::vector<float> scratch_;
    float previousSample_ = 0.0f;
};

// Number of frames computeAll produces for n samples.
long frameCount(long samples, const MfccOptions& options);

// Appends Δ (and ΔΔ) columns computed with the ±2-frame regression formula
// d_t = Σ_{n=1,2} n (c_{t+n} - c_{t-n}) / 10, edges replicated; ΔΔ is the
// same formula applied to Δ. Input frames × numCeps; output
// frames × numCeps·(2 or 3), columns [c | Δ | ΔΔ].
Eigen::MatrixXf appendDeltas(const Eigen::MatrixXf& ceps, bool deltaDeltas);

// Subtracts the per-column mean of finite rows (utterance CMN).
void applyUtteranceCmn(Eigen::MatrixXf& features);

// Running CMN for live input: subtracts the mean of the last `window`
// frames seen so far (including the current one).
// Thread safety: not thread-safe; one per stream.
class RunningCmn {
public:
    static constexpr int kDefaultWindowFrames = 150;  // 3 s at 50 Hz
    // Throws hf::InvalidArgument unless dims >= 1 and windowFrames >= 1.
    RunningCmn(int dims, int windowFrames = kDefaultWindowFrames);
    // Updates the mean with `frame` (skipping non-finite frames) and
    // normalises it in place.
    void apply(float* frame);
    void reset();
    int dims() const { return dims_; }
    int windowFrames() const { return window_; }

private:
    int dims_, window_;
    long pushesSinceResum_ = 0;  // the sum is recomputed exactly once per window
    std::deque<Eigen::VectorXd> history_;
    Eigen::VectorXd sum_;
};

// (CmnMode is declared in cvn.hpp beside CvnMode.)
// "none" | "utterance" | "running"; anything else throws hf::InvalidArgument.
CmnMode parseCmnMode(const std::string& name);
const char* cmnModeName(CmnMode mode);

// Applies `mode` to a whole feature matrix (frames × dims) in place:
// utterance = subtract the column means, running = a RunningCmn of
// `windowFrames` fed row by row (what a live stream would see).
void applyCmn(Eigen::MatrixXf& features, CmnMode mode, int windowFrames = RunningCmn::kDefaultWindowFrames);

// applyCmn followed by `cvn` (checkCvnMode: none or the CMN's mode) with the
// same window: utterance = applyUtteranceCvn, running = a RunningCvn updated
// with each raw row before the RunningCmn removes its mean. `numFilters`
// (of the MFCC options) gives running CVN the level of c0. Exactly what
// FeatureStream does frame by frame.
void applyNormalisation(Eigen::MatrixXf& features, CmnMode cmn, CvnMode cvn, int windowFrames, int numFilters);

// The features of a whole signal: MFCC (+Δ/ΔΔ) followed by `cmn` and `cvn`.
Eigen::MatrixXf speechFeatures(const std::vector<float>& samples, const MfccOptions& options, CmnMode cmn,
                               int cmnWindowFrames = RunningCmn::kDefaultWindowFrames, CvnMode cvn = CvnMode::None);

}  // namespace hf::audio
