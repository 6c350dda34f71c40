#include "hierface/speech2face/trellis.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <string>

namespace hf::speech2face {

namespace {

void checkColumn(const TrellisColumn& c, size_t t, Eigen::Index rows)
{
    if (c.ids.empty() || static_cast<Eigen::Index>(c.ids.size()) != c.target.size())
        throw InvalidArgument("Trellis column " + std::to_string(t) + " is empty or its costs do not match its candidates.");
    for (int id : c.ids)
        if (id < 0 || id >= rows)
            throw InvalidArgument("Trellis column " + std::to_string(t) + " names candidate " + std::to_string(id) +
                                  " outside the candidate table.");
}

void checkColumns(const std::vector<TrellisColumn>& columns, Eigen::Index rows)
{
    for (size_t t = 0; t < columns.size(); ++t) checkColumn(columns[t], t, rows);
}

// Rows `ids` of m.
Eigen::MatrixXd gather(const Eigen::MatrixXd& m, const std::vector<int>& ids)
{
    Eigen::MatrixXd out(static_cast<Eigen::Index>(ids.size()), m.cols());
    for (size_t k = 0; k < ids.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = m.row(ids[k]);
    return out;
}

}  // namespace

TrellisViterbi::TrellisViterbi(const CandidateJoins& joins, const ViterbiOptions& options)
    : joins_(joins), options_(options), position_(static_cast<size_t>(joins.join.rows()), -1)
{
    if (!(options.joinWeight >= 0.0) || options.beam < 1)
        throw InvalidArgument("Viterbi search needs a join weight >= 0 and a beam of at least 1.");
    if (static_cast<Eigen::Index>(joins.next.size()) != joins.join.rows())
        throw InvalidArgument("Candidate joins: 'next' and the join table have different lengths.");
}

void TrellisViterbi::reset()
{
    columns_.clear();
    base_ = pushed_ = committed_ = 0;
}

void TrellisViterbi::prune(Column& c, const Eigen::VectorXd& all, const std::vector<int>& back) const
{
    std::vector<int> order(static_cast<size_t>(all.size()));
    std::iota(order.begin(), order.end(), 0);
    const size_t keep = std::min(order.size(), static_cast<size_t>(options_.beam));
    std::partial_sort(order.begin(), order.begin() + static_cast<long>(keep), order.end(),
                      [&](int a, int b) { return all(a) < all(b); });
    order.resize(keep);
    c.kept = order;
    c.cost.resize(static_cast<Eigen::Index>(keep));
    c.from.resize(keep);
    for (size_t k = 0; k < keep; ++k) {
        c.cost(static_cast<Eigen::Index>(k)) = all(order[k]);
        c.from[k] = back.empty() ? -1 : back[static_cast<size_t>(order[k])];
    }
}

void TrellisViterbi::push(TrellisColumn col)
{
    checkColumn(col, size_t(pushed_), joins_.join.rows());
    Column c;
    if (pushed_ == 0) {
        prune(c, col.target, {});
    } else {
        const Column& prev = at(pushed_ - 1);
        std::vector<int> prevIds(prev.kept.size());
        for (size_t k = 0; k < prevIds.size(); ++k) prevIds[k] = prev.ids[static_cast<size_t>(prev.kept[k])];
        const Eigen::MatrixXd a = gather(joins_.join, prevIds), b = gather(joins_.join, col.ids);
        // Squared distances, kept x current: |a|² + |b|² − 2 a·b.
        Eigen::MatrixXd d = (-2.0 * a * b.transpose()).colwise() + a.rowwise().squaredNorm();
        d.rowwise() += b.rowwise().squaredNorm().transpose();
        d = d.cwiseMax(0.0) * options_.joinWeight;
        // A natural continuation joins for free.
        for (size_t j = 0; j < col.ids.size(); ++j) position_[static_cast<size_t>(col.ids[j])] = static_cast<int>(j);
        for (size_t i = 0; i < prevIds.size(); ++i) {
            const int n = joins_.next[static_cast<size_t>(prevIds[i])];
            if (n >= 0 && position_[static_cast<size_t>(n)] >= 0)
                d(static_cast<Eigen::Index>(i), position_[static_cast<size_t>(n)]) = 0.0;
        }
        for (int id : col.ids) position_[static_cast<size_t>(id)] = -1;
        d.colwise() += prev.cost;
        Eigen::VectorXd all(static_cast<Eigen::Index>(col.ids.size()));
        std::vector<int> back(col.ids.size());
        for (Eigen::Index j = 0; j < all.size(); ++j) {
            Eigen::Index best;
            all(j) = d.col(j).minCoeff(&best) + col.target(j);
            back[static_cast<size_t>(j)] = static_cast<int>(best);
        }
        prune(c, all, back);
    }
    c.ids = std::move(col.ids);
    columns_.push_back(std::move(c));
    ++pushed_;
}

std::vector<int> TrellisViterbi::commit(long upTo)
{
    if (upTo < committed_ || upTo > pushed_)
        throw InvalidArgument("Trellis search: cannot commit columns up to " + std::to_string(upTo) + "; columns " +
                              std::to_string(committed_) + ".." + std::to_string(pushed_) + " are open.");
    if (upTo == committed_) return {};
    // Trace the best partial path of the newest column back to committed_.
    std::vector<int> path(static_cast<size_t>(pushed_ - committed_));
    std::vector<Eigen::Index> slot(path.size());
    Eigen::Index k;
    at(pushed_ - 1).cost.minCoeff(&k);
    for (long t = pushed_; t-- > committed_;) {
        const Column& c = at(t);
        path[static_cast<size_t>(t - committed_)] = c.ids[static_cast<size_t>(c.kept[static_cast<size_t>(k)])];
        slot[static_cast<size_t>(t - committed_)] = k;
        k = c.from[static_cast<size_t>(k)];
    }
    if (upTo < pushed_) {
        // Partial paths that left the chosen node of column upTo − 1 cost
        // infinitely from now on.
        Column& last = columns_.back();
        const Eigen::Index chosen = slot[static_cast<size_t>(upTo - 1 - committed_)];
        for (Eigen::Index j = 0; j < last.cost.size(); ++j) {
            Eigen::Index q = j;
            for (long t = pushed_ - 1; t > upTo - 1; --t) q = at(t).from[static_cast<size_t>(q)];
            if (q != chosen) last.cost(j) = std::numeric_limits<double>::infinity();
        }
    }
    path.resize(static_cast<size_t>(upTo - committed_));
    committed_ = upTo;
    // Keep the newest column (the next push joins on to it).
    const long keepFrom = std::min(committed_, pushed_ - 1);
    while (base_ < keepFrom) {
        columns_.pop_front();
        ++base_;
    }
    return path;
}

std::vector<int> viterbiSearch(const std::vector<TrellisColumn>& columns, const CandidateJoins& joins,
                               const ViterbiOptions& options)
{
    TrellisViterbi search(joins, options);
    for (const TrellisColumn& c : columns) search.push(c);  // each column checked as it comes
    return search.commit(search.pushed());
}

Eigen::Index thesisChoice(const TrellisColumn* previous, const TrellisColumn& col, const Eigen::MatrixXd& appearance,
                          const Eigen::MatrixXd* appearancePrecision)
{
    Eigen::Index best = 0;
    if (!previous) {
        col.target.minCoeff(&best);  // eq 8.1
        return best;
    }
    // eq 8.2: Σ_i (c_j − c_i)ᵀ P (c_j − c_i) over the previous column
    //   = n c_jᵀ P c_j − 2 c_jᵀ P Σ_i c_i + Σ_i c_iᵀ P c_i
    const Eigen::MatrixXd& P = *appearancePrecision;
    const Eigen::MatrixXd prev = gather(appearance, previous->ids);
    const Eigen::MatrixXd cur = gather(appearance, col.ids);
    const double n = static_cast<double>(prev.rows());
    const Eigen::VectorXd sum = prev.colwise().sum().transpose();
    const double constant = (prev * P).cwiseProduct(prev).sum();
    const Eigen::MatrixXd curP = cur * P;
    const Eigen::VectorXd joinSum = (n * curP.cwiseProduct(cur).rowwise().sum() - 2.0 * curP * sum).array() + constant;
    (joinSum.cwiseMax(0.0).cwiseProduct(col.target)).minCoeff(&best);  // eq 8.3
    return best;
}

std::vector<int> thesisSearch(const std::vector<TrellisColumn>& columns, const Eigen::MatrixXd& appearance,
                              const std::vector<const Eigen::MatrixXd*>& appearancePrecision)
{
    checkColumns(columns, appearance.rows());
    if (appearancePrecision.size() != columns.size())
        throw InvalidArgument("The thesis search needs one appearance precision matrix per column.");
    std::vector<int> path(columns.size());
    for (size_t t = 0; t < columns.size(); ++t)
        path[t] = columns[t].ids[static_cast<size_t>(
            thesisChoice(t == 0 ? nullptr : &columns[t - 1], columns[t], appearance, appearancePrecision[t]))];
    return path;
}

}  // namespace hf::speech2face
