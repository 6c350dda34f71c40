#include "hierface/eval/cross_validation.hpp"

#include "hierface/core/error.hpp"

#include <string>

namespace hf::eval {

std::vector<Fold> sentenceFolds(size_t sentences, int folds)
{
    if (folds < 2) throw InvalidArgument("Cross-validation needs at least 2 folds, not " + std::to_string(folds) + ".");
    if (sentences < 2 * static_cast<size_t>(folds))
        throw DataError(std::to_string(folds) + " folds need at least two sentences per fold; there are " +
                        std::to_string(sentences) + ".");
    std::vector<Fold> out(static_cast<size_t>(folds));
    for (size_t i = 0; i < sentences; ++i)
        for (size_t f = 0; f < out.size(); ++f) (i % out.size() == f ? out[f].test : out[f].train).push_back(i);
    return out;
}

EvalResult crossValidate(const std::vector<Fold>& folds, const std::function<EvalResult(int f, const Fold& fold)>& evaluateFold)
{
    EvalResult pooled;
    for (size_t f = 0; f < folds.size(); ++f) pooled.pool(evaluateFold(static_cast<int>(f), folds[f]));
    return pooled;
}

}  // namespace hf::eval
