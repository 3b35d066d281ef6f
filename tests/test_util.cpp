#include "test_util.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

namespace semap::test {

namespace fs = std::filesystem;

TempDir::TempDir(const std::string& name)
    : path_(fs::temp_directory_path() / ("semap_test_" + name + "_" + std::to_string(::getpid()))) {
  fs::remove_all(path_);
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

void WriteText(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteTinySequence(const std::string& dir, int frames, int width, int height) {
  fs::create_directories(fs::path(dir) / "rgb");
  fs::create_directories(fs::path(dir) / "depth");
  std::ostringstream rgb, depth, gt, labels;
  rgb << "# color images\n";
  depth << "# depth images\n";
  gt << "# timestamp tx ty tz qx qy qz qw\n";
  labels << "timestamp,a,b,c\n";
  for (int i = 0; i < frames; ++i) {
    const double t = 100.0 + i / 30.0;
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", i);
    cv::Mat color(height, width, CV_8UC3, cv::Scalar(40 * i % 255, 100, 200));
    cv::Mat d(height, width, CV_16UC1, cv::Scalar(10000));  // 2 m at 5000 units/m
    cv::imwrite((fs::path(dir) / "rgb" / name).string(), color);
    cv::imwrite((fs::path(dir) / "depth" / name).string(), d);
    char line[128];
    std::snprintf(line, sizeof line, "%.6f rgb/%s\n", t, name);
    rgb << line;
    std::snprintf(line, sizeof line, "%.6f depth/%s\n", t + 0.001, name);
    depth << line;
    std::snprintf(line, sizeof line, "%.6f %.3f 0 0 0 0 0 1\n", t, 0.01 * i);
    gt << line;
    // "a" is strong in the first half, "b" in the second, "c" never.
    const double a = i < frames / 2 ? 0.7 : 0.1, b = i < frames / 2 ? 0.2 : 0.8;
    std::snprintf(line, sizeof line, "%.6f,%.3f,%.3f,%.3f\n", t, a, b, 1.0 - a - b);
    labels << line;
  }
  WriteText((fs::path(dir) / "rgb.txt").string(), rgb.str());
  WriteText((fs::path(dir) / "depth.txt").string(), depth.str());
  WriteText((fs::path(dir) / "groundtruth.txt").string(), gt.str());
  WriteText((fs::path(dir) / "labels.csv").string(), labels.str());
  std::ostringstream cam;
  cam << "fx: " << width * 0.8 << "\nfy: " << width * 0.8 << "\ncx: " << (width - 1) / 2.0
      << "\ncy: " << (height - 1) / 2.0 << "\nwidth: " << width << "\nheight: " << height
      << "\ndepth_scale: 5000\n";
  WriteText((fs::path(dir) / "camera.yaml").string(), cam.str());
}

int RunSemap(const std::string& args, std::string* out, std::string* err) {
  static int counter = 0;
  const std::string base = (fs::temp_directory_path() / ("semap_run_" + std::to_string(::getpid()) + "_" +
                                                         std::to_string(counter++)))
                               .string();
  // Killed after 5 minutes: a hang fails the test instead of the suite.
  const std::string cmd =
      "timeout -s KILL 300 " + std::string(SEMAP_BINARY) + " " + args + " > " + base + ".out 2> " + base + ".err";
  const int status = std::system(cmd.c_str());
  if (out) *out = ReadText(base + ".out");
  if (err) *err = ReadText(base + ".err");
  fs::remove(base + ".out");
  fs::remove(base + ".err");
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string SharedDir() {
  const fs::path dir = SEMAP_SHARED_DIR;
  return fs::is_directory(dir / "data") ? fs::canonical(dir).string() : std::string();
}

}  // namespace semap::test

// Helpers of the network tests.
#include <cstdint>
#include <vector>

namespace semap::test {

namespace {

// Protocol-buffer wire format (developers.google.com/protocol-buffers/docs/encoding),
// enough for an ONNX ModelProto (onnx/onnx.proto field numbers in the comments).
std::string Varint(uint64_t value) {
  std::string bytes;
  for (; value >= 0x80; value >>= 7) bytes += static_cast<char>((value & 0x7f) | 0x80);
  return bytes + static_cast<char>(value);
}
std::string IntField(int field, int64_t value) { return Varint(static_cast<uint64_t>(field) << 3) + Varint(value); }
std::string BytesField(int field, const std::string& bytes) {
  return Varint((static_cast<uint64_t>(field) << 3) | 2) + Varint(bytes.size()) + bytes;
}

/// NodeProto: input 1, output 2, name 3, op_type 4, attribute 5.
std::string Node(const std::vector<std::string>& inputs, const std::string& output, const std::string& op,
                 const std::string& int_attribute = "", int64_t value = 0) {
  std::string node;
  for (const std::string& input : inputs) node += BytesField(1, input);
  node += BytesField(2, output) + BytesField(3, output) + BytesField(4, op);
  // AttributeProto: name 1, i 3, type 20 (INT = 2).
  if (!int_attribute.empty()) {
    node += BytesField(5, BytesField(1, int_attribute) + IntField(3, value) + IntField(20, 2));
  }
  return node;
}

/// ValueInfoProto (name 1, type 2) of a float tensor (TypeProto.tensor_type 1:
/// elem_type 1 = FLOAT, shape 2): 1x3xHxW (H, W symbolic), or an empty shape
/// (OpenCV requires one and infers the outputs').
std::string FloatTensor(const std::string& name, bool image) {
  std::string shape;  // TensorShapeProto.dim 1: dim_value 1 or dim_param 2
  if (image) {
    shape += BytesField(1, IntField(1, 1)) + BytesField(1, IntField(1, 3));
    shape += BytesField(1, BytesField(2, "h")) + BytesField(1, BytesField(2, "w"));
  }
  const std::string tensor_type = IntField(1, 1) + BytesField(2, shape);
  return BytesField(1, name) + BytesField(2, BytesField(1, tensor_type));
}

/// ModelProto: ir_version 1, graph 7 (node 1, name 2, input 11, output 12), opset_import 8.
void WriteOnnx(const std::string& path, const std::vector<std::string>& nodes, const std::string& output) {
  std::string graph;
  for (const std::string& node : nodes) graph += BytesField(1, node);
  graph += BytesField(2, "semap_test") + BytesField(11, FloatTensor("image", true)) +
           BytesField(12, FloatTensor(output, false));
  WriteText(path, IntField(1, 7) + BytesField(7, graph) + BytesField(8, IntField(2, 11)));
}

}  // namespace

std::string SharedModelsDir() {
  const fs::path dir = fs::path(SEMAP_SHARED_DIR) / "models";
  const bool complete = fs::is_directory(dir / "squeezenet1.0") && fs::is_directory(dir / "yolo-fastest-1.1") &&
                        fs::is_directory(dir / "testimages");
  return complete ? fs::canonical(dir).string() : std::string();
}

void WriteChannelMeanOnnx(const std::string& path) {
  WriteOnnx(path, {Node({"image"}, "means", "GlobalAveragePool")}, "means");
}

void WriteChannelMeanYoloOnnx(const std::string& path) {
  WriteOnnx(path,
            {Node({"image"}, "means", "GlobalAveragePool"), Node({"means", "means"}, "twice", "Concat", "axis", 1),
             Node({"twice"}, "rows", "Flatten", "axis", 1)},
            "rows");
}

std::map<std::string, std::string> FileContents(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) files[entry.path().lexically_relative(dir).string()] = ReadText(entry.path().string());
  }
  return files;
}

}  // namespace semap::test
