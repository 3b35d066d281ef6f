#include "semap/network/softmax.hpp"

#include <cmath>

#include "semap/base/error.hpp"

namespace semap {

SoftmaxMode ParseSoftmaxMode(const std::string& name) {
  if (name == "auto") return SoftmaxMode::kAuto;
  if (name == "on") return SoftmaxMode::kOn;
  if (name == "off") return SoftmaxMode::kOff;
  throw UsageError("--softmax", "must be auto, on or off, not '" + name + "'");
}

const char* ToString(SoftmaxMode mode) {
  switch (mode) {
    case SoftmaxMode::kOn: return "on";
    case SoftmaxMode::kOff: return "off";
    case SoftmaxMode::kAuto: break;
  }
  return "auto";
}

bool IsDistribution(const Eigen::Ref<const Eigen::VectorXf>& scores) {
  if (scores.size() == 0) return false;
  double sum = 0;
  for (Eigen::Index i = 0; i < scores.size(); ++i) {
    if (!(scores[i] >= 0)) return false;  // negative or NaN
    sum += scores[i];
  }
  return std::abs(sum - 1.0) <= 1e-3;
}

void Softmax(Eigen::Ref<Eigen::VectorXf> scores) {
  if (scores.size() == 0) return;
  const float max = scores.maxCoeff();
  double sum = 0;
  for (Eigen::Index i = 0; i < scores.size(); ++i) {
    scores[i] = std::exp(scores[i] - max);
    sum += scores[i];
  }
  scores /= static_cast<float>(sum);
}

bool ToProbabilities(Eigen::Ref<Eigen::MatrixXf> scores, SoftmaxMode mode) {
  bool apply = mode == SoftmaxMode::kOn;
  if (mode == SoftmaxMode::kAuto) {
    for (Eigen::Index r = 0; r < scores.rows() && !apply; ++r) {
      apply = !IsDistribution(scores.row(r).transpose());
    }
  }
  if (!apply) return false;
  for (Eigen::Index r = 0; r < scores.rows(); ++r) {
    Eigen::VectorXf row = scores.row(r).transpose();
    Softmax(row);
    scores.row(r) = row.transpose();
  }
  return true;
}

}  // namespace semap
