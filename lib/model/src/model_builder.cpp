// Training of every node of a layout (docs/method.md §2–§6), in stages:
//   1 shapes     frames with a face → extended 78-point shapes
//   2 meshes     per node: preliminary PDM mean → shape-free frame + Delaunay mesh
//   3 textures   one decoding pass: each node's shape-free BGR patch → spill file
//   4 photometric per node: ḡ, α, β by streaming iterations over the spill
//   5 texture PCA per (node, channel) task: grey (normalised Y), Y, I, Q by
//                BlockPcaBuilder, then a second pass projecting every frame
//                (grey-level parameters, colour look-up rows)
//   6 appearance per node: final PDM, W_s, PCA of b = [W_s b_x; b_g], c per frame,
//                mode meanings
#include "hierface/model/model_builder.hpp"

#include "patch_spill.hpp"

#include "hierface/core/error.hpp"
#include "hierface/shape/procrustes.hpp"
#include "hierface/shape/triangulation.hpp"
#include "hierface/texture/yiq.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <thread>

namespace hf::model {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0)
{
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Shared, thread-safe progress reporting across worker tasks.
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

// Runs tasks[0..n) on `threads` workers; the first exception is rethrown.
void runParallel(int n, int threads, const std::function<void(int)>& task)
{
    std::atomic<int> next{0};
    std::exception_ptr error;
    std::mutex em;
    auto worker = [&] {
        for (;;) {
            const int k = next++;
            if (k >= n) return;
            {
                std::lock_guard<std::mutex> lock(em);
                if (error) return;
            }
            try {
                task(k);
            } catch (...) {
                std::lock_guard<std::mutex> lock(em);
                if (!error) error = std::current_exception();
            }
        }
    };
    const int t = std::max(1, std::min(threads, n));
    std::vector<std::thread> pool;
    for (int k = 1; k < t; ++k) pool.emplace_back(worker);
    worker();
    for (auto& th : pool) th.join();
    if (error) std::rethrow_exception(error);
}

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

enum Channel { kGrey = 0, kY = 1, kI = 2, kQ = 3 };

struct NodeWork {
    const texture::LayoutNode* layout = nullptr;
    NodeModel model;
    std::unique_ptr<detail::PatchSpill> spill;
    Eigen::VectorXd alpha, beta;        // per candidate row
    stats::PcaModel pca[4];             // grey, Y, I, Q
    Eigen::MatrixXd greyParams;         // k_g × N (valid rows)
    Eigen::MatrixXf coeffs[3];          // N × k for Y, I, Q
};

int clampThreads(int t)
{
    const unsigned hw = std::thread::hardware_concurrency();
    return std::max(1, std::min(t, hw ? static_cast<int>(hw) : t));
}

double pearson(const Eigen::VectorXd& a, const Eigen::VectorXd& b)
{
    const Eigen::ArrayXd x = a.array() - a.mean(), y = b.array() - b.mean();
    const double d = std::sqrt((x * x).sum() * (y * y).sum());
    return d > 0 ? (x * y).sum() / d : 0.0;
}

}  // namespace

void BuildOptions::validate() const
{
    if (!(energy > 0.0 && energy <= 1.0)) throw InvalidArgument("--energy must be in (0, 1], got " + std::to_string(energy) + ".");
    if (blockSize < 2) throw InvalidArgument("the PCA block size must be at least 2.");
    if (maxWorkingModes < 1) throw InvalidArgument("the PCA working-mode cap must be at least 1.");
    if (!(workingEnergy >= energy && workingEnergy <= 1.0))
        throw InvalidArgument("the PCA working energy must lie between --energy and 1.");
    if (threads < 1) throw InvalidArgument("--threads must be at least 1.");
    if (minConfidence < 0.0 || minConfidence > 1.0) throw InvalidArgument("--min-confidence must be in [0, 1].");
}

