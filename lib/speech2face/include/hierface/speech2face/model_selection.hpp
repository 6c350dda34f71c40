// The thesis's model selection (docs/method.md §8–§9, thesis §6/§8): fit the
// HMCM's HMM and the SAM's GMM on energy-truncated appearance parameters
// for a grid of k (states / clusters) and retained energies, several
// restarts each, and compare their negative log-likelihoods. The thesis
// picks k and energy where the best NLL plateaus; here each fit is also
// scored on held-out sentences (sentence-disjoint from the fit), since the
// training NLL keeps falling with k.
//
// The fits are the ones the models make (HmcmOptions::hmmOptions,
// SamOptions::gmmOptions with their default tolerance, ridge and seed):
// only k, energy, restarts and iterations vary.
//
// Thread safety: free functions; reentrant.
#pragma once

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace hf::model {
class SpeakerModel;
}

namespace hf::speech2face {

// Each sentence's c at 50 Hz (rows = frames, NaN rows = no face).
struct SelectionData {
    std::vector<Eigen::MatrixXd> fit, heldOut;
    std::vector<std::string> heldOutIds;  // the clips of heldOut, when known
};

// A model's own training frames: every training clip's c of `nodes`
// (appearanceByClip) resampled to 50 Hz over the clip's length; the clips
// at positions N, 2N, ... of the model's training list (N = holdoutEvery)
// are held out, the others fitted. heldOut is empty when the model has
// fewer than N clips. Requires holdoutEvery >= 2 and valid node indices
// (hf::InvalidArgument otherwise).
SelectionData selectionDataOf(const model::SpeakerModel& model, const std::vector<int>& nodes, int holdoutEvery);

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

// Runs every (model, energy, k) fit, in the order energy, then hmm before
// gmm, then k as given; `progress` gets one line per restart and per
// finished fit. Throws hf::DataError when there are fewer fit frames than
// the largest k, or no held-out frames.
std::vector<SelectionRow> runSelection(const SelectionData& data, const SelectionGrid& grid,
                                       const std::function<void(const std::string&)>& progress);

// For each (model, energy), in the order of their first row: the k of the
// lowest held-out NLL, and the plateau: the smallest k that gains 95 % of
// the held-out NLL fall from the smallest k to the best one.
struct SelectionChoice {
    std::string model;
    double energy = 0;
    int bestK = 0, plateauK = 0;
    double bestNll = 0;
};
std::vector<SelectionChoice> chooseFromSelection(const std::vector<SelectionRow>& rows);

}  // namespace hf::speech2face
