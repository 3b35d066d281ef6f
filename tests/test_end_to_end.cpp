// synth -> map -> eval on the paper's spin experiment, through the binary.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_util.hpp"

namespace semap {
namespace {

TEST(EndToEnd, SpinSceneHysteresisReachesItsIouFloor) {
  test::TempDir dir("e2e_spin");
  const std::string seq = dir / "spin", out = dir / "map";
  std::string err;
  // The paper's experiment: a 360 degree in-place turn in 63 frames.
  ASSERT_EQ(test::RunSemap("synth " + seq + " --size 320x240 -q", nullptr, &err), 0) << err;
  ASSERT_EQ(test::RunSemap("map " + seq + " --out " + out + " --poses groundtruth -q", nullptr, &err), 0) << err;
  ASSERT_EQ(test::RunSemap("eval semantic --pred " + out + " --gt " + seq + " --json " + (dir / "eval.json"), nullptr,
                           &err),
            0)
      << err;
  const auto eval = nlohmann::json::parse(test::ReadText(dir / "eval.json"));
  // Measured 0.028 with the paper's settings (Th1 0.4, Th2 0.25, top 15,
  // crop on exit, AABB) on this scene: whole-frame labels give low precision
  // by design, and the frame box crops objects that just left the view.
  EXPECT_GE(eval["mean_iou"].get<double>(), 0.02);
  const auto summary = nlohmann::json::parse(test::ReadText(out + "/summary.json"));
  EXPECT_EQ(summary["frames"]["integrated"], 63);
  int labels_with_points = 0;
  for (const auto& label : summary["labels"]) labels_with_points += label["points"].get<int>() > 0;
  EXPECT_GE(labels_with_points, 4);
}

}  // namespace
}  // namespace semap
