// Helpers shared by the tests: temporary directories, small files, and a
// tiny valid TUM sequence written with OpenCV.
#pragma once

#include <filesystem>
#include <string>

namespace semap::test {

/// A fresh empty directory under the system temp dir, removed on destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& name);
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::string operator/(const std::string& relative) const { return (path_ / relative).string(); }

 private:
  std::filesystem::path path_;
};

void WriteText(const std::string& path, const std::string& text);
std::string ReadText(const std::string& path);

/// Writes a valid TUM sequence of `frames` frames (width x height, a wall
/// 2 m in front of the camera, depth_scale 5000, identity poses moving along
/// x by 1 cm per frame) with labels.csv over the labels "a", "b", "c".
void WriteTinySequence(const std::string& dir, int frames = 5, int width = 32, int height = 24);

/// Runs the semap binary with `args`; returns its exit code; stdout and
/// stderr are captured into `out`/`err` when given.
int RunSemap(const std::string& args, std::string* out = nullptr, std::string* err = nullptr);

/// The shared data directory beside the checkout, or "" when absent.
std::string SharedDir();

}  // namespace semap::test

// Helpers of the network tests (semap classify / detect): real models when
// ../shared has them, and two tiny real ONNX networks written here whose
// outputs are computable by hand, so the CLI runs end to end without ../shared.
#include <map>

namespace semap::test {

/// The shared models directory beside the checkout (squeezenet1.0/,
/// yolo-fastest-1.1/, testimages/), or "" when absent.
std::string SharedModelsDir();

/// Writes an ONNX network OpenCV dnn loads: one GlobalAveragePool, input
/// 1x3xHxW (any size), output 1x3x1x1, the mean of each blob channel. As a
/// classifier it has 3 classes whose raw scores are the channel means.
void WriteChannelMeanOnnx(const std::string& path);

/// The channel means as one YOLO row (GlobalAveragePool, Concat with
/// itself, Flatten): output 1x6, [m0, m1, m2, m0, m1, m2] read as
/// [cx, cy, w, h, objectness, score of the only class].
void WriteChannelMeanYoloOnnx(const std::string& path);

/// Every regular file under `dir`: relative path -> content.
std::map<std::string, std::string> FileContents(const std::string& dir);

}  // namespace semap::test
