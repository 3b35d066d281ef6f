// An image classifier run with OpenCV dnn: each image's blob (Preprocess),
// one forward pass per batch, the output row as probabilities over the
// classes (softmax when the network does not end in one).
#pragma once

#include <Eigen/Core>
#include <opencv2/dnn.hpp>
#include <string>
#include <vector>

#include "semap/base/settings.hpp"
#include "semap/network/network.hpp"
#include "semap/network/preprocess.hpp"
#include "semap/network/softmax.hpp"

namespace semap {

struct ClassifierConfig {
  NetworkFiles files;
  std::string classes;                    ///< classes file, one per line in output order
  Preprocess preprocess{227, 227, 1.0, {104, 117, 123}, false, false};
  SoftmaxMode softmax = SoftmaxMode::kAuto;
  int batch = 1;                          ///< images per forward pass
};

/// Throws UsageError naming the flag (with `prefix`: "classifier-").
void Validate(const ClassifierConfig& config, const std::string& prefix = "");

/// Rows of the classifier settings (not the files), flags prefixed with `prefix`.
SettingTable Settings(ClassifierConfig& config, const std::string& prefix = "");

class Classifier {
 public:
  /// Loads the network and the classes, and runs it once on a blank image:
  /// throws InputError naming the model when its output is not one row of
  /// scores per image, or the classes file when its length is not the
  /// output width.
  explicit Classifier(const ClassifierConfig& config);

  /// One row per image (8-bit BGR): the network's raw output per class.
  Eigen::MatrixXf Scores(const std::vector<cv::Mat>& images);
  /// Scores() as probabilities (ToProbabilities with the configured mode,
  /// decided over these images).
  Eigen::MatrixXf Classify(const std::vector<cv::Mat>& images);

  const std::vector<std::string>& names() const { return names_; }  ///< label of each column
  const ClassifierConfig& config() const { return config_; }

 private:
  ClassifierConfig config_;
  cv::dnn::Net net_;
  std::vector<std::string> names_;
};

}  // namespace semap
