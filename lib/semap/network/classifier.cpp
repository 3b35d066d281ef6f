#include "semap/network/classifier.hpp"

#include "semap/base/error.hpp"
#include "semap/network/class_names.hpp"

namespace semap {

void Validate(const ClassifierConfig& config, const std::string& prefix) {
  ClassifierConfig copy = config;  // the table binds to fields
  CheckSettings(Settings(copy, prefix));
  Validate(config.preprocess, prefix);
}

SettingTable Settings(ClassifierConfig& c, const std::string& prefix) {
  SettingTable table = {
      Text(prefix + "classes", &c.classes, "FILE", "class names, one per line in output order (or a preset's list)"),
  };
  Append(table, Settings(c.preprocess, prefix));
  Append(table, {
      Choice(prefix + "softmax", &c.softmax, ParseSoftmaxMode, ToString,
             "auto: apply softmax when the output is not a distribution; on; off"),
      Integer(prefix + "batch", &c.batch, "", "images per forward pass", "[1, 64]"),
  });
  return table;
}

Classifier::Classifier(const ClassifierConfig& config) : config_(config) {
  Validate(config_);
  if (config_.classes.empty()) throw UsageError("--classes", "is required (a classes file, one class per line)");
  const std::vector<std::string> classes = ReadNetworkClasses(config_.classes);
  net_ = LoadNetwork(config_.files);
  // A blank image tells the output width (and warms the network up).
  const cv::Mat blank(config_.preprocess.height, config_.preprocess.width, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat out;
  try {
    out = Forward(net_, MakeBlob({blank}, config_.preprocess)).at(0);
  } catch (const Error& e) {
    throw InputError(config_.files.model, e.what());
  }
  const size_t width = out.dims > 0 ? out.total() / out.size[0] : 0;
  if (out.dims < 2 || out.size[0] != 1 || width < 2) {
    throw InputError(config_.files.model, "output of shape " + ShapeText(out) +
                                              " is not one row of class scores per image");
  }
  if (width != classes.size()) {
    throw InputError(config_.classes, "has " + std::to_string(classes.size()) + " classes but the network " +
                                          config_.files.model + " outputs " + std::to_string(width) + " scores");
  }
  names_ = ClassNames(classes);
}

Eigen::MatrixXf Classifier::Scores(const std::vector<cv::Mat>& images) {
  const cv::Mat blob = MakeBlob(images, config_.preprocess);
  cv::Mat out;
  try {
    out = Forward(net_, blob).at(0);
  } catch (const Error& e) {
    throw InputError(config_.files.model, e.what());
  }
  const Eigen::Index rows = static_cast<Eigen::Index>(images.size());
  const Eigen::Index cols = static_cast<Eigen::Index>(names_.size());
  if (out.total() != static_cast<size_t>(rows * cols)) {
    throw InputError(config_.files.model, "output of shape " + ShapeText(out) + " for " + std::to_string(rows) +
                                              " images is not " + std::to_string(cols) + " scores per image");
  }
  Eigen::MatrixXf scores(rows, cols);
  const cv::Mat flat = out.reshape(1, 1);
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (Eigen::Index c = 0; c < cols; ++c) scores(r, c) = flat.at<float>(0, static_cast<int>(r * cols + c));
  }
  return scores;
}

Eigen::MatrixXf Classifier::Classify(const std::vector<cv::Mat>& images) {
  Eigen::MatrixXf scores = Scores(images);
  ToProbabilities(scores, config_.softmax);
  return scores;
}

}  // namespace semap
