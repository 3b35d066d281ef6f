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
