// The thesis's model selection (docs/method.md §8–§9, thesis §6/§8): fit the
// HMCM's HMM and the SAM's GMM on energy-truncated appearance parameters
// for a grid of k (states / clusters) and retained energies, several
// restarts each, and compare their negative log-likelihoods. The thesis
// picks k and energy where the best NLL plateaus; here each fit is also
// scored on held-out sentences (sentence-disjoint from the fit), since the
// training NLL keeps falling with k.
//
// Thread safety: free functions; reentrant.
#pragma once

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace hf::cli {

// Each sentence's c at 50 Hz (rows = frames, NaN rows = no face).
struct SelectionData {
    std::vector<Eigen::MatrixXd> fit, heldOut;
};

struct SelectionGrid {
    std::vector<int> ks;          // states / clusters, each >= 1
    std::vector<double> energies; // each in (0, 1]
    bool hmm = true, gmm = true;
    int restarts = 3;
    int iterations = 30;
};

struct SelectionRow {
    std::string model;       // "hmm" | "gmm"
    double energy = 0;       // asked for
    int dims = 0;            // truncated appearance dimensions it gives
    int k = 0;
    int restarts = 0;
    double trainNll = 0;     // per frame, best restart, on the fit sentences
    double worstTrainNll = 0;// per frame, worst restart (the spread restarts buy)
    double heldOutNll = 0;   // per frame, best restart's model, on the held-out sentences
    double seconds = 0;
};

// Runs every (model, energy, k) fit; `progress` gets one line per restart
// and per finished fit. Throws hf::DataError when there are fewer fit
// frames than the largest k, or no held-out frames.
std::vector<SelectionRow> runSelection(const SelectionData& data, const SelectionGrid& grid,
                                       const std::function<void(const std::string&)>& progress);

// For each (model, energy): the k of the lowest held-out NLL, and the
// plateau: the smallest k that gains 95 % of the held-out NLL fall from
// the smallest k to the best one.
struct SelectionChoice {
    std::string model;
    double energy = 0;
    int bestK = 0, plateauK = 0;
    double bestNll = 0;
};
std::vector<SelectionChoice> chooseFromSelection(const std::vector<SelectionRow>& rows);

}  // namespace hf::cli