SpeakerModel buildSpeakerModel(const std::vector<TrainingClip>& clips, FrameSource& frames, const BuildOptions& options,
                               const Progress& progress, BuildReport* reportOut)
{
    options.validate();
    if (clips.empty()) throw InvalidArgument("no training clips were given.");
    BuildReport report;
    const int threads = clampThreads(options.threads);
    SpeakerModel model;
    model.energy = options.energy;
    model.layout = texture::resolveLayout(options.layout);
    model.layoutText = (options.layout == "model1" || options.layout == "model2")
                           ? texture::builtinLayoutText(options.layout)
                           : [&] {
                                 std::ifstream in(options.layout);
                                 return std::string(std::istreambuf_iterator<char>(in), {});
                             }();

    // ---- 1 shapes -------------------------------------------------------
    auto t0 = Clock::now();
    struct Row {
        int clip, frame;
        shape::Shape2d ext;
    };
    std::vector<Row> rows;
    for (size_t c = 0; c < clips.size(); ++c) {
        const LandmarkTrack& t = clips[c].track;
        if (c == 0) {
            model.corpus.width = t.width;
            model.corpus.height = t.height;
            model.corpus.fps = t.fpsDen > 0 ? double(t.fpsNum) / t.fpsDen : 25.0;
        }
        for (size_t f = 0; f < t.frames.size(); ++f) {
            const LandmarkFrame& lf = t.frames[f];
            if (!lf.hasFace() || !lf.points.allFinite()) {
                ++report.framesNoFace;
                continue;
            }
            if (lf.confidence < options.minConfidence) {
                ++report.framesSkipped;
                continue;
            }
            try {
                rows.push_back({static_cast<int>(c), static_cast<int>(f), extendedShape(lf.points)});
            } catch (const DataError&) {
                ++report.framesSkipped;  // eye corners coincide: not a usable face
            }
        }
    }
    if (rows.size() < 3)
        throw DataError("only " + std::to_string(rows.size()) + " frames with a face were found in " +
                        std::to_string(clips.size()) + " clip(s); a model needs at least 3.");
    report.stages.push_back({"shapes", since(t0)});

    // ---- 2 meshes -------------------------------------------------------
    t0 = Clock::now();
    shape::PdmOptions pdmOpt;
    pdmOpt.energy = options.energy;
    std::vector<NodeWork> work(model.layout.nodes.size());
    for (size_t k = 0; k < work.size(); ++k) {
        NodeWork& w = work[k];
        const texture::LayoutNode& ln = model.layout.nodes[k];
        w.layout = &ln;
        NodeModel& n = w.model;
        n.name = ln.name;
        n.parent = ln.parent;
        n.children = ln.children;
        n.points = ln.points;
        if (ln.virtualForehead)
            for (int v = 0; v < 10; ++v) n.points.push_back(kNumLandmarks + v);
        n.anchors = ln.anchors;
        n.animated = ln.animated;
        std::vector<shape::Shape2d> shapes;
        shapes.reserve(rows.size());
        for (const Row& r : rows) shapes.push_back(selectPoints(r.ext, n.points));
        const shape::Pdm prelim = shape::Pdm::train(shapes, pdmOpt);
        const shape::ReferenceFrame rf = shape::fitReferenceFrame(prelim.meanShape(), 1);
        n.reference = rf.shape;
        n.frameSize = rf.size;
        try {
            n.triangles = shape::delaunay(rf.shape);
            n.prepareWarp();
        } catch (const InvalidArgument& e) {
            throw DataError("node " + n.name + ": its mean shape cannot be meshed (" + e.what() +
                            "); check the layout's points and the landmark files.");
        }
        if (n.pixels() < 4) throw DataError("node " + n.name + " covers only " + std::to_string(n.pixels()) + " pixels.");
        w.spill = std::make_unique<detail::PatchSpill>(options.scratchDir, static_cast<std::size_t>(n.pixels()) * 3);
    }
    report.stages.push_back({"meshes", since(t0)});

    // ---- 3 textures: one decoding pass ---------------------------------
    t0 = Clock::now();
    std::vector<char> valid(rows.size(), 0);
    {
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
                    // Sampling a node costs a fraction of decoding the frame,
                    // so it runs inline with per-node buffers reused.
                    for (size_t k = 0; k < work.size(); ++k) {
                        work[k].model.warp->sample(bgr, selectPoints(rows[next].ext, work[k].model.points), patch[k]);
                        const cv::Mat& mask = work[k].model.warp->mask();
                        std::uint8_t* out = record[k].data();
                        for (int y = 0; y < patch[k].rows; ++y) {
                            const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
                            const std::uint8_t* px = patch[k].ptr<std::uint8_t>(y);
                            for (int x = 0; x < patch[k].cols; ++x)
                                if (m[x]) {
                                    out[0] = px[3 * x];
                                    out[1] = px[3 * x + 1];
                                    out[2] = px[3 * x + 2];
                                    out += 3;
                                }
                        }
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
            model.corpus.clipIds.push_back(clips[c].id);
            model.corpus.clipFrames.push_back(read);
        }
        for (auto& w : work) w.spill->flush();
    }
    report.stages.push_back({"textures", since(t0)});

    // ---- 4 photometric normalisation (streaming) -----------------------
    t0 = Clock::now();
    const YiqRows yiq;
    const std::int64_t nRows = static_cast<std::int64_t>(rows.size());
    // Rows streamed per read: a PCA block, but never more than there are rows.
    const int chunk = static_cast<int>(std::min<std::int64_t>(std::max(64, options.blockSize), std::max<std::int64_t>(nRows, 1)));
    runParallel(static_cast<int>(work.size()), threads, [&](int k) {
        NodeWork& w = work[k];
        const int n = w.model.pixels();
        std::vector<std::uint8_t> buf(static_cast<size_t>(chunk) * w.spill->recordBytes());
        Eigen::VectorXd g(n);
        w.beta = Eigen::VectorXd::Zero(nRows);
        w.alpha = Eigen::VectorXd::Zero(nRows);
        // One pass over the valid rows: g = the row's luminance minus its
        // mean β (stored), handed to `use(row, g)`; buffers are reused.
        const auto eachCentred = [&](const std::function<void(std::int64_t, const Eigen::VectorXd&)>& use) {
            for (std::int64_t r0 = 0; r0 < nRows; r0 += chunk) {
                const std::int64_t cnt = std::min<std::int64_t>(chunk, nRows - r0);
                w.spill->read(r0, cnt, buf.data());
                for (std::int64_t r = 0; r < cnt; ++r) {
                    if (!valid[r0 + r]) continue;
                    const std::uint8_t* p = buf.data() + r * w.spill->recordBytes();
                    for (int j = 0; j < n; ++j) g(j) = yiq.at(0, p + 3 * j);
                    w.beta(r0 + r) = g.mean();
                    g.array() -= w.beta(r0 + r);
                    use(r0 + r, g);
                }
            }
        };
        Eigen::VectorXd ref;
        Eigen::VectorXd acc(n);
        for (int it = 0; it < 100; ++it) {
            acc.setZero();
            eachCentred([&](std::int64_t r, const Eigen::VectorXd& gc) {
                // ḡ starts as the first sample with any contrast.
                if (ref.size() == 0) {
                    if (gc.norm() <= 1e-9) return;
                    ref = gc / gc.norm();
                }
                const double a = gc.dot(ref);
                w.alpha(r) = a;
                if (a > 0) acc += gc / a;
            });
            if (ref.size() == 0) throw DataError("node " + w.model.name + ": every training patch is flat.");
            Eigen::VectorXd next = acc.array() - acc.mean();
            if (next.norm() <= 0) throw DataError("node " + w.model.name + ": photometric normalisation failed.");
            next /= next.norm();
            const double change = (next - ref).norm();
            ref = next;
            if (change < 1e-9) break;
        }
        // Final α against the settled ḡ.
        eachCentred([&](std::int64_t r, const Eigen::VectorXd& gc) { w.alpha(r) = gc.dot(ref); });
        w.model.greyReference = ref;
    });
    // A frame whose patch does not resemble a node's mean (α ≤ 0: a bad
    // track) is dropped from every node, so all tables share their rows.
    for (std::int64_t r = 0; r < nRows; ++r)
        for (const auto& w : work)
            if (valid[r] && !(w.alpha(r) > 0)) valid[r] = 0;
    std::vector<std::int64_t> used;
    for (std::int64_t r = 0; r < nRows; ++r)
        if (valid[r]) used.push_back(r);
    report.framesSkipped += nRows - static_cast<std::int64_t>(used.size());
    const std::int64_t N = static_cast<std::int64_t>(used.size());
    if (N < 3) throw DataError("only " + std::to_string(N) + " usable training frames remain; a model needs at least 3.");
    for (auto& w : work) {
        double as = 0, bs = 0;
        for (auto r : used) {
            as += w.alpha(r);
            bs += w.beta(r);
        }
        w.model.alphaMean = as / N;
        w.model.betaMean = bs / N;
    }
    for (auto r : used) {
        model.corpus.frameClip.push_back(rows[r].clip);
        model.corpus.frameIndex.push_back(rows[r].frame);
    }
    model.corpus.framesUsed = N;
    report.stages.push_back({"photometric", since(t0)});

    // ---- 5 texture PCA: (node, channel) tasks, biggest first ------------
    t0 = Clock::now();
    std::vector<std::pair<int, int>> tasks;
    for (size_t k = 0; k < work.size(); ++k)
        for (int ch = 0; ch < 4; ++ch) tasks.push_back({static_cast<int>(k), ch});
    std::stable_sort(tasks.begin(), tasks.end(), [&](auto a, auto b) {
        return work[a.first].model.pixels() > work[b.first].model.pixels();
    });
    {
        StageProgress sp(progress, "texture pca", static_cast<long>(tasks.size() * 2 * N));
        runParallel(static_cast<int>(tasks.size()), threads, [&](int t) {
            NodeWork& w = work[tasks[t].first];
            const int ch = tasks[t].second;
            const int n = w.model.pixels();
            const int yiqCh = ch == kGrey ? 0 : ch - 1;
            stats::PcaOptions po;
            po.energy = options.energy;
            po.blockSize = options.blockSize;
            po.workingEnergy = options.workingEnergy;
            po.maxWorkingModes = options.maxWorkingModes;
            Eigen::MatrixXd block(n, chunk);
            std::vector<std::uint8_t> buf(w.spill->recordBytes());
            // Streams the used rows in chunks of `chunk` columns into `block`.
            auto stream = [&](const std::function<void(const Eigen::Ref<const Eigen::MatrixXd>&, std::int64_t)>& use) {
                for (std::int64_t s = 0; s < N; s += chunk) {
                    const std::int64_t cnt = std::min<std::int64_t>(chunk, N - s);
                    for (std::int64_t j = 0; j < cnt; ++j) {
                        const std::int64_t r = used[s + j];
                        w.spill->read(r, 1, buf.data());
                        auto col = block.col(j);
                        for (int p = 0; p < n; ++p) col(p) = yiq.at(yiqCh, buf.data() + 3 * p);
                        if (ch == kGrey) col = (col.array() - w.beta(r)) / w.alpha(r);
                    }
                    use(block.leftCols(cnt), s);
                    sp.add(static_cast<long>(cnt));
                }
            };
            stats::BlockPcaBuilder builder(n, po);
            stream([&](const Eigen::Ref<const Eigen::MatrixXd>& b, std::int64_t) { builder.add(b); });
            w.pca[ch] = builder.finish();
            const stats::PcaModel& pca = w.pca[ch];
            if (ch == kGrey) w.greyParams.resize(pca.modes(), N);
            else w.coeffs[ch - 1].resize(N, pca.modes());
            stream([&](const Eigen::Ref<const Eigen::MatrixXd>& b, std::int64_t s) {
                const Eigen::MatrixXd proj = pca.basis().transpose() * (b.colwise() - pca.mean());
                if (ch == kGrey) w.greyParams.middleCols(s, b.cols()) = proj;
                else w.coeffs[ch - 1].middleRows(s, b.cols()) = proj.transpose().cast<float>();
            });
        });
    }
    report.stages.push_back({"texture pca", since(t0)});

    // ---- 6 appearance models, per-frame parameters, meanings -----------
    t0 = Clock::now();
    runParallel(static_cast<int>(work.size()), threads, [&](int k) {
        NodeWork& w = work[k];
        NodeModel& n = w.model;
        std::vector<shape::Shape2d> shapes;
        shapes.reserve(static_cast<size_t>(N));
        for (auto r : used) shapes.push_back(selectPoints(rows[r].ext, n.points));
        n.pdm = shape::Pdm::train(shapes, pdmOpt);
        n.grey = w.pca[kGrey];
        n.y = w.pca[kY];
        n.i = w.pca[kI];
        n.q = w.pca[kQ];
        Eigen::VectorXf alpha(N), beta(N);
        for (std::int64_t j = 0; j < N; ++j) {
            alpha(j) = static_cast<float>(w.alpha(used[j]));
            beta(j) = static_cast<float>(w.beta(used[j]));
        }
        n.lut = ColourLut(w.coeffs[0], w.coeffs[1], w.coeffs[2], alpha, beta);

        const shape::Shape2d mean = n.pdm.meanShape();
        const int kx = n.pdm.modes(), kg = n.grey.modes();
        Eigen::MatrixXd b(kx + kg, N);
        for (std::int64_t j = 0; j < N; ++j) {
            const shape::Similarity pose = shape::procrustes(mean, shapes[j], n.pdm.alignScale()).transform;
            const Eigen::VectorXd x = shape::flatten(pose.inverse().apply(shapes[j]));
            b.col(j).head(kx) = n.pdm.pca().basis().transpose() * (x - n.pdm.mean());
        }
        const double pdmVar = n.pdm.pca().totalVariance();
        const double weight = pdmVar > 0 ? std::sqrt(n.grey.totalVariance() / pdmVar) : 1.0;
        b.topRows(kx) *= weight;
        b.bottomRows(kg) = w.greyParams;
        stats::PcaOptions ao;
        ao.energy = options.energy;
        n.appearance = AppearanceModel(stats::fitPca(b, ao), kx, kg, weight);
        const stats::PcaModel& q = n.appearance.combined();
        n.trainingParams = (q.basis().transpose() * (b.colwise() - q.mean())).transpose().cast<float>();

        // Mode meanings: the c mode best correlated with each feature the
        // node can measure (docs/method.md §5).
        std::vector<int> landmarkPoints;
        for (int p : n.points)
            if (p < kNumLandmarks) landmarkPoints.push_back(p);
        for (Feature f : measurableFeatures(landmarkPoints)) {
            Eigen::VectorXd feat(N);
            for (std::int64_t j = 0; j < N; ++j) {
                const Landmarks lm = rows[used[j]].ext.topRows(kNumLandmarks);
                feat(j) = measureFeature(f, landmarkPoints, lm);
            }
            ModeMeaning best;
            best.feature = f;
            double bestAbs = -1;
            for (int m = 0; m < n.appearance.modes(); ++m) {
                const double r = pearson(n.trainingParams.col(m).cast<double>(), feat);
                if (std::abs(r) > bestAbs) {
                    bestAbs = std::abs(r);
                    best.mode = m;
                    best.sign = r >= 0 ? 1 : -1;
                    best.correlation = std::abs(r);
                }
            }
            n.meanings.push_back(best);
        }
        w.spill.reset();
    });
    for (auto& w : work) {
        const int needed = w.model.grey.modes();
        if (needed >= N - 1)
            report.warnings.push_back("node " + w.model.name + ": energy " + std::to_string(options.energy) + " needs " +
                                      std::to_string(needed) + " grey-level modes from " + std::to_string(N) +
                                      " frames; more training frames would give a better model");
        model.nodes.push_back(std::move(w.model));
    }
    report.stages.push_back({"appearance", since(t0)});
    report.framesUsed = N;
    model.corpus.framesSkipped = report.framesSkipped + report.framesNoFace;
    if (reportOut) *reportOut = report;
    return model;
}

}  // namespace hf::model
