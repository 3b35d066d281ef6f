#include <gtest/gtest.h>

#include "semap/base/error.hpp"
#include "semap/io/camera.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

// Writes `text` to `name` in `dir`; returns the path.
std::string WriteTemp(const test::TempDir& dir, const std::string& name, const std::string& text) {
  test::WriteText(dir / name, text);
  return dir / name;
}

// Every key is given, or a preset named in the file fills the rest: a
// missing key never silently takes a default.
TEST(Camera, LoadsYamlAndNamesThePresetThatFillsMissingKeys) {
  const test::TempDir dir("camera");
  const std::string keys = "# test\nfx: 600\nfy: 601.5\ncx: 320\ncy: 240\ndepth_scale: 1000\n";
  try {
    LoadIntrinsics(WriteTemp(dir, "camera_partial.yaml", keys));
    FAIL() << "a camera.yaml without width and height was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gives no width, height"), std::string::npos) << e.what();
  }
  std::string filled;
  const Intrinsics k = LoadIntrinsics(WriteTemp(dir, "camera.yaml", keys + "preset: fr1\n"), &filled);
  EXPECT_DOUBLE_EQ(k.fx, 600.0);
  EXPECT_DOUBLE_EQ(k.fy, 601.5);
  EXPECT_EQ(k.width, 640);
  EXPECT_DOUBLE_EQ(k.depth_scale, 1000.0);
  EXPECT_EQ(filled, "width, height from preset fr1");
  const Intrinsics all = LoadIntrinsics(WriteTemp(dir, "camera_all.yaml", "\xEF\xBB\xBF" + keys + "width: 640\nheight: 480\n"), &filled);
  EXPECT_EQ(all.width, 640);
  EXPECT_EQ(filled, "");
  EXPECT_THROW(LoadIntrinsics(WriteTemp(dir, "camera_fx.yaml", "fx: 1e-300\nfy: 1\ncx: 1\ncy: 1\nwidth: 2\nheight: 2\ndepth_scale: 1\n")),
               InputError);
}

TEST(Camera, RejectsUnknownKeyWithLine) {
  const test::TempDir dir("camera");
  const auto path = WriteTemp(dir, "camera_bad.yaml", "fx: 600\nfoo: 1\n");
  try {
    LoadIntrinsics(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find("foo"), std::string::npos);
  }
}

TEST(Camera, RejectsInvalidIntrinsics) {
  const test::TempDir dir("camera");
  EXPECT_THROW(LoadIntrinsics(WriteTemp(dir, "camera_neg.yaml", "fx: -1\n")), InputError);
  EXPECT_THROW(LoadIntrinsics(WriteTemp(dir, "camera_nan.yaml", "fy: abc\n")), InputError);
  Intrinsics k;
  k.cx = 1000;
  EXPECT_THROW(Validate(k), UsageError);
}

TEST(Camera, PresetsAndRoundTrip) {
  const test::TempDir dir("camera");
  EXPECT_DOUBLE_EQ(IntrinsicsPreset("fr1").fx, 517.3);
  EXPECT_THROW(IntrinsicsPreset("fr9"), UsageError);
  const std::string path = dir / "rt.yaml";
  const Intrinsics k = IntrinsicsPreset("fr3");
  SaveIntrinsics(path, k);
  const Intrinsics back = LoadIntrinsics(path);
  EXPECT_DOUBLE_EQ(back.fx, k.fx);
  EXPECT_DOUBLE_EQ(back.cy, k.cy);
  EXPECT_DOUBLE_EQ(back.depth_scale, k.depth_scale);
}

}  // namespace
}  // namespace semap
