// The stages of buildSpeakerModel (model_builder.cpp runs them in order;
// docs/method.md §2–§6), with the state they hand on. Not installed.
//
//   1 shapes      collectShapes        frames with a face → extended 78-point shapes
//   2 meshes      prepareMeshes        per node: preliminary PDM mean → shape-free
//                                      frame + Delaunay mesh, a spill file
//   3 textures    spillTextures        one decoding pass: each node's shape-free
//                                      BGR patch → its spill file
//   4 photometric normalisePhotometry  per node: ḡ, α, β by streaming iterations
//                 keepUsableRows       rows every node can use; mean α, β
//   5 texture PCA buildTexturePcas     per (node, channel) task: grey (normalised
//                                      Y), Y, I, Q by BlockPcaBuilder, then every
//                                      used row projected (grey-level parameters,
//                                      colour look-up rows)
//   6 appearance  buildAppearance      per node: final PDM, colour LUT, W_s, PCA of
//                                      b = [W_s b_x; b_g], c per frame
//                 findMeanings         the c mode best correlated with each feature
//                 buildDetailFromSpill the nodes' detail layers (BuildOptions::detail)
//                                      from the spilled patches, no second decoding
//
// Thread safety: the stages that take `threads` run nodes or tasks on worker
// threads internally (runParallel); each stage is called from one thread.
#pragma once

#include "patch_spill.hpp"

#include "hierface/core/progress.hpp"
#include "hierface/model/detail_builder.hpp"
#include "hierface/model/model_builder.hpp"
#include "hierface/shape/pdm.hpp"
#include "hierface/stats/pca.hpp"
#include "hierface/texture/yiq.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace hf::model::detail {

// One training frame with a usable face.
struct ShapeRow {
    int clip, frame;
    shape::Shape2d ext;  // extendedShape of its landmarks
};

enum Channel { kGrey = 0, kY = 1, kI = 2, kQ = 3 };

// A node while it is being trained.
struct NodeWork {
    const texture::LayoutNode* layout = nullptr;
    NodeModel model;
    std::unique_ptr<PatchSpill> spill;
    Eigen::VectorXd alpha, beta;        // per shape row
    stats::PcaModel pca[4];             // grey, Y, I, Q
    Eigen::MatrixXd greyParams;         // k_g × N (used rows)
    Eigen::MatrixXf coeffs[3];          // N × k for Y, I, Q
};

// Progress of one stage shared by its worker tasks (add() is thread-safe).
class StageProgress {
public:
    StageProgress(const Progress& p, std::string stage, long total) : p_(p), stage_(std::move(stage)), total_(total)
    {
        if (p_) p_(0, total_, stage_);
    }
    void add(long n)
    {
        std::lock_guard<std::mutex> lock(m_);
        done_ += n;
        if (p_) p_(done_, total_, stage_);
    }

private:
    const Progress& p_;
    std::string stage_;
    long total_;
    long done_ = 0;
    std::mutex m_;
};

// Runs task(0..n) on `threads` workers; the first exception is rethrown.
void runParallel(int n, int threads, const std::function<void(int)>& task);

// YIQ rows of the forward matrix as floats, for converting spilled BGR.
struct YiqRows {
    float m[3][3];
    YiqRows()
    {
        const Eigen::Matrix3d& a = texture::rgbToYiqMatrix();
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) m[r][c] = static_cast<float>(a(r, c));
    }
    // Channel `ch` (0 Y, 1 I, 2 Q) of a BGR pixel.
    float at(int ch, const std::uint8_t* bgr) const
    {
        return m[ch][0] * bgr[2] + m[ch][1] * bgr[1] + m[ch][2] * bgr[0];
    }
};

// 1: the frames with a finite face at or above options.minConfidence and
// usable eye corners, in clip and frame order; the corpus size and rate from
// the first clip. Counts the others in `report`. Throws hf::DataError below
// 3 rows.
std::vector<ShapeRow> collectShapes(const std::vector<TrainingClip>& clips, const BuildOptions& options,
                                    CorpusSummary& corpus, BuildReport& report);

// 2: one NodeWork per layout node: its points, reference frame, mesh and
// warp from a preliminary PDM of `rows`, and an empty spill file in
// `scratchDir`. Throws hf::DataError when a mean shape cannot be meshed or
// covers fewer than 4 pixels.
std::vector<NodeWork> prepareMeshes(const texture::Layout& layout, const std::vector<ShapeRow>& rows,
                                    const shape::PdmOptions& pdm, const std::string& scratchDir);

// 3: decodes every clip once and spills each node's shape-free BGR patch of
// every row (zeros for rows the video did not deliver), read with
// `sampling`. Returns per row whether it was sampled; records clip ids and
// frame counts in `corpus` and unreadable or mismatched clips as warnings.
std::vector<char> spillTextures(const std::vector<TrainingClip>& clips, FrameSource& frames,
                                const std::vector<ShapeRow>& rows, std::vector<NodeWork>& work,
                                shape::Interpolation sampling, const Progress& progress, CorpusSummary& corpus,
                                BuildReport& report);

// 4: per node, ḡ (greyReference) and every valid row's α, β (luminance
// mean β, α = (g − β)·ḡ), streaming the spill `chunk` rows at a time.
// Throws hf::DataError when a node's patches are all flat or the iteration
// fails.
void normalisePhotometry(std::vector<NodeWork>& work, const std::vector<char>& valid, int chunk, int threads);

// 4: drops from `valid` every row some node gives α ≤ 0 (a bad track);
// returns the rows left (counted as skipped otherwise), sets each node's
// mean α, β over them and records them in `corpus`. Throws hf::DataError
// below 3 rows.
std::vector<std::int64_t> keepUsableRows(std::vector<NodeWork>& work, std::vector<char>& valid,
                                         const std::vector<ShapeRow>& rows, CorpusSummary& corpus,
                                         BuildReport& report);

// 5: the grey, Y, I and Q PCAs of every node and the projections of the used
// rows (greyParams, coeffs), biggest nodes first.
void buildTexturePcas(std::vector<NodeWork>& work, const std::vector<std::int64_t>& used, int chunk,
                      const BuildOptions& options, int threads, const Progress& progress);

// 6: the node's final PDM, texture models, colour LUT, appearance model and
// training parameters c.
void buildAppearance(NodeWork& w, const std::vector<ShapeRow>& rows, const std::vector<std::int64_t>& used,
                     const shape::PdmOptions& pdm, double energy);

// 6: per feature the node can measure, the c mode best correlated with it
// over the used rows (docs/method.md §5).
void findMeanings(NodeModel& n, const std::vector<ShapeRow>& rows, const std::vector<std::int64_t>& used);

// 6 (nodes with a DetailRequest): the layer of `options` built from the
// node's own spilled patches of the used rows (the frames it was trained on,
// read as BuildOptions::sampling says), into w.model.detail. Needs the
// node's LUT and training parameters (after buildAppearance) and its spill.
void buildDetailFromSpill(NodeWork& w, const std::vector<std::int64_t>& used, const DetailOptions& options);

}  // namespace hf::model::detail
