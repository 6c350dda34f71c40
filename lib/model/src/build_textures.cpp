// Model build stage 3: one decoding pass sampling every node's shape-free
// patch of every training row into its spill file. Sampling a node costs a
// fraction of decoding the frame, so it runs inline with per-node buffers
// reused.
#include "build_stages.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>

namespace hf::model::detail {

namespace {

// The masked pixels of a shape-free patch, BGR, packed in row order.
void packMasked(const cv::Mat& patch, const cv::Mat& mask, std::uint8_t* out)
{
    for (int y = 0; y < patch.rows; ++y) {
        const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
        const std::uint8_t* px = patch.ptr<std::uint8_t>(y);
        for (int x = 0; x < patch.cols; ++x)
            if (m[x]) {
                out[0] = px[3 * x];
                out[1] = px[3 * x + 1];
                out[2] = px[3 * x + 2];
                out += 3;
            }
    }
}

}  // namespace

std::vector<char> spillTextures(const std::vector<TrainingClip>& clips, FrameSource& frames,
                                const std::vector<ShapeRow>& rows, std::vector<NodeWork>& work,
                                shape::Interpolation sampling, const Progress& progress, CorpusSummary& corpus,
                                BuildReport& report)
{
    std::vector<char> valid(rows.size(), 0);
    StageProgress sp(progress, "textures", static_cast<long>(rows.size()));
    std::vector<std::vector<std::uint8_t>> zero(work.size());
    for (size_t k = 0; k < work.size(); ++k) zero[k].assign(work[k].spill->recordBytes(), 0);
    std::vector<cv::Mat> patch(work.size());
    std::vector<std::vector<std::uint8_t>> record(work.size());
    for (size_t k = 0; k < work.size(); ++k) record[k].resize(work[k].spill->recordBytes());
    size_t next = 0;
    cv::Mat bgr;
    for (size_t c = 0; c < clips.size(); ++c) {
        int frameNo = 0, read = 0;
        const size_t first = next;
        try {
            frames.open(static_cast<int>(c));
            while (next < rows.size() && rows[next].clip == static_cast<int>(c)) {
                if (!frames.next(bgr)) break;
                ++read;
                if (frameNo++ != rows[next].frame) continue;
                if (bgr.type() != CV_8UC3) throw DataError("frames must be 8-bit BGR");
                for (size_t k = 0; k < work.size(); ++k) {
                    work[k].model.warp->sample(bgr, selectPoints(rows[next].ext, work[k].model.points), patch[k],
                                               sampling);
                    packMasked(patch[k], work[k].model.warp->mask(), record[k].data());
                    work[k].spill->append(record[k].data());
                }
                valid[next] = 1;
                ++next;
                sp.add(1);
            }
            while (frames.next(bgr)) ++read;
        } catch (const Error& e) {
            report.warnings.push_back("clip " + clips[c].id + ": " + e.what() + " (its remaining frames are skipped)");
        }
        // Rows of this clip the video did not deliver keep their slot.
        while (next < rows.size() && rows[next].clip == static_cast<int>(c)) {
            for (size_t k = 0; k < work.size(); ++k) work[k].spill->append(zero[k].data());
            ++next;
            sp.add(1);
        }
        const long missing = static_cast<long>(std::count(valid.begin() + first, valid.begin() + next, 0));
        if (missing > 0)
            report.warnings.push_back("clip " + clips[c].id + ": " + std::to_string(missing) +
                                      " frames with landmarks were not delivered by the video (landmark file longer "
                                      "than the clip?)");
        const long trackFrames = static_cast<long>(clips[c].track.frames.size());
        if (read > trackFrames)
            report.warnings.push_back("clip " + clips[c].id + ": the video has " + std::to_string(read) +
                                      " frames, its landmark file " + std::to_string(trackFrames) +
                                      "; frames beyond the landmarks are not used");
        corpus.clipIds.push_back(clips[c].id);
        corpus.clipFrames.push_back(read);
    }
    for (auto& w : work) w.spill->flush();
    return valid;
}

}  // namespace hf::model::detail
