// Synthetic training clips for model tests: a few GRID sentences spoken by
// the synthetic speaker, with their exact landmark tracks, and a
// FrameSource that renders the frames on demand (no codec in the loop).
#pragma once

#include "hierface/model/model_builder.hpp"
#include "hierface/model/speaker_model.hpp"
#include "hierface/synthetic/speaker.hpp"

#include <memory>
#include <vector>

namespace hf::test {

struct SyntheticCorpus {
    std::unique_ptr<synthetic::SyntheticSpeaker> speaker;
    std::vector<synthetic::SyntheticClip> clips;
    std::vector<model::TrainingClip> training;
};

// Four clips (bbaf2n, lrwz9s, pgbk8p, sbil5a) of speaker seed 11, made once.
const SyntheticCorpus& syntheticCorpus();

class RenderedFrames : public model::FrameSource {
public:
    // `limit` >= 0 ends every clip after that many frames.
    explicit RenderedFrames(const SyntheticCorpus& c, int limit = -1) : c_(c), limit_(limit) {}
    void open(int index) override;
    bool next(cv::Mat& bgr) override;

private:
    const SyntheticCorpus& c_;
    int limit_;
    int clip_ = 0, next_ = 0;
};

// Build options with small PCA blocks, so eigenspace merging is exercised.
model::BuildOptions smallBlockOptions(const std::string& layout);

// Model 1 built once per process from the synthetic corpus' training clips
// (the render tests' shared fixture).
std::shared_ptr<const model::SpeakerModel> syntheticModel1();

}  // namespace hf::test
