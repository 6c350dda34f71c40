#include "hierface/render/reconstructor.hpp"

#include "hierface/render/footage_scale.hpp"

#include "antialias.hpp"

#include "hierface/core/error.hpp"
#include "hierface/texture/yiq.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace hf::render {

namespace {

Eigen::VectorXd paramsOrZero(const model::NodeModel& n, const Eigen::VectorXd& c)
{
    return c.size() ? c : Eigen::VectorXd::Zero(n.appearance.modes());
}

// Interleaves (Y, I, Q) per pixel, the layout of PiecewiseAffineWarp::gather.
void interleave(const Eigen::VectorXf& y, const Eigen::VectorXf& i, const Eigen::VectorXf& q, Eigen::VectorXf& v)
{
    v.resize(3 * y.size());
    for (Eigen::Index k = 0; k < y.size(); ++k) {
        v(3 * k) = y(k);
        v(3 * k + 1) = i(k);
        v(3 * k + 2) = q(k);
    }
}

bool sameColour(const NodeColour& a, const NodeColour& b)
{
    return a.lutRow == b.lutRow && a.alpha == b.alpha && a.beta == b.beta && a.iCoefficients.size() == b.iCoefficients.size() &&
           a.qCoefficients.size() == b.qCoefficients.size() && a.iCoefficients == b.iCoefficients &&
           a.qCoefficients == b.qCoefficients;
}

}  // namespace

