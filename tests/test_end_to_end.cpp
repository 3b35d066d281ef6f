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

TEST(EndToEnd, WalkSceneIcpTrajectoryWithinCeiling) {
  test::TempDir dir("e2e_walk");
  const std::string seq = dir / "walk", out = dir / "map";
  std::string err;
  ASSERT_EQ(test::RunSemap("synth " + seq + " --trajectory walk --frames 60 --size 320x240 -q", nullptr, &err), 0)
      << err;
  // ICP is the default pose source.
  ASSERT_EQ(test::RunSemap("map " + seq + " --out " + out + " -q", nullptr, &err), 0) << err;
  ASSERT_EQ(test::RunSemap("eval trajectory --est " + out + "/poses.txt --gt " + seq + "/groundtruth.txt --json " +
                               (dir / "ate.json"),
                           nullptr, &err),
            0)
      << err;
  const auto ate = nlohmann::json::parse(test::ReadText(dir / "ate.json"));
  EXPECT_EQ(ate["associated"], 60);
  // Measured 2.1 mm ATE RMSE; the ceiling leaves room for other machines.
  EXPECT_LT(ate["ate"]["rmse_m"].get<double>(), 0.01);
  const auto summary = nlohmann::json::parse(test::ReadText(out + "/summary.json"));
  EXPECT_EQ(summary["frames"]["failed_registration"], 0);
  EXPECT_EQ(summary["poses"]["source"], "icp");
  const std::string registration = test::ReadText(out + "/registration.csv");
  EXPECT_EQ(std::count(registration.begin(), registration.end(), '\n'), 61);  // header + 60 frames
}

}  // namespace
}  // namespace semap
