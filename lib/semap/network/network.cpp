#include "semap/network/network.hpp"

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"

namespace semap {

namespace {

/// The first line of an OpenCV error message, without its source location.
std::string Reason(const cv::Exception& e) {
  std::string reason = e.err.empty() ? e.msg : e.err;
  if (const auto newline = reason.find('\n'); newline != std::string::npos) reason.resize(newline);
  return Excerpt(reason, 200);
}

}  // namespace

cv::dnn::Net LoadNetwork(const NetworkFiles& files) {
  RequireRegularFile(files.model, "model file");
  if (!files.config.empty()) RequireRegularFile(files.config, "model config file");
  const std::string named = files.config.empty() ? files.model : files.model + " with " + files.config;
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNet(files.model, files.config);
  } catch (const cv::Exception& e) {
    throw InputError(files.model, "OpenCV cannot read it as a network" +
                                      (files.config.empty() ? std::string() : " with " + files.config) + ": " +
                                      Reason(e));
  }
  if (net.empty()) throw InputError(files.model, "OpenCV read no layers from " + named);
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  return net;
}

std::vector<cv::Mat> Forward(cv::dnn::Net& net, const cv::Mat& blob, std::vector<std::string>* names) {
  const std::vector<std::string> outputs = net.getUnconnectedOutLayersNames();
  std::vector<cv::Mat> results;
  try {
    net.setInput(blob);
    net.forward(results, outputs);
  } catch (const cv::Exception& e) {
    throw Error("the network failed on an input of shape " + ShapeText(blob) + ": " + Reason(e));
  }
  if (names) *names = outputs;
  return results;
}

std::string ShapeText(const cv::Mat& blob) {
  std::string text;
  for (int d = 0; d < blob.dims; ++d) text += (d ? "x" : "") + std::to_string(blob.size[d]);
  return text.empty() ? "empty" : text;
}

}  // namespace semap