Reconstructor::Reconstructor(std::shared_ptr<const model::SpeakerModel> model, const ReconstructOptions& options)
    : model_(std::move(model)), options_(options)
{
    if (!model_ || model_->nodes.empty()) throw InvalidArgument("the reconstructor needs a model with nodes.");
    const model::NodeModel& root = model_->nodes[0];
    if (!root.warp) throw InvalidArgument("the model's nodes have no warps (load the model with SpeakerModel::load).");
    if (options.margin < 0 || !(options.parentClampSd > 0) || !(options.parentDetailSigma >= 0))
        throw InvalidArgument("reconstruction options: margin must be >= 0, the parent clamp > 0 and the parent detail "
                              "sigma >= 0.");
    canvas_ = cv::Size(root.frameSize.width + 2 * options.margin, root.frameSize.height + 2 * options.margin);
    offset_ = root.reference.colwise().mean() - root.pdm.meanShape().colwise().mean();
    offset_.array() += options.margin;

    // Parents first: the layout lists parents before children.
    const size_t nn = model_->nodes.size();
    for (size_t k = 0; k < nn; ++k) order_.push_back(static_cast<int>(k));
    rootRow_.resize(nn);
    placement_.resize(nn);
    for (size_t k = 0; k < nn; ++k) {
        const model::NodeModel& n = model_->nodes[k];
        for (int p : n.points) {
            const auto it = std::find(root.points.begin(), root.points.end(), p);
            if (it == root.points.end())
                throw InvalidArgument("node " + n.name + " has point " + std::to_string(p) + " that the root lacks.");
            rootRow_[k].push_back(static_cast<int>(it - root.points.begin()));
        }
        placement_[k] = model::selectPoints(root.reference, rootRow_[k]);
    }
    // Shape precedence: walk parents first; a node claims its (non-anchor)
    // points unless an ancestor that wins over its children holds them.
    owner_.assign(root.points.size(), -1);
    ownerRow_.assign(root.points.size(), -1);
    const auto isAncestor = [&](int a, int k) {
        for (int p = model_->nodes[static_cast<size_t>(k)].parent; p >= 0; p = model_->nodes[static_cast<size_t>(p)].parent)
            if (p == a) return true;
        return false;
    };
    for (size_t k = 0; k < nn; ++k) {
        const model::NodeModel& n = model_->nodes[k];
        for (size_t r = 0; r < n.points.size(); ++r) {
            if (std::find(n.anchors.begin(), n.anchors.end(), n.points[r]) != n.anchors.end()) continue;
            const int rr = rootRow_[k][r];
            const int cur = owner_[static_cast<size_t>(rr)];
            const bool keep = cur >= 0 && isAncestor(cur, static_cast<int>(k)) &&
                              model_->layout.nodes[static_cast<size_t>(cur)].shapeOverChildren;
            if (keep) continue;
            owner_[static_cast<size_t>(rr)] = static_cast<int>(k);
            ownerRow_[static_cast<size_t>(rr)] = static_cast<int>(r);
        }
    }
    // Anchors keep the mean face: no owner at all.
    for (size_t k = 0; k < nn; ++k)
        for (int a : model_->nodes[k].anchors) {
            const auto it = std::find(root.points.begin(), root.points.end(), a);
            const size_t rr = static_cast<size_t>(it - root.points.begin());
            owner_[rr] = -1;
        }
    cache_.resize(nn);
    for (size_t k = 0; k < nn; ++k) {
        const model::NodeModel& n = model_->nodes[k];
        NodeCache& c = cache_[k];
        c.greyMean = n.grey.mean();
        c.yMean = n.y.mean();
        c.iMean = n.i.mean();
        c.qMean = n.q.mean();
        const auto limit = [&](const model::TextureModel& m) {
            return (options.parentClampSd * m.eigenvalues().cwiseMax(0.0).cwiseSqrt()).cast<float>().eval();
        };
        c.yLimit = limit(n.y);
        c.iLimit = limit(n.i);
        c.qLimit = limit(n.q);
        // In double, then rounded: ḡ and μ_Y are large next to the modes.
        // One pass over the (row-major) basis, without a double copy of it.
        const io::FloatTable& yb = n.y.basis();
        Eigen::VectorXd ofGreyMean = Eigen::VectorXd::Zero(yb.cols()), ofOnes = ofGreyMean, ofYMean = ofGreyMean;
        Eigen::VectorXd row(yb.cols());
        for (Eigen::Index d = 0; d < yb.rows(); ++d) {
            row = yb.row(d).transpose().cast<double>();
            ofGreyMean += double(c.greyMean(d)) * row;
            ofOnes += row;
            ofYMean += double(c.yMean(d)) * row;
        }
        c.yOfGreyMean = ofGreyMean.cast<float>();
        c.yOfOnes = ofOnes.cast<float>();
        c.yOfYMean = ofYMean.cast<float>();
    }
    memo_.resize(nn);
    detailUse_.resize(nn);
    detailRow_.assign(nn, -1);
    detailLast_.assign(nn, -1);
    if (!(options.detailGain >= 0) || !(options.detailNear >= 0) || !(options.detailFar > options.detailNear) ||
        !(options.detailHysteresis >= 1))
        throw InvalidArgument("reconstruction options: the detail gain must be >= 0, 0 <= near < far, hysteresis >= 1.");
    grey_.resize(nn);
    shape_.resize(nn);
    ones_ = cv::Mat(root.frameSize, CV_8UC1, cv::Scalar(0));
    ones_.setTo(255, root.warp->mask());
    if (options.parentApproximation) buildParentProjection();
}

Landmarks meanFaceShape(const model::SpeakerModel& model, const ReconstructOptions& options)
{
    if (model.nodes.empty()) throw InvalidArgument("the model has no nodes.");
    const model::NodeModel& root = model.nodes[0];
    Eigen::RowVector2d offset = root.reference.colwise().mean() - root.pdm.meanShape().colwise().mean();
    offset.array() += options.margin;
    const shape::Shape2d mean = root.pdm.meanShape().rowwise() + offset;
    Landmarks out;
    for (int p = 0; p < kNumLandmarks; ++p) {
        const auto it = std::find(root.points.begin(), root.points.end(), p);
        if (it == root.points.end()) throw InvalidArgument("the root node lacks landmark " + std::to_string(p) + ".");
        out.row(p) = mean.row(it - root.points.begin());
    }
    return out;
}

