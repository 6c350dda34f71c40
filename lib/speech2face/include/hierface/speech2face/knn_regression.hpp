// k-nearest-neighbour regression from speech to appearance: the baseline a
// speech-driven model must beat (issue: "a plain k-NN regression from
// ±80 ms of standardised MFCC"). Each training frame's speech vector (with
// context) is standardised per column (training mean and s.d.); the output
// for an input frame is the mean c of its k nearest training frames in
// Euclidean distance.
//
// The search is exact: float32 distances from one matrix product screen
// the training frames (with a bound on their rounding error, so no true
// neighbour is lost), and the few that survive are ranked by their
// distance in double precision. Ties go to the lower training index.
//
// Thread safety: immutable after construction; predict() and neighbours()
// are const and reentrant.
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

    // speech: T × S, finite (hf::InvalidArgument otherwise). Returns T × d:
    // row t is the mean of the appearance rows neighbours(speech).row(t),
    // summed nearest first.
    Eigen::MatrixXd predict(const Eigen::MatrixXd& speech) const;
    // T × k training-frame indices, nearest first: the k smallest
    // standardised distances, ties broken by the lower index.
    Eigen::MatrixXi neighbours(const Eigen::MatrixXd& speech) const;

    int k() const { return k_; }

private:
    void prepare();  // standardises the speech table, builds the float copy
    int k_;
    Eigen::RowVectorXd mean_, invSd_;
    Eigen::MatrixXd speech_;      // N × S given, then S × N standardised (one frame per column)
    Eigen::MatrixXf screen_;      // N × S: −2 × standardised speech in float32, for the product
    Eigen::VectorXf screenNorm_;  // N: squared norms of the float32 rows
    double maxNorm_ = 0.0;        // largest |x| over the standardised frames (error bound)
    Eigen::MatrixXd appearance_;  // N × d
};

}  // namespace hf::speech2face
