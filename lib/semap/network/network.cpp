#include "semap/network/network.hpp"

#include <unistd.h>

#include <cstdio>
#include <functional>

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

/// Runs `f` with the process's stderr (fd 2) sent to a temporary file and
/// returns what was written there: OpenCV's protobuf parser prints its
/// errors instead of putting them in the exception, and the library must
/// stay silent. Only for the load, when no other semap thread writes stderr.
std::string CapturingStderr(const std::function<void()>& f) {
  std::FILE* capture = std::tmpfile();
  if (!capture) {
    f();
    return "";
  }
  std::fflush(stderr);
  const int saved = ::dup(2);
  ::dup2(::fileno(capture), 2);
  auto restore = [&] {
    std::fflush(stderr);
    ::dup2(saved, 2);
    ::close(saved);
  };
  try {
    f();
  } catch (...) {
    restore();
    std::fclose(capture);
    throw;
  }
  restore();  // f() must not throw past here
  std::string text;
  std::rewind(capture);
  char buffer[512];
  while (text.size() < 4096) {
    const size_t n = std::fread(buffer, 1, sizeof buffer, capture);
    if (n == 0) break;
    text.append(buffer, n);
  }
  std::fclose(capture);
  return text;
}

/// The last line of what a parser printed, for a message.
std::string LastLine(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text.substr(text.find_last_of('\n') == std::string::npos ? 0 : text.find_last_of('\n') + 1);
}

}  // namespace

cv::dnn::Net LoadNetwork(const NetworkFiles& files) {
  RequireRegularFile(files.model, "model file");
  if (!files.config.empty()) RequireRegularFile(files.config, "model config file");
  const std::string named = files.config.empty() ? files.model : files.model + " with " + files.config;
  cv::dnn::Net net;
  std::string failure;  // OpenCV's reason, when it throws
  const std::string printed = CapturingStderr([&] {
    try {
      net = cv::dnn::readNet(files.model, files.config);
    } catch (const cv::Exception& e) {
      failure = Reason(e);
    }
  });
  if (!failure.empty()) {
    const std::string parser = LastLine(printed);
    throw InputError(files.model, "OpenCV cannot read it as a network" +
                                      (files.config.empty() ? std::string() : " with " + files.config) + ": " +
                                      failure + (parser.empty() ? "" : " (" + Excerpt(parser, 200) + ")"));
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
