#include "hierface/audio/mfcc.hpp"
#include "hierface/core/error.hpp"

#include <cmath>
#include <sstream>

namespace hf::audio {

int MfccOptions::frameLength() const
{
    return static_cast<int>(std::lround(frameLengthMs * sampleRate / 1000.0));
}

int MfccOptions::frameShift() const
{
    return static_cast<int>(std::lround(frameShiftMs * sampleRate / 1000.0));
}

int MfccOptions::fftSize() const
{
    int n = 4;
    while (n < frameLength())
        n <<= 1;
    return n;
}

int MfccOptions::outputDims() const
{
    return numCeps * (1 + (deltas ? 1 : 0) + (deltas && deltaDeltas ? 1 : 0));
}

namespace {

[[noreturn]] void bad(const char* field, double value, const char* why)
{
    std::ostringstream s;
    s << "MFCC option " << field << " = " << value << " is invalid: " << why << ".";
    throw InvalidArgument(s.str());
}

}  // namespace

void MfccOptions::validate() const
{
    if (sampleRate < 8000 || sampleRate > 96000)
        bad("sampleRate", sampleRate, "must be 8000..96000 Hz");
    if (!(frameLengthMs > 0.0 && frameLengthMs <= 1000.0) || frameLength() < 16)
        bad("frameLengthMs", frameLengthMs, "must give 16 samples or more and be at most 1000 ms");
    if (!(frameShiftMs > 0.0 && frameShiftMs <= 1000.0) || frameShift() < 1)
        bad("frameShiftMs", frameShiftMs, "must give at least one sample and be at most 1000 ms");
    if (numFilters < 1 || numFilters > 256)
        bad("numFilters", numFilters, "must be 1..256");
    if (numCeps < 1 || numCeps > numFilters)
        bad("numCeps", numCeps, "must be 1..numFilters");
    const double nyquist = sampleRate / 2.0;
    if (!(lowFreq >= 0.0 && lowFreq < nyquist))
        bad("lowFreq", lowFreq, "must be in [0, Nyquist)");
    if (!(highFreq >= 0.0 && highFreq <= nyquist))
        bad("highFreq", highFreq, "must be 0 (Nyquist) or in (lowFreq, Nyquist]");
    if (highFreq != 0.0 && highFreq <= lowFreq)
        bad("highFreq", highFreq, "must be above lowFreq");
    if (!(preEmphasis >= 0.0 && preEmphasis < 1.0))
        bad("preEmphasis", preEmphasis, "must be in [0, 1)");
    // The pre-emphasis history is taken from inside the previous window.
    if (preEmphasis > 0.0 && frameShift() > frameLength())
        bad("frameShiftMs", frameShiftMs, "must not exceed frameLengthMs when pre-emphasis is on");
    if (deltaDeltas && !deltas)
        bad("deltaDeltas", 1, "needs deltas");
    if (!(energyFloor > 0.0 && std::isfinite(energyFloor)))
        bad("energyFloor", energyFloor, "must be positive and finite");
}

long frameCount(long samples, const MfccOptions& options)
{
    if (samples <= 0)
        return 0;
    const long shift = options.frameShift();
    return (samples + shift - 1) / shift;
}

}  // namespace hf::audio
