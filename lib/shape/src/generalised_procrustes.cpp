#include "hierface/core/error.hpp"
#include "hierface/shape/procrustes.hpp"

#include <cmath>
#include <string>

namespace hf::shape {

GeneralisedProcrustesResult generalisedProcrustes(const std::vector<Shape2d>& shapes,
                                                  const GeneralisedProcrustesOptions& options)
{
    if (shapes.size() < 2) throw InvalidArgument("generalised Procrustes needs at least 2 shapes.");
    if (options.maxIterations < 1)
        throw InvalidArgument("generalised Procrustes: maxIterations must be >= 1, got " +
                              std::to_string(options.maxIterations) + ".");
    if (!(options.tolerance > 0.0))
        throw InvalidArgument("generalised Procrustes: tolerance must be > 0.");
    const Eigen::Index n = shapes[0].rows();
    for (size_t i = 0; i < shapes.size(); ++i) {
        if (shapes[i].rows() != n)
            throw InvalidArgument("generalised Procrustes: shape " + std::to_string(i) + " has " +
                                  std::to_string(shapes[i].rows()) + " points, shape 0 has " + std::to_string(n) +
                                  ".");
        if (!shapes[i].allFinite())
            throw InvalidArgument("generalised Procrustes: shape " + std::to_string(i) +
                                  " contains non-finite coordinates.");
    }
    if (n < 2) throw InvalidArgument("generalised Procrustes needs shapes of at least 2 points.");

    std::vector<Shape2d> centred(shapes.size());
    for (size_t i = 0; i < shapes.size(); ++i) {
        centred[i] = shapes[i];
        centred[i].rowwise() -= centroid(shapes[i]).transpose();
    }
    const double norm0 = centred[0].norm();
    if (!(norm0 > 0.0)) throw InvalidArgument("generalised Procrustes: shape 0 is a single repeated point.");
    // The first reference fixes the orientation of the mean for good, so the
    // iteration cannot drift into an arbitrary rotation.
    const Shape2d first = centred[0] / norm0;
    Shape2d reference = first;

    GeneralisedProcrustesResult r;
    r.aligned.resize(shapes.size());
    r.transforms.resize(shapes.size());
    Shape2d mean(n, 2);
    for (int it = 1; it <= options.maxIterations; ++it) {
        mean.setZero();
        for (size_t i = 0; i < centred.size(); ++i) {
            const ProcrustesResult p = procrustes(centred[i], reference, options.withScale);
            r.aligned[i] = p.aligned;
            mean += p.aligned;
        }
        mean /= static_cast<double>(centred.size());
        // Re-orient the new mean onto the first reference (rotation only) and
        // normalise it: only the reference is normalised, the shapes keep
        // their units unless scale is being removed.
        const ProcrustesResult orient = procrustes(mean, first, false);
        Shape2d next = orient.aligned;
        next.rowwise() -= centroid(next).transpose();
        const double nn = next.norm();
        if (!(nn > 0.0)) throw DataError("generalised Procrustes: the mean shape collapsed to a point.");
        next /= nn;
        const double change = (next - reference).norm() / std::sqrt(static_cast<double>(n));
        reference = next;
        r.iterations = it;
        if (change <= options.tolerance) {
            r.converged = true;
            break;
        }
    }

    // Final alignment against the converged reference; the transforms map
    // the original (uncentred) inputs.
    mean.setZero();
    for (size_t i = 0; i < shapes.size(); ++i) {
        const ProcrustesResult p = procrustes(shapes[i], reference, options.withScale);
        r.transforms[i] = p.transform;
        r.aligned[i] = p.aligned;
        mean += p.aligned;
    }
    r.mean = mean / static_cast<double>(shapes.size());
    return r;
}

}  // namespace hf::shape
