// Loading a network with OpenCV's dnn module: any format cv::dnn::readNet
// reads (Caffe prototxt + caffemodel, ONNX, TensorFlow .pb, Darknet cfg +
// weights, ...), chosen by the file extensions. Failures are InputErrors
// naming the file, never an OpenCV exception.
#pragma once

#include <opencv2/dnn.hpp>
#include <string>
#include <vector>

namespace semap {

/// The files of a network: `model` is the weights file, `config` the text
/// description (empty for single-file formats such as ONNX), as in
/// cv::dnn::readNet(model, config).
struct NetworkFiles {
  std::string model;
  std::string config;
};

/// Throws InputError naming the file when a file is missing or not a regular
/// file, or OpenCV cannot read the pair as a network.
cv::dnn::Net LoadNetwork(const NetworkFiles& files);

/// Runs `net` on `blob` and returns every unconnected output, in the order
/// of net.getUnconnectedOutLayersNames() (also returned in `names` if given).
std::vector<cv::Mat> Forward(cv::dnn::Net& net, const cv::Mat& blob, std::vector<std::string>* names = nullptr);

/// "1x1000x1x1": the dimensions of a blob, for messages.
std::string ShapeText(const cv::Mat& blob);

}  // namespace semap
