// Sentence-disjoint cross-validation of speech-driven synthesis inside a
// training list (`hierface eval --folds N`, docs/method.md §13): fold f
// tests the sentences at positions f, f + N, f + 2N, ... and trains on the
// others; the folds' evaluations are pooled so that every sentence is
// scored once. What is retrained per fold (and what is not) is the
// caller's: it evaluates each fold.
//
// Thread safety: pure functions.
#pragma once

#include "hierface/eval/synthesis_eval.hpp"

#include <cstddef>
#include <functional>
#include <vector>

namespace hf::eval {

struct Fold {
    std::vector<size_t> train, test;  // positions in the sentence list, ascending
};

// Requires folds >= 2 (else hf::InvalidArgument) and at least two sentences
// per fold (sentences >= 2·folds, else hf::DataError). Ensures: every
// position is tested in exactly one fold and trained on in the others.
std::vector<Fold> sentenceFolds(size_t sentences, int folds);

// Evaluates every fold (evaluateFold(f, fold), f from 0) and pools the
// results in fold order (EvalResult::pool).
EvalResult crossValidate(const std::vector<Fold>& folds,
                         const std::function<EvalResult(int f, const Fold& fold)>& evaluateFold);

}  // namespace hf::eval
