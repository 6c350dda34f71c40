// Offline decoding of a stream of speech frames with bounded memory, the
// algorithm of the hmcmsynth element: frames are held until the stream ends,
// or until more than `maxSegmentFrames` are held; then the held frames up
// to the quietest frame of the last quarter of the first maxSegmentFrames
// (segmentAtSilences) are decoded as one segment once the frames their
// speech context reaches have arrived, and the frames after the cut stay
// held. Output row t belongs to input frame t.
//
// The output equals Synthesiser::fromFeatures (fromSpeechPca for b_m input)
// of the whole stream with the same maxSegmentFrames, bit for bit, except
// for a GAP frame near a cut whose nearest valid frame lies beyond the
// frames held (it is filled from the nearest held one instead).
//
// Memory: at most maxSegmentFrames + the context frames (+ the context
// frames kept from before the last cut) of input.
//
// Thread safety: one decoder per stream/thread; the Synthesiser it keeps a
// reference to must outlive it.
#pragma once

#include "hierface/speech2face/synthesiser.hpp"

#include <Eigen/Core>

#include <vector>

namespace hf::speech2face {

enum class SpeechInput {
    Features,   // MFCC after the model's CMN (D values, c0 first: cuts go to the quietest frames)
    SpeechPca,  // b_m (the speech PCA's modes): cuts at fixed positions, as fromSpeechPca
};

// What the hmcmsynth element needs of a decoder: StreamingDecoder
// (offline, segments) or FixedLagDecoder (live, fixed_lag_decoder.hpp).
class FrameDecoder {
public:
    virtual ~FrameDecoder() = default;
    virtual void push(const float* frame) = 0;  // nullptr: a GAP frame
    virtual void finish() = 0;                  // every frame's output becomes ready
    virtual void reset() = 0;
    virtual int ready() const = 0;
    virtual Eigen::MatrixXd take() = 0;
    virtual int held() const = 0;
    virtual bool anyValid() const = 0;
};

class StreamingDecoder : public FrameDecoder {
public:
    // Uses synth.maxSegmentFrames (>= 8, else hf::InvalidArgument).
    StreamingDecoder(const Synthesiser& synth, SpeechInput input, int frameDims);

    int frameDims() const { return dims_; }
    int outputDims() const { return synth_.outputDims(); }

    // One frame of frameDims() values; nullptr (or non-finite values) = a
    // GAP frame. May decode a segment (then ready() grows).
    void push(const float* frame) override;
    // The stream ended: decodes every frame held.
    void finish() override;
    // Drops every held and decoded frame: a flush or a new stream.
    void reset() override;

    // Decoded rows not taken yet (ready() × outputDims()), in input order;
    // take() hands them over and forgets them.
    int ready() const override { return static_cast<int>(out_.size() / size_t(outputDims())); }
    Eigen::MatrixXd take() override;

    int held() const override { return static_cast<int>(held_.size() / size_t(dims_)); }  // frames not decoded yet
    bool anyValid() const override { return anyValid_; }  // a valid frame has arrived since reset()

private:
    // Decodes held frames [0, cut) with the kept history and the frames
    // after them as context, then keeps the last context frames as history.
    void decodeHead(int cut);
    int nextCut() const;  // where segmentAtSilences cuts the held frames (held() > maxSegmentFrames)

    const Synthesiser& synth_;
    SpeechInput input_;
    int dims_;
    std::vector<float> history_, held_;  // row-major frames
    std::vector<double> out_;            // row-major decoded rows
    bool anyValid_ = false;
};

}  // namespace hf::speech2face