cv::Size baseCanvasSize(const model::SpeakerModel& model, const ReconstructOptions& options)
{
    if (model.nodes.empty()) throw InvalidArgument("the model has no nodes.");
    return model.nodes[0].frameSize + cv::Size(2 * options.margin, 2 * options.margin);
}

cv::Size Reconstructor::baseCanvas() const
{
    return baseCanvasSize(*model_, options_);
}

void Reconstructor::setRenderScale(double scale)
{
    if (!renderScaleInRange(scale))
        throw InvalidArgument("the render scale " + std::to_string(scale) + " is not between 1/16 and 16.");
    const cv::Size base = baseCanvas();
    canvas_ = cv::Size(int(std::ceil(base.width * scale)), int(std::ceil(base.height * scale)));
    scale_ = Eigen::RowVector2d(scale, scale);
}

void Reconstructor::setRenderSize(cv::Size size)
{
    const cv::Size base = baseCanvas();
    const Eigen::RowVector2d s(double(size.width) / base.width, double(size.height) / base.height);
    if (!renderScaleInRange(s.x()) || !renderScaleInRange(s.y()))
        throw InvalidArgument("a render size of " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                              " is not within 1/16 to 16 times the canvas of " + std::to_string(base.width) + "x" +
                              std::to_string(base.height) + ".");
    canvas_ = size;
    scale_ = s;
}

Landmarks Reconstructor::meanFaceShape() const
{
    return render::meanFaceShape(*model_, options_);
}

