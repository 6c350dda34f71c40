// Per-frame analysis and synthesis with one node's models.
#include "hierface/model/node_model.hpp"

#include "hierface/core/error.hpp"
#include "hierface/shape/procrustes.hpp"
#include "hierface/texture/forehead.hpp"
#include "hierface/texture/photometric.hpp"
#include "hierface/texture/yiq.hpp"

namespace hf::model {

shape::Shape2d extendedShape(const Landmarks& p)
{
    return texture::withVirtualForehead(p);
}

shape::Shape2d selectPoints(const shape::Shape2d& s, const std::vector<int>& indices)
{
    shape::Shape2d out(static_cast<Eigen::Index>(indices.size()), 2);
    for (size_t k = 0; k < indices.size(); ++k) {
        if (indices[k] < 0 || indices[k] >= s.rows())
            throw InvalidArgument("point " + std::to_string(indices[k]) + " is not in a " + std::to_string(s.rows()) +
                                  "-point shape.");
        out.row(static_cast<Eigen::Index>(k)) = s.row(indices[k]);
    }
    return out;
}

void NodeModel::deriveYOfGrey()
{
    if (!animated) {
        yOfGreyTable = io::LazyTable<float>();
        return;
    }
    // Copies of the texture models share their (lazy) bases.
    yOfGreyTable = io::LazyTable<float>([yModel = y, greyModel = grey] {
        // Products of unit-length bases: single precision is plenty.
        io::RowMatrix<float> p = yModel.basis().transpose() * greyModel.basis();
        return io::FloatTable(std::move(p));
    });
}

void NodeModel::prepareWarp()
{
    warp = std::make_shared<const shape::PiecewiseAffineWarp>(reference, triangles, frameSize);
}

NodeAnalysis NodeModel::analyse(const cv::Mat& bgr, const shape::Shape2d& extended, shape::Interpolation interpolation) const
{
    if (!warp) throw InvalidArgument("node " + name + " has no warp (prepareWarp not called).");
    const shape::Shape2d target = selectPoints(extended, points);
    NodeAnalysis a;
    const shape::Shape2d mean = pdm.meanShape();
    a.pose = shape::procrustes(mean, target, pdm.alignScale()).transform;
    const shape::Shape2d inModel = a.pose.inverse().apply(target);
    a.bx = pdm.pca().basis().transpose() * (shape::flatten(inModel) - pdm.mean());

    cv::Mat patch, yiq;
    warp->sample(bgr, target, patch, interpolation);
    texture::bgrToYiq(patch, yiq);
    const Eigen::VectorXf v = warp->gather(yiq);
    const Eigen::Index n = pixels();
    a.y.resize(n);
    a.i.resize(n);
    a.q.resize(n);
    for (Eigen::Index k = 0; k < n; ++k) {
        a.y(k) = v(3 * k);
        a.i(k) = v(3 * k + 1);
        a.q(k) = v(3 * k + 2);
    }
    const texture::NormalisedSample ns = texture::normaliseSample(a.y.cast<double>(), greyReference);
    a.alpha = ns.alpha;
    a.beta = ns.beta;
    a.bg = grey.project(ns.g.cast<float>()).cast<double>();
    a.c = appearance.toParams(a.bx, a.bg);
    return a;
}

NodeSynthesis NodeModel::synthesise(const Eigen::Ref<const Eigen::VectorXd>& c) const
{
    Eigen::VectorXd bx, bg;
    appearance.fromParams(c, bx, bg);
    NodeSynthesis s;
    s.shape = shape::unflatten(pdm.mean() + pdm.pca().basis() * bx);
    s.grey = grey.reconstruct(bg.cast<float>()).cast<double>();
    return s;
}

Eigen::VectorXf NodeModel::denormalise(const Eigen::VectorXd& g, double alpha, double beta) const
{
    return (alpha * g.array() + beta).cast<float>().matrix();
}

cv::Mat NodeModel::renderShapeFree(const Eigen::Ref<const Eigen::VectorXd>& c, shape::Shape2d* shapeOut) const
{
    if (!warp) throw InvalidArgument("node " + name + " has no warp (prepareWarp not called).");
    const NodeSynthesis s = synthesise(c);
    const Eigen::VectorXf lum = denormalise(s.grey, alphaMean, betaMean);
    Eigen::VectorXf iv = i.mean(), qv = q.mean();
    if (!lut.empty()) {
        const int r = lut.nearest(y.project(lum));
        iv = i.reconstruct(lut.iRow(r));
        qv = q.reconstruct(lut.qRow(r));
    }
    const Eigen::Index n = pixels();
    Eigen::VectorXf v(3 * n);
    for (Eigen::Index k = 0; k < n; ++k) {
        v(3 * k) = lum(k);
        v(3 * k + 1) = iv(k);
        v(3 * k + 2) = qv(k);
    }
    cv::Mat bgr;
    texture::yiqToBgr(warp->scatter(v, CV_32FC3), bgr);
    bgr.setTo(cv::Scalar::all(0), ~warp->mask());
    if (shapeOut) {
        const Eigen::RowVector2d offset = reference.colwise().mean() - s.shape.colwise().mean();
        *shapeOut = s.shape.rowwise() + offset;
    }
    return bgr;
}

}  // namespace hf::model
