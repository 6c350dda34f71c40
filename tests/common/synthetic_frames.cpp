#include "synthetic_frames.hpp"

#include "hierface/synthetic/grid_speech.hpp"

#include <algorithm>

namespace hf::test {

const SyntheticCorpus& syntheticCorpus()
{
    static const SyntheticCorpus c = [] {
        SyntheticCorpus s;
        s.speaker = std::make_unique<synthetic::SyntheticSpeaker>(11);
        for (const char* id : {"bbaf2n", "lrwz9s", "pgbk8p", "sbil5a"}) {
            s.clips.push_back(s.speaker->makeClip(synthetic::sentenceFromId(id), 100 + s.clips.size()));
            s.training.push_back({id, s.speaker->truthTrack(s.clips.back(), std::string(id) + ".mpg")});
        }
        return s;
    }();
    return c;
}

void RenderedFrames::open(int index)
{
    clip_ = index;
    next_ = 0;
}

bool RenderedFrames::next(cv::Mat& bgr)
{
    const auto& clip = c_.clips[static_cast<size_t>(clip_)];
    const int n = limit_ >= 0 ? std::min<int>(limit_, static_cast<int>(clip.frames.size()))
                              : static_cast<int>(clip.frames.size());
    if (next_ >= n) return false;
    c_.speaker->renderFrame(clip, next_++, bgr);
    return true;
}

model::BuildOptions smallBlockOptions(const std::string& layout)
{
    model::BuildOptions o;
    o.layout = layout;
    o.blockSize = 60;
    o.maxWorkingModes = 200;
    o.workingEnergy = 1.0;
    return o;
}

std::shared_ptr<const model::SpeakerModel> syntheticModel1()
{
    static const auto m = [] {
        RenderedFrames f(syntheticCorpus());
        return std::make_shared<const model::SpeakerModel>(
            model::buildSpeakerModel(syntheticCorpus().training, f, smallBlockOptions("model1")));
    }();
    return m;
}

}  // namespace hf::test