void Reconstructor::buildParentProjection()
{
    const auto& nodes = model_->nodes;
    const model::NodeModel& root = nodes[0];
    // Paint where each child's render writes (any patch values give the
    // same pixel set: it depends on the meshes and masks only).
    cv::Mat painted(root.frameSize, CV_32FC1, cv::Scalar(0));
    for (size_t k = 1; k < nodes.size(); ++k) {
        const cv::Mat one(nodes[k].frameSize, CV_32FC1, cv::Scalar(1));
        nodes[k].warp->render(one, placement_[k], painted);
    }
    const cv::Mat& mask = root.warp->mask();
    int index = 0;  // the mask pixels' raster order is the gather order
    for (int y = 0; y < mask.rows; ++y)
        for (int x = 0; x < mask.cols; ++x) {
            if (!mask.at<std::uint8_t>(y, x)) continue;
            if (painted.at<float>(y, x) > 0.5f) {
                parent_.pixels.push_back(index);
                parent_.where.emplace_back(x, y);
            }
            ++index;
        }
    const auto rows = [&](const io::FloatTable& basis) {
        Eigen::MatrixXf r(static_cast<Eigen::Index>(parent_.pixels.size()), basis.cols());
        for (size_t j = 0; j < parent_.pixels.size(); ++j) r.row(static_cast<Eigen::Index>(j)) = basis.row(parent_.pixels[j]);
        return r;
    };
    parent_.y = rows(root.y.basis());
    parent_.i = rows(root.i.basis());
    parent_.q = rows(root.q.basis());

    const double sigma = options_.parentDetailSigma;
    if (!(sigma > 0)) return;
    // Distance of every root pixel to the nearest pixel across a child's
    // border (inside a child: to the root's own pixels; outside: to the
    // children's). A high-pass of σ sees a seam up to about 3σ away.
    const cv::Mat child = (painted > 0.5f) & mask;
    cv::Mat inside, outside;
    cv::distanceTransform(child, inside, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    cv::distanceTransform(~child, outside, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    parent_.seamWeight.resize(root.pixels());
    parent_.maskWhere.clear();
    for (int y = 0, j = 0; y < mask.rows; ++y)
        for (int x = 0; x < mask.cols; ++x) {
            if (!mask.at<std::uint8_t>(y, x)) continue;
            const double d = child.at<std::uint8_t>(y, x) ? inside.at<float>(y, x) : outside.at<float>(y, x);
            parent_.seamWeight(j++) = static_cast<float>(std::clamp((d - sigma) / (2.0 * sigma), 0.0, 1.0));
            parent_.maskWhere.emplace_back(x, y);
        }
    cv::Mat maskF;
    mask.convertTo(maskF, CV_32F, 1.0 / 255.0);
    cv::GaussianBlur(maskF, parent_.blurredMask, cv::Size(0, 0), sigma, sigma, cv::BORDER_CONSTANT);
    parent_.blurredMask = cv::max(parent_.blurredMask, 1e-6);
    parent_.dropped = cv::Mat(root.frameSize, CV_32FC1, cv::Scalar(0));
}

void Reconstructor::keepDroppedDetail()
{
    // dropped = merged Y − projected Y (texY_) on the mask (0 off it); its high-pass
    // by normalised convolution, so the frame's edge adds no false detail.
    const std::vector<cv::Point>& where = parent_.maskWhere;
    for (size_t j = 0; j < where.size(); ++j)
        parent_.dropped.at<float>(where[j]) = merged_.at<cv::Vec3f>(where[j])[0] - texY_(static_cast<Eigen::Index>(j));
    const double sigma = options_.parentDetailSigma;
    cv::GaussianBlur(parent_.dropped, parent_.droppedBlur, cv::Size(0, 0), sigma, sigma, cv::BORDER_CONSTANT);
    for (size_t j = 0; j < where.size(); ++j) {
        const float fine = parent_.dropped.at<float>(where[j]) -
                           parent_.droppedBlur.at<float>(where[j]) / parent_.blurredMask.at<float>(where[j]);
        texY_(static_cast<Eigen::Index>(j)) += parent_.seamWeight(static_cast<Eigen::Index>(j)) * fine;
    }
}

void Reconstructor::synthesiseAll(const std::vector<Eigen::VectorXd>& params)
{
    const auto& nodes = model_->nodes;
    if (params.size() != nodes.size())
        throw InvalidArgument("the reconstructor got parameters for " + std::to_string(params.size()) + " nodes, the model has " +
                              std::to_string(nodes.size()) + ".");
    for (size_t k = 0; k < nodes.size(); ++k) {
        const model::NodeModel& n = nodes[k];
        if (params[k].size() && params[k].size() != n.appearance.modes())
            throw InvalidArgument("node " + n.name + " takes " + std::to_string(n.appearance.modes()) + " parameters, got " +
                                  std::to_string(params[k].size()) + ".");
    }
    for (size_t k = 0; k < nodes.size(); ++k) {
        const model::NodeModel& n = nodes[k];
        NodeMemo& m = memo_[k];
        const Eigen::VectorXd c = paramsOrZero(n, params[k]);
        if (m.synthesised && m.params == c) continue;
        m.params = c;
        m.synthesised = true;
        m.coloured = m.textured = false;
        Eigen::VectorXd bx, bg;
        n.appearance.fromParams(c, bx, bg);
        const NodeCache& nc = cache_[k];
        grey_[k] = nc.greyMean;
        if (c.isZero(0.0)) {
            // The mean: b_g is the appearance mean's grey part, zero up to
            // round-off (b is centred), so a node without input never
            // needs its grey-level basis (model 2's face never reads it).
            m.greyCoefficients.setZero(n.grey.modes());
        } else {
            m.greyCoefficients = bg.cast<float>();
            grey_[k].noalias() += n.grey.basis() * m.greyCoefficients;
        }
        shape_[k] = shape::unflatten(n.pdm.mean() + n.pdm.pca().basis() * bx);
        const int lastRow = detailLast_[k];
        detailUse_[k] = DetailUse();
        detailRow_[k] = -1;
        if (options_.detail && !n.detail.empty()) {
            model::DetailLayer::Match match = n.detail.nearest(c);
            if (lastRow >= 0 && lastRow != match.row) {
                const double d = n.detail.distance(lastRow, c);
                if (d <= options_.detailHysteresis * match.distance) match = {lastRow, d};
            }
            detailLast_[k] = match.row;
            const float w = static_cast<float>(options_.detailGain * n.detail.gain()) *
                            model::detailWeight(match.distance, options_.detailNear, options_.detailFar);
            detailUse_[k] = {n.detail.frames()[static_cast<size_t>(match.row)], match.distance, w};
            if (w > 0) detailRow_[k] = match.row;
        }
    }
}

std::vector<NodeColour> Reconstructor::coloursOfSynthesised()
{
    const auto& nodes = model_->nodes;
    std::vector<NodeColour> out(nodes.size());
    for (size_t k = 0; k < nodes.size(); ++k) {
        const model::NodeModel& n = nodes[k];
        NodeMemo& m = memo_[k];
        if (m.coloured) {
            out[k] = m.colour;
            continue;
        }
        NodeColour& c = out[k];
        c.alpha = n.alphaMean;
        c.beta = n.betaMean;
        if (n.lut.empty()) {
            c.iCoefficients = Eigen::VectorXf::Zero(n.i.modes());
            c.qCoefficients = Eigen::VectorXf::Zero(n.q.modes());
        } else {
            const NodeCache& nc = cache_[k];
            // Y coefficients of the luminance de-normalised with the
            // training means (see NodeCache).
            Eigen::VectorXf yc = nc.yOfGreyMean;
            if (!m.greyCoefficients.isZero(0.0)) {
                const io::FloatTable& yOfGrey = n.yOfGrey();
                if (yOfGrey.size())
                    yc.noalias() += yOfGrey * m.greyCoefficients;
                else  // a node without it (no input but driven anyway): Y (G b_g) with G b_g = grey − ḡ
                    yc.noalias() += n.y.basis().transpose() * (grey_[k] - nc.greyMean);
            }
            yc = static_cast<float>(n.alphaMean) * yc + static_cast<float>(n.betaMean) * nc.yOfOnes - nc.yOfYMean;
            c.lutRow = n.lut.nearest(yc, m.lutHint);
            m.lutHint = c.lutRow;
            c.iCoefficients = n.lut.iRow(c.lutRow);
            c.qCoefficients = n.lut.qRow(c.lutRow);
            if (options_.photometric == Photometric::LutRow) {
                c.alpha = n.lut.alpha()(c.lutRow);
                c.beta = n.lut.beta()(c.lutRow);
            }
        }
        m.colour = c;
        m.coloured = true;
    }
    return out;
}

std::vector<NodeColour> Reconstructor::chooseColours(const std::vector<Eigen::VectorXd>& params)
{
    synthesiseAll(params);
    return coloursOfSynthesised();
}

void Reconstructor::compose(const std::vector<Eigen::VectorXd>& params, const std::vector<NodeColour>& colours,
                            FaceRender& out)
{
    synthesiseAll(params);
    composeSynthesised(colours, out);
}

void Reconstructor::render(const std::vector<Eigen::VectorXd>& params, FaceRender& out)
{
    synthesiseAll(params);
    composeSynthesised(coloursOfSynthesised(), out);
}

void Reconstructor::composeSynthesised(const std::vector<NodeColour>& colours, FaceRender& out)
{
    const auto& nodes = model_->nodes;
    if (colours.size() != nodes.size())
        throw InvalidArgument("the reconstructor needs colours for every node.");
    const model::NodeModel& root = nodes[0];
    shape::Shape2d finalShape = root.pdm.meanShape();
    std::vector<shape::Shape2d> displacement(nodes.size());

    for (int k : order_) {
        const size_t ks = static_cast<size_t>(k);
        const model::NodeModel& n = nodes[ks];
        displacement[ks] = shape_[ks] - n.pdm.meanShape();
        const NodeColour& col = colours[ks];
        NodeMemo& m = memo_[ks];
        if (!m.textured || !sameColour(m.yiqColour, col)) {
            const NodeCache& nc = cache_[ks];
            const Eigen::VectorXf y = (static_cast<float>(col.alpha) * grey_[ks].array() + static_cast<float>(col.beta)).matrix();
            Eigen::VectorXf i = nc.iMean, q = nc.qMean;
            i.noalias() += n.i.basis() * col.iCoefficients;
            q.noalias() += n.q.basis() * col.qCoefficients;
            interleave(y, i, q, m.yiq);
            m.yiqColour = col;
            m.textured = true;
            if (k == 0) parent_.valid = false;
        }
        if (k == 0) {
            merged_ = n.warp->scatter(m.yiq, CV_32FC3);
        } else {
            patch_ = n.warp->scatter(m.yiq, CV_32FC3);
            n.warp->render(patch_, placement_[ks], merged_, options_.interpolation);
        }
    }
    if (options_.parentApproximation) approximateThroughParent();
    addDetail();

    for (size_t r = 0; r < root.points.size(); ++r) {
        const int k = owner_[r];
        if (k >= 0) finalShape.row(static_cast<Eigen::Index>(r)) += displacement[static_cast<size_t>(k)].row(ownerRow_[r]);
    }
    // Scale-1 canvas → this canvas, pixel centre to pixel centre.
    const Eigen::RowVector2d half(0.5, 0.5);
    out.extended = finalShape.rowwise() + (offset_ + half);
    out.extended.array().rowwise() *= scale_.array();
    out.extended.rowwise() -= half;
    texture::yiqToBgr(merged_, bgr_);
    const double sigmaX = detail::antialiasSigma(scale_.x()), sigmaY = detail::antialiasSigma(scale_.y());
    if (sigmaX > 0 || sigmaY > 0)
        detail::lowPassInside(bgr_, root.warp->mask(), sigmaX, sigmaY, maskF_, bgrF_, blurredMask_);
    canvasBgr_.create(canvas_, CV_8UC3);
    canvasBgr_.setTo(cv::Scalar::all(0));
    canvasMask_.create(canvas_, CV_8UC1);
    canvasMask_.setTo(cv::Scalar::all(0));
    root.warp->render(bgr_, out.extended, canvasBgr_, options_.interpolation);
    root.warp->render(ones_, out.extended, canvasMask_);
    if (options_.unsharp) {
        const float a = static_cast<float>(options_.unsharpAlpha), s = 1.0f / (a + 1.0f);
        const cv::Mat kernel = (cv::Mat_<float>(3, 3) << -a, a - 1, -a, a - 1, a + 5, a - 1, -a, a - 1, -a) * s;
        cv::filter2D(canvasBgr_, canvasBgr_, -1, kernel);
    }
    out.rgba.create(canvas_, CV_8UC4);
    const cv::Mat in[] = {canvasBgr_, canvasMask_};
    const int fromTo[] = {2, 0, 1, 1, 0, 2, 3, 3};  // B,G,R,mask → R,G,B,A
    cv::mixChannels(in, 2, &out.rgba, 1, fromTo, 4);
    for (int p = 0; p < kNumLandmarks; ++p) {
        const auto it = std::find(root.points.begin(), root.points.end(), p);
        if (it == root.points.end()) throw InvalidArgument("the root node lacks landmark " + std::to_string(p) + ".");
        out.shape.row(p) = out.extended.row(it - root.points.begin());
    }
}

void Reconstructor::addDetail()
{
    const auto& nodes = model_->nodes;
    bool any = false;
    for (int k : order_) any = any || detailRow_[static_cast<size_t>(k)] >= 0;
    if (!any) return;
    const model::NodeModel& root = nodes[0];
    detailCanvas_.create(root.frameSize, CV_32FC1);
    detailCanvas_.setTo(cv::Scalar::all(0));
    // Parents first, children over them, as the textures were merged: a
    // child without detail clears its parent's where its texture replaced it.
    bool written = false;
    for (int k : order_) {
        const size_t ks = static_cast<size_t>(k);
        const model::NodeModel& n = nodes[ks];
        const int row = detailRow_[ks];
        if (row < 0 && !written) continue;
        detailVec_.setZero(n.pixels());
        if (row >= 0) n.detail.addTo(row, detailUse_[ks].weight, detailVec_);
        detailPatch_ = n.warp->scatter(detailVec_, CV_32FC1);
        if (k == 0) detailPatch_.copyTo(detailCanvas_);
        else n.warp->render(detailPatch_, placement_[ks], detailCanvas_, options_.interpolation);
        written = true;
    }
    for (int y = 0; y < merged_.rows; ++y) {
        cv::Vec3f* m = merged_.ptr<cv::Vec3f>(y);
        const float* d = detailCanvas_.ptr<float>(y);
        for (int x = 0; x < merged_.cols; ++x) m[x][0] += d[x];
    }
}

void Reconstructor::approximateThroughParent()
{
    const model::NodeModel& root = model_->nodes[0];
    const NodeCache& rc = cache_[0];
    const Eigen::VectorXf& x0 = memo_[0].yiq;  // the root's own texture, interleaved
    const Eigen::Index np = root.pixels();
    using Strided = Eigen::Map<const Eigen::VectorXf, 0, Eigen::InnerStride<3>>;
    if (!parent_.valid) {
        parent_.rootY = root.y.basis().transpose() * (Strided(x0.data(), np) - rc.yMean);
        parent_.rootI = root.i.basis().transpose() * (Strided(x0.data() + 1, np) - rc.iMean);
        parent_.rootQ = root.q.basis().transpose() * (Strided(x0.data() + 2, np) - rc.qMean);
        parent_.valid = true;
    }
    // d_S: what the children changed.
    const Eigen::Index ns = static_cast<Eigen::Index>(parent_.pixels.size());
    deltaY_.resize(ns);
    deltaI_.resize(ns);
    deltaQ_.resize(ns);
    for (Eigen::Index j = 0; j < ns; ++j) {
        const cv::Vec3f& px = merged_.at<cv::Vec3f>(parent_.where[static_cast<size_t>(j)]);
        const Eigen::Index r = 3 * parent_.pixels[static_cast<size_t>(j)];
        deltaY_(j) = px[0] - x0(r);
        deltaI_(j) = px[1] - x0(r + 1);
        deltaQ_(j) = px[2] - x0(r + 2);
    }
    const auto reconstruct = [&](const Eigen::MatrixXf& subset, const Eigen::VectorXf& rootCoefficients,
                                 const Eigen::VectorXf& d, const io::FloatTable& basis, const Eigen::VectorXf& mean,
                                 const Eigen::VectorXf& limit, Eigen::VectorXf& b, Eigen::VectorXf& x) {
        b = rootCoefficients;
        b.noalias() += subset.transpose() * d;
        b = b.cwiseMax(-limit).cwiseMin(limit);
        x = mean;
        x.noalias() += basis * b;
    };
    reconstruct(parent_.y, parent_.rootY, deltaY_, root.y.basis(), rc.yMean, rc.yLimit, coefY_, texY_);
    reconstruct(parent_.i, parent_.rootI, deltaI_, root.i.basis(), rc.iMean, rc.iLimit, coefI_, texI_);
    reconstruct(parent_.q, parent_.rootQ, deltaQ_, root.q.basis(), rc.qMean, rc.qLimit, coefQ_, texQ_);
    if (options_.parentDetailSigma > 0) keepDroppedDetail();
    interleave(texY_, texI_, texQ_, yiq_);
    merged_ = root.warp->scatter(yiq_, CV_32FC3);
}

}  // namespace hf::render
