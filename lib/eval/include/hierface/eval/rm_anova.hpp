// Two-factor within-subject (repeated-measures) analysis of variance: every
// subject is measured once in every cell of factor A (a levels) × factor B
// (b levels), as in the McGurk test of thesis §12.4 (video type × size,
// F(1,19), F(2,38), F(2,38) for 20 participants).
//
// With cell scores y[s][i][j], grand mean m, marginal means m_i.., m_.j.,
// m_..s, m_ij., m_i.s, m_.js:
//   SS_A   = b n Σ_i (m_i.. − m)²          error: SS_AS  = b Σ_is (m_i.s − m_i.. − m_..s + m)²
//   SS_B   = a n Σ_j (m_.j. − m)²          error: SS_BS  = a Σ_js (m_.js − m_.j. − m_..s + m)²
//   SS_AB  = n Σ_ij (m_ij. − m_i.. − m_.j. + m)²
//                                          error: SS_ABS = SS_total − SS_A − SS_B − SS_AB
//                                                          − SS_S − SS_AS − SS_BS
// each effect tested against its own subject interaction:
//   F = (SS_effect / df_effect) / (SS_error / df_error),
//   df_A = a−1, df_B = b−1, df_AB = (a−1)(b−1), df_error = df_effect · (n−1),
//   p = upper tail of Fisher's F(df_effect, df_error) (Boost.Math).
// The Greenhouse–Geisser ε of each effect (1 for an effect with one degree
// of freedom) is reported so a reader can correct the df when sphericity is
// doubtful; p itself is the uncorrected one, as the thesis reported.
//
// Thread safety: pure functions.
#pragma once

#include <vector>

namespace hf::eval {

struct RmEffect {
    double ss = 0, df = 0;            // the effect's sum of squares and degrees of freedom
    double ssError = 0, dfError = 0;  // its error term: the effect × subject interaction
    double f = 0;                     // (ss/df) / (ssError/dfError); +inf when ssError is 0 < ss, NaN when both are 0
    double p = 0;                     // P(F(df, dfError) > f): 0 for f = +inf, NaN for NaN f
    double partialEta2 = 0;           // ss / (ss + ssError); NaN when both are 0
    double epsilonGG = 1;             // Greenhouse–Geisser ε in [1/df, 1]; NaN when undefined (no error variance)
};

struct RmAnova2 {
    int subjects = 0, levelsA = 0, levelsB = 0;
    double grandMean = 0;
    RmEffect a, b, ab;
};

// y[s][i][j]: subject s's score at level i of A and level j of B. Requires
// at least 2 subjects and 2 levels of each factor, every subject with the
// same a × b shape, every score finite (else hf::InvalidArgument naming what
// is wrong).
RmAnova2 rmAnova2(const std::vector<std::vector<std::vector<double>>>& y);

}  // namespace hf::eval
