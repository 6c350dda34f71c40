#include "hierface/speech2face/trellis.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <string>

namespace hf::speech2face {

namespace {

void checkColumns(const std::vector<TrellisColumn>& columns, Eigen::Index rows)
{
    for (size_t t = 0; t < columns.size(); ++t) {
        const auto& c = columns[t];
        if (c.ids.empty() || static_cast<Eigen::Index>(c.ids.size()) != c.target.size())
            throw InvalidArgument("Trellis column " + std::to_string(t) + " is empty or its costs do not match its candidates.");
        for (int id : c.ids)
            if (id < 0 || id >= rows)
                throw InvalidArgument("Trellis column " + std::to_string(t) + " names candidate " + std::to_string(id) +
                                      " outside the candidate table.");
    }
}

// Rows `ids` of m.
Eigen::MatrixXd gather(const Eigen::MatrixXd& m, const std::vector<int>& ids)
{
    Eigen::MatrixXd out(static_cast<Eigen::Index>(ids.size()), m.cols());
    for (size_t k = 0; k < ids.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = m.row(ids[k]);
    return out;
}

}  // namespace

std::vector<int> viterbiSearch(const std::vector<TrellisColumn>& columns, const CandidateJoins& joins,
                               const ViterbiOptions& options)
{
    if (!(options.joinWeight >= 0.0) || options.beam < 1)
        throw InvalidArgument("Viterbi search needs a join weight >= 0 and a beam of at least 1.");
    if (static_cast<Eigen::Index>(joins.next.size()) != joins.join.rows())
        throw InvalidArgument("Candidate joins: 'next' and the join table have different lengths.");
    checkColumns(columns, joins.join.rows());
    const size_t T = columns.size();
    if (T == 0) return {};

    // Per column: positions (into columns[t].ids) of the kept paths, their
    // costs, and the position in the previous kept list each came from.
    std::vector<std::vector<int>> kept(T), from(T);
    std::vector<Eigen::VectorXd> cost(T);
    // Candidate id -> its position in the current column (-1: not in it),
    // one table for the whole search instead of a hash map per column.
    std::vector<int> position(static_cast<size_t>(joins.join.rows()), -1);

    auto prune = [&](size_t t, const Eigen::VectorXd& all, const std::vector<int>& back) {
        std::vector<int> order(static_cast<size_t>(all.size()));
        std::iota(order.begin(), order.end(), 0);
        const size_t keep = std::min(order.size(), static_cast<size_t>(options.beam));
        std::partial_sort(order.begin(), order.begin() + static_cast<long>(keep), order.end(),
                          [&](int a, int b) { return all(a) < all(b); });
        order.resize(keep);
        kept[t] = order;
        cost[t].resize(static_cast<Eigen::Index>(keep));
        from[t].resize(keep);
        for (size_t k = 0; k < keep; ++k) {
            cost[t](static_cast<Eigen::Index>(k)) = all(order[k]);
            from[t][k] = back.empty() ? -1 : back[static_cast<size_t>(order[k])];
        }
    };

    prune(0, columns[0].target, {});
    for (size_t t = 1; t < T; ++t) {
        const auto& col = columns[t];
        std::vector<int> prevIds(kept[t - 1].size());
        for (size_t k = 0; k < prevIds.size(); ++k) prevIds[k] = columns[t - 1].ids[static_cast<size_t>(kept[t - 1][k])];
        const Eigen::MatrixXd a = gather(joins.join, prevIds), b = gather(joins.join, col.ids);
        // Squared distances, kept x current: |a|² + |b|² − 2 a·b.
        Eigen::MatrixXd d = (-2.0 * a * b.transpose()).colwise() + a.rowwise().squaredNorm();
        d.rowwise() += b.rowwise().squaredNorm().transpose();
        d = d.cwiseMax(0.0) * options.joinWeight;
        // A natural continuation joins for free.
        for (size_t j = 0; j < col.ids.size(); ++j) position[static_cast<size_t>(col.ids[j])] = static_cast<int>(j);
        for (size_t i = 0; i < prevIds.size(); ++i) {
            const int n = joins.next[static_cast<size_t>(prevIds[i])];
            if (n >= 0 && position[static_cast<size_t>(n)] >= 0)
                d(static_cast<Eigen::Index>(i), position[static_cast<size_t>(n)]) = 0.0;
        }
        for (int id : col.ids) position[static_cast<size_t>(id)] = -1;
        d.colwise() += cost[t - 1];
        Eigen::VectorXd all(static_cast<Eigen::Index>(col.ids.size()));
        std::vector<int> back(col.ids.size());
        for (Eigen::Index j = 0; j < all.size(); ++j) {
            Eigen::Index best;
            all(j) = d.col(j).minCoeff(&best) + col.target(j);
            back[static_cast<size_t>(j)] = static_cast<int>(best);
        }
        prune(t, all, back);
    }

    std::vector<int> path(T);
    Eigen::Index k;
    cost[T - 1].minCoeff(&k);
    for (size_t t = T; t-- > 0;) {
        path[t] = columns[t].ids[static_cast<size_t>(kept[t][static_cast<size_t>(k)])];
        k = from[t][static_cast<size_t>(k)];
    }
    return path;
}

std::vector<int> thesisSearch(const std::vector<TrellisColumn>& columns, const Eigen::MatrixXd& appearance,
                              const std::vector<const Eigen::MatrixXd*>& appearancePrecision)
{
    checkColumns(columns, appearance.rows());
    if (appearancePrecision.size() != columns.size())
        throw InvalidArgument("The thesis search needs one appearance precision matrix per column.");
    std::vector<int> path(columns.size());
    for (size_t t = 0; t < columns.size(); ++t) {
        const auto& col = columns[t];
        Eigen::Index best = 0;
        if (t == 0) {
            col.target.minCoeff(&best);  // eq 8.1
        } else {
            // eq 8.2: Σ_i (c_j − c_i)ᵀ P (c_j − c_i) over the previous column
            //   = n c_jᵀ P c_j − 2 c_jᵀ P Σ_i c_i + Σ_i c_iᵀ P c_i
            const Eigen::MatrixXd& P = *appearancePrecision[t];
            const Eigen::MatrixXd prev = gather(appearance, columns[t - 1].ids);
            const Eigen::MatrixXd cur = gather(appearance, col.ids);
            const double n = static_cast<double>(prev.rows());
            const Eigen::VectorXd sum = prev.colwise().sum().transpose();
            const double constant = (prev * P).cwiseProduct(prev).sum();
            const Eigen::MatrixXd curP = cur * P;
            const Eigen::VectorXd joinSum =
                (n * curP.cwiseProduct(cur).rowwise().sum() - 2.0 * curP * sum).array() + constant;
            (joinSum.cwiseMax(0.0).cwiseProduct(col.target)).minCoeff(&best);  // eq 8.3
        }
        path[t] = col.ids[static_cast<size_t>(best)];
    }
    return path;
}

}  // namespace hf::speech2face
