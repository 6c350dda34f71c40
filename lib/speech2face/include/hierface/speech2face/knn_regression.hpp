// k-nearest-neighbour regression from speech to appearance: the baseline a
// speech-driven model must beat (issue: "a plain k-NN regression from
// ±80 ms of standardised MFCC"). Each training frame's speech vector (with
// context) is standardised per column (training mean and s.d.); the output
// for an input frame is the mean c of its k nearest training frames in
// Euclidean distance.
//
// Thread safety: immutable after construction; predict() is const.
#pragma once

#include "hierface/speech2face/training_set.hpp"

#include <Eigen/Core>

namespace hf::speech2face {

class KnnRegression {
public:
    // Utterances' speech must already carry its context. Requires k >= 1 and
    // at least k valid frames (hf::InvalidArgument / hf::DataError).
    KnnRegression(const std::vector<Utterance>& utterances, int k);
    // From stacked training frames (N × S speech, N × d appearance).
    KnnRegression(Eigen::MatrixXd speech, Eigen::MatrixXd appearance, int k);

    // speech: T × S (finite). Returns T × d.
    Eigen::MatrixXd predict(const Eigen::MatrixXd& speech) const;

private:
    void prepare();  // standardises the speech table
    int k_;
    Eigen::RowVectorXd mean_, invSd_;
    Eigen::MatrixXd speech_;      // N × S standardised
    Eigen::VectorXd speechNorm_;  // N: squared norms
    Eigen::MatrixXd appearance_;  // N × d
};

}  // namespace hf::speech2face
