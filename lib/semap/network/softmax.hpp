// A classifier's output as probabilities: some networks end in a softmax
// layer, others (SqueezeNet's pool_final) give raw scores. `auto` applies
// softmax when the output is not already a distribution.
#pragma once

#include <Eigen/Core>
#include <string>

namespace semap {

enum class SoftmaxMode { kAuto, kOn, kOff };

SoftmaxMode ParseSoftmaxMode(const std::string& name);  ///< "auto"|"on"|"off"; UsageError otherwise
const char* ToString(SoftmaxMode mode);

/// True when every value is >= 0 and the values sum to 1 within 1e-3.
bool IsDistribution(const Eigen::Ref<const Eigen::VectorXf>& scores);

/// exp(s_i - max s) / sum_j exp(s_j - max s), in place.
void Softmax(Eigen::Ref<Eigen::VectorXf> scores);

/// Each row of `scores` (one image per row) as probabilities: softmax for
/// kOn, unchanged for kOff; kAuto applies softmax to every row when any row
/// is not a distribution (so one run treats all its frames alike).
/// Returns whether softmax was applied.
bool ToProbabilities(Eigen::Ref<Eigen::MatrixXf> scores, SoftmaxMode mode);

}  // namespace semap
