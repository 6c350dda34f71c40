// Downhill simplex minimisation (Nelder & Mead 1965, with the standard
// coefficients reflection 1, expansion 2, contraction 1/2, shrink 1/2 and
// the ordering rules of Lagarias et al. 1998). The DSM tracker minimises its
// profile error with it many times per frame (docs/method.md §1, step 3).
//
// Thread safety: a NelderMead object is not thread-safe (it owns the simplex
// buffers it reuses between calls); use one per thread.
#pragma once

#include <Eigen/Core>

#include <type_traits>
#include <utility>
#include <vector>

namespace hf::stats {

struct NelderMeadOptions {
    // Initial simplex x0 + step_i e_i. Empty: 5 % of |x0_i|, or 0.00025 where
    // x0_i is 0 (as MATLAB's fminsearch). Otherwise one non-zero entry per dim.
    Eigen::VectorXd initialStep;
    int maxIterations = 1000;   // >= 1
    // >= 1; checked once per iteration, so up to n + 1 more may be spent.
    int maxEvaluations = 2000;
    // Converged when max_i |f_i − f_best| <= fTolerance AND
    // max_i ‖x_i − x_best‖_∞ <= xTolerance over the simplex vertices.
    double fTolerance = 1e-8;
    double xTolerance = 1e-8;
};

struct NelderMeadResult {
    Eigen::VectorXd x;       // best vertex
    double f = 0.0;          // objective at x
    int iterations = 0;
    int evaluations = 0;
    bool converged = false;  // tolerances met (false: a budget ran out)
};

// Reusable minimiser: buffers are sized on the first call for a dimension
// and reused afterwards, so repeated calls of one dimension do not allocate.
class NelderMead {
public:
    explicit NelderMead(NelderMeadOptions options = {});

    const NelderMeadOptions& options() const { return options_; }
    // Throws hf::InvalidArgument when out of range (see NelderMeadOptions).
    void setOptions(NelderMeadOptions options);

    // Minimises f(x) (any callable double(const Eigen::VectorXd&)) from x0.
    // NaN values of f count as +infinity, so f may reject a point that way.
    // Requires: x0 non-empty and finite, initialStep empty or of x0's size
    // (else hf::InvalidArgument). The returned reference stays valid until
    // the next call.
    template <class F>
    const NelderMeadResult& minimize(F&& f, const Eigen::Ref<const Eigen::VectorXd>& x0)
    {
        using Fn = std::remove_reference_t<F>;
        if constexpr (std::is_function_v<Fn>) {
            Fn* pointer = &f;  // a plain function: refer to a pointer object instead
            return minimize(pointer, x0);
        } else {
            return run(Objective{const_cast<void*>(static_cast<const void*>(&f)),
                             [](void* obj, const Eigen::VectorXd& x) -> double {
                                 return (*static_cast<Fn*>(obj))(x);
                             }},
                   x0);
        }
    }

private:
    // A non-owning reference to the callable: no std::function allocation.
    struct Objective {
        void* object;
        double (*call)(void*, const Eigen::VectorXd&);
    };
    const NelderMeadResult& run(Objective f, const Eigen::Ref<const Eigen::VectorXd>& x0);
    void resize(Eigen::Index n);

    NelderMeadOptions options_;
    Eigen::MatrixXd simplex_;   // n × (n + 1) vertices
    Eigen::VectorXd values_;    // f at each vertex
    std::vector<int> order_;    // vertex indices, best first
    Eigen::VectorXd centroid_, reflected_, trial_;
    NelderMeadResult result_;
};

// One-off convenience (allocates its buffers every call).
template <class F>
NelderMeadResult nelderMead(F&& f, const Eigen::Ref<const Eigen::VectorXd>& x0,
                            NelderMeadOptions options = {})
{
    NelderMead nm(std::move(options));
    return nm.minimize(std::forward<F>(f), x0);
}

}  // namespace hf::stats
