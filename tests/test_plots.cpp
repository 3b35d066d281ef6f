// Tests of semap's pictures (lib/semap/plots, the grid's labels.png is in
// test_grid.cpp): hand-made inputs whose pixels are known, checked by pixel
// statistics at the places the layouts compute; `semap render` and the
// pictures of `semap map` through the binary.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "semap/base/error.hpp"
#include "semap/io/cloud_file.hpp"
#include "semap/plots/canvas.hpp"
#include "semap/plots/point_render.hpp"
#include "semap/plots/profile_plot.hpp"
#include "semap/plots/topdown_plot.hpp"
#include "semap/plots/world_view.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

cv::Vec3b Bgr(const cv::Scalar& c) {
  return cv::Vec3b(static_cast<uchar>(c[0]), static_cast<uchar>(c[1]), static_cast<uchar>(c[2]));
}
const cv::Vec3b kWhite(255, 255, 255), kBlack(0, 0, 0);

/// Pixels of exactly `color` in the (clipped) rectangle.
int CountColor(const cv::Mat& image, cv::Rect rect, const cv::Vec3b& color) {
  rect &= cv::Rect(0, 0, image.cols, image.rows);
  int n = 0;
  for (int y = rect.y; y < rect.y + rect.height; ++y)
    for (int x = rect.x; x < rect.x + rect.width; ++x) n += image.at<cv::Vec3b>(y, x) == color;
  return n;
}

/// Pixels darker than mid-grey (anti-aliased text has few exactly black ones).
int CountDark(const cv::Mat& image, cv::Rect rect) {
  rect &= cv::Rect(0, 0, image.cols, image.rows);
  int n = 0;
  for (int y = rect.y; y < rect.y + rect.height; ++y)
    for (int x = rect.x; x < rect.x + rect.width; ++x) {
      const cv::Vec3b c = image.at<cv::Vec3b>(y, x);
      n += c[0] + c[1] + c[2] < 300;
    }
  return n;
}

/// The 5 x 5 square around a fractional pixel.
cv::Rect Around(cv::Point2d p, int r = 2) { return cv::Rect(cvRound(p.x) - r, cvRound(p.y) - r, 2 * r + 1, 2 * r + 1); }

cv::Vec3b At(const cv::Mat& image, cv::Point2d p) { return image.at<cv::Vec3b>(cvRound(p.y), cvRound(p.x)); }

TEST(PlotsCanvas, NiceTicksAndTheirText) {
  EXPECT_DOUBLE_EQ(NiceStep(0.3), 0.5);
  EXPECT_DOUBLE_EQ(NiceStep(2.0), 2.0);
  EXPECT_DOUBLE_EQ(NiceStep(7.0), 10.0);
  EXPECT_DOUBLE_EQ(NiceStep(0.011), 0.02);
  EXPECT_EQ(NiceTicks(0.0, 1.0, 3), (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_EQ(NiceTicks(-0.5, 29.5, 12), (std::vector<double>{0, 5, 10, 15, 20, 25}));
  EXPECT_EQ(NiceTicks(3.0, 3.0, 5), (std::vector<double>{3.0}));
  for (int n : {2, 3, 7, 12}) EXPECT_LE(static_cast<int>(NiceTicks(0.0, 137.0, n).size()), n) << n;
  EXPECT_EQ(TickText(0.5, 0.5), "0.5");
  EXPECT_EQ(TickText(20.0, 5.0), "20");
  EXPECT_EQ(TickText(0.25, 0.05), "0.25");
  EXPECT_EQ(LegendSize({}), cv::Size(0, 0));
}

/// 20 frames; "a" at 0.1 except 0.8 over frames 5-9 (its cycle, open there);
/// "b" at 0.6 throughout with no cycle data.
ProfileData HandMadeProfile() {
  ProfileData data;
  data.title = "test profile";
  data.value_name = "probability";
  data.y_max = 1.0;
  data.levels = {{"Th1 0.4", 0.4}, {"Th2 0.25", 0.25}};
  ProfileSeries a{"a", 0, {}, {}}, b{"b", 1, {}, {}};
  for (int f = 0; f < 20; ++f) {
    data.frames_x.push_back(f);
    const bool in_cycle = f >= 5 && f <= 9;
    a.values.push_back(in_cycle ? 0.8 : 0.1);
    a.open.push_back(in_cycle);
    b.values.push_back(0.6);
  }
  data.series = {a, b};
  return data;
}

TEST(PlotsProfile, SeriesCyclesAndThresholdsWhereTheyBelong) {
  const ProfileData data = HandMadeProfile();
  const cv::Mat image = DrawProfile(data);
  const ProfileLayout layout = LayoutProfile(data, {});
  ASSERT_EQ(image.size(), layout.size_px);
  EXPECT_EQ(image.cols, 1200);
  ASSERT_EQ(layout.panels.size(), 2u);
  const Axes& pa = layout.panels[0];
  const Axes& pb = layout.panels[1];
  EXPECT_LT(pa.area_px.y + pa.area_px.height, pb.area_px.y);  // stacked, a on top
  const cv::Vec3b color_a = Bgr(LabelColorBgr(0)), color_b = Bgr(LabelColorBgr(1));

  // a's line: high inside its cycle, low outside, never the other way round.
  EXPECT_GT(CountColor(image, Around({pa.X(7), pa.Y(0.8)}), color_a), 3);
  EXPECT_EQ(CountColor(image, Around({pa.X(15), pa.Y(0.8)}), color_a), 0);
  EXPECT_GT(CountColor(image, Around({pa.X(15), pa.Y(0.1)}), color_a), 3);
  EXPECT_EQ(CountColor(image, Around({pa.X(7), pa.Y(0.1)}), color_a), 0);
  // b's line at 0.6 across its own panel only.
  for (int f : {0, 7, 19}) EXPECT_GT(CountColor(image, Around({pb.X(f), pb.Y(0.6)}), color_b), 3) << f;
  EXPECT_EQ(CountColor(image, pa.area_px, color_b), 0);

  // The cycle's columns are tinted towards a's colour, the others white.
  const cv::Vec3b shaded = At(image, {pa.X(7), pa.Y(0.6)});
  EXPECT_NE(shaded, kWhite);
  for (int c = 0; c < 3; ++c) {
    EXPECT_GE(shaded[c], color_a[c]);
    EXPECT_LE(shaded[c], 255);
  }
  for (int f : {5, 9}) EXPECT_EQ(At(image, {pa.X(f), pa.Y(0.65)}), shaded) << f;
  for (int f : {2, 4, 10, 15}) EXPECT_EQ(At(image, {pa.X(f), pa.Y(0.65)}), kWhite) << f;
  EXPECT_EQ(At(image, {pb.X(7), pb.Y(0.3)}), kWhite);  // no cycle data: no shading

  // Th1 is a black dashed row, Th2 a grey one, in both panels.
  for (const Axes& axes : {pa, pb}) {
    const int th1 = cvRound(axes.Y(0.4)), th2 = cvRound(axes.Y(0.25));
    const cv::Rect inner(axes.area_px.x + 2, 0, axes.area_px.width - 4, 1);
    const int width = inner.width;
    EXPECT_GT(CountColor(image, inner + cv::Point(0, th1), kBlack), width / 2);
    EXPECT_LT(CountColor(image, inner + cv::Point(0, th1 + 4), kBlack), width / 20);
    EXPECT_GT(CountColor(image, inner + cv::Point(0, th2), cv::Vec3b(110, 110, 110)), width / 3);
  }
}

TEST(PlotsProfile, EmptyAndMalformedInput) {
  const cv::Mat empty = DrawProfile(ProfileData{});
  EXPECT_EQ(empty.cols, 1200);
  EXPECT_GT(empty.rows, 100);
  EXPECT_GT(CountDark(empty, cv::Rect(0, 0, empty.cols, empty.rows)), 50);  // title and note
  ProfileData frames_only;
  frames_only.frames_x = {0, 1, 2};
  EXPECT_NO_THROW(DrawProfile(frames_only));
  ProfileData bad = HandMadeProfile();
  bad.series[0].values.pop_back();
  EXPECT_THROW(DrawProfile(bad), Error);
  ProfilePlotConfig narrow;
  narrow.width_px = 700;
  EXPECT_THROW(DrawProfile(HandMadeProfile(), narrow), UsageError);
  // Detections: the panels' top follows the largest count.
  ProfileData counts;
  counts.frames_x = {0, 1, 2, 3};
  counts.series = {{"chair", 3, {0, 4, 2, 0}, {}}};
  const ProfileLayout layout = LayoutProfile(counts, {});
  EXPECT_DOUBLE_EQ(layout.panels[0].y_max, 4.0);
  const cv::Mat image = DrawProfile(counts);
  EXPECT_GT(CountColor(image, Around({layout.panels[0].X(1), layout.panels[0].Y(4)}), Bgr(LabelColorBgr(3))), 3);
}

/// Label 0 fills [0,1] x [0,1] at z 0.5, label 1 fills [2,3] x [0,1] at
/// z 0.5, unlabeled points the strip [0,3] x [2,2.2] at z 0; the camera
/// walks y = -0.5 from x 0.5 to 2.5; one box (id 7, label 1) around label 1.
TopdownData HandMadeTopdown() {
  TopdownData data;
  data.title = "test top-down";
  data.label_names = {"chair", "table"};
  for (float x = 0; x <= 3.0f; x += 0.01f)
    for (float y = 0; y <= 2.2f; y += 0.01f) {
      int label = -2;
      float z = 0.5f;
      if (y <= 1.0f && x <= 1.0f) label = 0;
      if (y <= 1.0f && x >= 2.0f) label = 1;
      if (y >= 2.0f) label = -1, z = 0.0f;
      if (label == -2) continue;
      data.points_W.emplace_back(x, y, z);
      data.labels.push_back(label);
    }
  // Above label 0 at (0.5, 0.5) a label 1 point wins; one below it does not.
  data.points_W.emplace_back(0.5f, 0.5f, 0.9f);
  data.labels.push_back(1);
  data.points_W.emplace_back(0.7f, 0.7f, 0.1f);
  data.labels.push_back(1);
  for (float x = 0.5f; x <= 2.5f; x += 0.25f) data.trajectory_W.emplace_back(x, -0.5f, 1.0f);
  data.boxes = {{7, 1, {2.0f, 0.0f, 0.0f}, {3.0f, 1.0f, 1.0f}}};
  return data;
}

TEST(PlotsTopdown, TwoLabelsGreyTrajectoryBoxAndScale) {
  const TopdownData data = HandMadeTopdown();
  const cv::Mat image = DrawTopdown(data);
  const TopdownLayout layout = LayoutTopdown(data, {});
  ASSERT_EQ(image.size(), layout.size_px);
  EXPECT_EQ(std::max(image.cols, image.rows), 1200);
  const cv::Vec3b chair = Bgr(LabelColorBgr(0)), table = Bgr(LabelColorBgr(1)), grey = Bgr(UnlabeledColorBgr());
  auto px = [&](float x, float y) { return layout.ToPixel({x, y, 0.0f}); };
  // Each label's colour fills its own square, the unlabeled strip is grey,
  // the gap between the squares white; +y is up the picture.
  for (auto [x, y] : {std::pair{0.25f, 0.25f}, {0.8f, 0.2f}, {0.2f, 0.8f}}) EXPECT_EQ(At(image, px(x, y)), chair);
  for (auto [x, y] : {std::pair{2.5f, 0.5f}, {2.8f, 0.2f}}) EXPECT_EQ(At(image, px(x, y)), table);
  EXPECT_EQ(At(image, px(1.5f, 2.1f)), grey);
  EXPECT_EQ(At(image, px(1.5f, 0.5f)), kWhite);
  EXPECT_LT(px(1.5f, 2.1f).y, px(1.5f, 0.5f).y);
  const cv::Rect chair_square(cv::Point(px(0.05f, 0.95f)), cv::Point(px(0.95f, 0.05f)));
  EXPECT_GT(CountColor(image, chair_square, chair), 0.95 * chair_square.area());
  EXPECT_EQ(CountColor(image, chair_square, table), 9);  // only the point above it, a 3 x 3 splat
  // The highest point of a pixel wins.
  EXPECT_EQ(At(image, px(0.5f, 0.5f)), table);
  EXPECT_EQ(At(image, px(0.7f, 0.7f)), chair);
  // The trajectory is black along its path and nowhere beside it.
  for (float x : {0.6f, 1.0f, 1.5f, 2.0f, 2.4f}) EXPECT_GT(CountColor(image, Around(px(x, -0.5f), 1), kBlack), 0) << x;
  EXPECT_EQ(CountColor(image, Around(px(1.5f, -0.3f), 3), kBlack), 0);
  // The box: its outline left of label 1's square (a dark rim outside the
  // coloured edge), its id tag above its top-left corner.
  EXPECT_GT(CountDark(image, cv::Rect(cv::Point(px(2.0f, 1.0f)) + cv::Point(0, -20), cv::Size(30, 18))), 5);
  // The scale bar: a black bar under the map's bottom-left corner.
  const cv::Rect below(layout.map_px.x, layout.map_px.y + layout.map_px.height + 2, layout.map_px.width / 3, 40);
  EXPECT_GT(CountColor(image, below, kBlack), 100);
  // The legend: both names' swatches, grey for unlabeled.
  for (const cv::Vec3b& c : {chair, table, grey}) EXPECT_GT(CountColor(image, layout.legend_px, c), 100);
}

TEST(PlotsTopdown, EachPixelShowsTheHighestPointWithinTheRadiusAsPaintingEverySquareWould) {
  // Random points on a coarse height lattice (many ties), some just outside
  // the map area's pixels, against painting each point's square in turn
  // over a height buffer (a later point of equal height does not win).
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> xy(0.0f, 2.0f);
  std::uniform_int_distribution<int> level(0, 3), label(-1, 4);
  TopdownData data;
  data.label_names = {"a", "b", "c", "d", "e"};
  data.voxel_m = 0.001;
  for (int i = 0; i < 20000; ++i) {
    data.points_W.emplace_back(xy(rng), xy(rng), 0.25f * level(rng));
    data.labels.push_back(label(rng));
  }
  for (int r : {0, 1, 3}) {
    TopdownConfig config;
    config.point_radius_px = r;
    const cv::Mat image = DrawTopdown(data, config);
    const TopdownLayout layout = LayoutTopdown(data, config);
    const cv::Rect& area = layout.map_px;
    cv::Mat expected(area.size(), CV_8UC3, cv::Scalar(255, 255, 255));
    cv::Mat top(area.size(), CV_32FC1, cv::Scalar(-std::numeric_limits<float>::infinity()));
    for (size_t i = 0; i < data.points_W.size(); ++i) {
      const cv::Point2d p = layout.ToPixel(data.points_W[i]);
      const int u = static_cast<int>(std::floor(p.x)) - area.x, v = static_cast<int>(std::floor(p.y)) - area.y;
      const cv::Vec3b color = Bgr(data.labels[i] >= 0 ? LabelColorBgr(data.labels[i]) : UnlabeledColorBgr());
      for (int y = std::max(0, v - r); y <= std::min(area.height - 1, v + r); ++y) {
        for (int x = std::max(0, u - r); x <= std::min(area.width - 1, u + r); ++x) {
          if (data.points_W[i].z() > top.at<float>(y, x)) {
            top.at<float>(y, x) = data.points_W[i].z();
            expected.at<cv::Vec3b>(y, x) = color;
          }
        }
      }
    }
    cv::Mat diff;
    cv::absdiff(image(area), expected, diff);
    EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0) << "radius " << r;
    EXPECT_GT(CountColor(image, area, Bgr(LabelColorBgr(4))), 1000) << "radius " << r;
  }
}

TEST(PlotsTopdown, UpAxisEmptyInputAndErrors) {
  // -y up (first camera's frame): +z is up the picture, x to the right.
  TopdownData data;
  data.up = WorldUp::kMinusY;
  data.points_W = {{0, 0, 0}, {0, 0, 2}, {1, 0, 0}};
  data.labels = {0, 1, -1};
  const TopdownLayout layout = LayoutTopdown(data, {});
  EXPECT_LT(layout.ToPixel({0, 0, 2}).y, layout.ToPixel({0, 0, 0}).y);
  EXPECT_GT(layout.ToPixel({1, 0, 0}).x, layout.ToPixel({0, 0, 0}).x);
  // Looking down -y, the point at y = -1 is the higher one.
  data.points_W = {{0.5f, 0.0f, 0.5f}, {0.5f, -1.0f, 0.5f}};
  data.labels = {0, 1};
  const cv::Mat image = DrawTopdown(data);
  EXPECT_EQ(At(image, LayoutTopdown(data, {}).ToPixel({0.5f, 0.0f, 0.5f})), Bgr(LabelColorBgr(1)));

  const cv::Mat empty = DrawTopdown(TopdownData{});
  EXPECT_EQ(std::max(empty.cols, empty.rows), 1200);
  TopdownData bad;
  bad.points_W = {{0, 0, 0}};
  EXPECT_THROW(DrawTopdown(bad), Error);
  TopdownConfig small;
  small.long_side_px = 500;
  EXPECT_THROW(DrawTopdown(TopdownData{}, small), UsageError);
}

TEST(PlotsTopdown, TheUpOfARunFollowsItsPosesAndItsCameras) {
  // One camera held level, its up along +z (as semap synth holds it), and
  // the same camera as a world in its own axes has it (up along -y).
  semap::Trajectory upright(1), own_axes(1);
  upright[0].T_W_C.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // columns: right -y, down -z, forward +x
  EXPECT_EQ(WorldUpOfRun("groundtruth", "groundtruth", upright), WorldUp::kPlusZ);
  EXPECT_EQ(WorldUpOfRun("groundtruth", "groundtruth", own_axes), WorldUp::kMinusY);
  EXPECT_EQ(WorldUpOfRun("icp", "identity", upright), WorldUp::kMinusY);
  EXPECT_EQ(WorldUpOfRun("groundtruth", "groundtruth", {}), WorldUp::kPlusZ);
  EXPECT_TRUE(MapZIsUp("groundtruth", "groundtruth", upright));
  EXPECT_FALSE(MapZIsUp("groundtruth", "groundtruth", own_axes));
  EXPECT_FALSE(MapZIsUp("icp", "identity", upright));
}

TEST(PlotsTopdown, ThreadsDrawTheSamePicture) {
  // 60 k points on a 2 x 1 m grid of 1 cm: each cell holds three of them
  // (k, k + 20000, k + 40000) at one height, of labels 0, 1 and 2, and the
  // threads split the points between them. The first (label 0) must win
  // whichever thread took the others.
  TopdownData data;
  data.voxel_m = 0.01;
  for (int k = 0; k < 60000; ++k) {
    const int cell = k % 20000;
    data.points_W.emplace_back(0.01f * (cell % 200), 0.01f * (cell / 200), 0.05f * (cell % 2));
    data.labels.push_back(k / 20000);
  }
  data.trajectory_W = {{0, 0, 1}, {2, 1, 1}};
  const cv::Mat one = DrawTopdown(data);
  const cv::Rect area = LayoutTopdown(data, {}).map_px;
  ASSERT_GT(CountColor(one, area, Bgr(LabelColorBgr(0))), 100000);
  ASSERT_EQ(CountColor(one, area, Bgr(LabelColorBgr(1))) + CountColor(one, area, Bgr(LabelColorBgr(2))), 0);
  for (const int threads : {2, 3, 8}) {
    TopdownConfig config;
    config.threads = threads;
    const cv::Mat many = DrawTopdown(data, config);
    cv::Mat diff;
    cv::absdiff(one, many, diff);
    EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0) << threads << " threads";
  }
  TopdownConfig none;
  none.threads = 0;
  EXPECT_THROW(DrawTopdown(data, none), UsageError);
}

TEST(PlotsRender, ViewsKeepTheNearestPoint) {
  // A red square at x in [0, 1], a blue one at x in [2, 3], both in z = 0;
  // a green point above the red square's centre.
  std::vector<Eigen::Vector3f> points;
  std::vector<std::array<uint8_t, 3>> colors;
  for (float x = 0; x <= 3.0f; x += 0.01f)
    for (float y = 0; y <= 1.0f; y += 0.01f) {
      if (x > 1.0f && x < 2.0f) continue;
      points.emplace_back(x, y, 0.0f);
      colors.push_back(x <= 1.0f ? std::array<uint8_t, 3>{255, 0, 0} : std::array<uint8_t, 3>{0, 0, 255});
    }
  points.emplace_back(0.5f, 0.5f, 1.0f);
  colors.push_back({0, 255, 0});
  RenderConfig config;
  const cv::Mat top = RenderPoints(points, colors, config);
  ASSERT_EQ(top.size(), cv::Size(1200, 900));
  const ViewCamera camera(points, config);
  const cv::Vec3b red(0, 0, 255), blue(255, 0, 0), green(0, 255, 0);
  EXPECT_EQ(At(top, camera.Project({0.25f, 0.25f, 0}).pixel), red);
  EXPECT_EQ(At(top, camera.Project({2.5f, 0.5f, 0}).pixel), blue);
  EXPECT_EQ(At(top, camera.Project({1.5f, 0.5f, 0}).pixel), kWhite);
  EXPECT_EQ(At(top, camera.Project({0.5f, 0.5f, 0}).pixel), green);  // above: nearer from the top
  EXPECT_LT(camera.Project({0.5f, 0.5f, 0}).pixel.x, camera.Project({2.5f, 0.5f, 0}).pixel.x);
  EXPECT_GT(camera.Project({0.5f, 0.0f, 0}).pixel.y, camera.Project({0.5f, 1.0f, 0}).pixel.y);  // +y up
  // The cloud fills the width but for the margins.
  EXPECT_NEAR(camera.Project({3, 0.5f, 0}).pixel.x - camera.Project({0, 0.5f, 0}).pixel.x, 1200 * 0.9, 2);
  const int red_pixels = CountColor(top, cv::Rect(0, 0, 1200, 900), red);
  EXPECT_NEAR(red_pixels, CountColor(top, cv::Rect(0, 0, 1200, 900), blue), red_pixels * 0.05);

  // From the front (looking along +y) the green point is above the squares,
  // and at the red square's front row the nearest (y = 0) points show.
  config.view = RenderView::kFront;
  const cv::Mat front = RenderPoints(points, colors, config);
  const ViewCamera front_camera(points, config);
  EXPECT_LT(front_camera.Project({0.5f, 0.5f, 1.0f}).pixel.y, front_camera.Project({0.5f, 0.5f, 0}).pixel.y);
  EXPECT_EQ(At(front, front_camera.Project({0.5f, 0.5f, 1.0f}).pixel), green);
  EXPECT_LT(front_camera.Project({0.5f, 0.0f, 0}).depth_m, front_camera.Project({0.5f, 1.0f, 0}).depth_m);

  // In perspective both squares are in the picture, the nearer one larger.
  config.view = RenderView::kPerspective;
  const cv::Mat persp = RenderPoints(points, colors, config);
  EXPECT_GT(CountColor(persp, cv::Rect(0, 0, 1200, 900), red), 1000);
  EXPECT_GT(CountColor(persp, cv::Rect(0, 0, 1200, 900), blue), 1000);
  const ViewCamera persp_camera(points, config);
  for (const auto& p : points) {
    const Projection q = persp_camera.Project(p);
    ASSERT_TRUE(q.visible);
    ASSERT_GE(q.pixel.x, 0);
    ASSERT_LT(q.pixel.x, 1200);
    ASSERT_GE(q.pixel.y, 0);
    ASSERT_LT(q.pixel.y, 900);
  }

  EXPECT_NO_THROW(RenderPoints({}, {}, config));
  EXPECT_THROW(RenderPoints(points, {}, config), Error);
  EXPECT_THROW(ParseRenderView("side"), UsageError);
  config.width_px = 100;
  EXPECT_THROW(RenderPoints({}, {}, config), UsageError);
}

/// A map output holding map.pcd (labels 0 and 1 as two squares) and classes.txt.
void WriteMapOutput(const std::string& dir) {
  fs::create_directories(dir);
  pcl::PointCloud<pcl::PointXYZRGBL> map;
  for (float x = 0; x <= 3.0f; x += 0.01f)
    for (float y = 0; y <= 1.0f; y += 0.01f) {
      if (x > 1.0f && x < 2.0f) continue;
      pcl::PointXYZRGBL p;
      p.x = x, p.y = y, p.z = 0;
      p.label = x <= 1.0f ? 0 : 1;
      const cv::Scalar c = LabelColorBgr(static_cast<int>(p.label));
      p.r = static_cast<uint8_t>(c[2]), p.g = static_cast<uint8_t>(c[1]), p.b = static_cast<uint8_t>(c[0]);
      map.push_back(p);
    }
  SavePcd(dir + "/map.pcd", map);
  test::WriteText(dir + "/classes.txt", "chair\ntable\n");
}

TEST(PlotsRender, CliTopViewAndErrors) {
  const test::TempDir temp("plots_render");
  const std::string dir = temp / "out", png = temp / "top.png";
  WriteMapOutput(dir);
  std::string out, err;
  ASSERT_EQ(test::RunSemap("render " + dir + " --view top --out " + png + " --width 1000", &out, &err), 0) << err;
  const cv::Mat image = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 1000);
  EXPECT_EQ(image.rows, 750 + TitleHeight());
  const cv::Vec3b chair = Bgr(LabelColorBgr(0)), table = Bgr(LabelColorBgr(1));
  const cv::Rect left(0, 0, 500, image.rows), right(500, 0, 500, image.rows);
  // Label 0 on the left, label 1 on the right (the legend's swatches aside).
  EXPECT_GT(CountColor(image, left, chair), 50000);
  EXPECT_LT(CountColor(image, right, chair), 10);
  EXPECT_GT(CountColor(image, right, table), 50000);
  EXPECT_LT(CountColor(image, left, table), 400);
  EXPECT_EQ(test::RunSemap("render " + dir + " --view perspective --out " + png + " -q"), 0);
  EXPECT_EQ(test::RunSemap("render --help", &out), 0);
  EXPECT_NE(out.find("--view"), std::string::npos);

  // Usage errors: exit 2, nothing written.
  const std::string other = temp / "other.png";
  EXPECT_EQ(test::RunSemap("render " + dir + " --view side --out " + other, nullptr, &err), 2);
  EXPECT_NE(err.find("--view"), std::string::npos) << err;
  EXPECT_EQ(test::RunSemap("render " + dir + " --out " + temp / "top.jpg", nullptr, &err), 2);
  EXPECT_EQ(test::RunSemap("render " + dir + " --out " + dir + "/view.png", nullptr, &err), 2);
  EXPECT_EQ(test::RunSemap("render " + dir + " --out " + other + " --width 10", nullptr, &err), 2);
  EXPECT_FALSE(fs::exists(other));
  EXPECT_FALSE(fs::exists(dir + "/view.png"));
  // Missing inputs: exit 1 with the path.
  const std::string missing = temp / "no_such_dir";
  EXPECT_EQ(test::RunSemap("render " + missing + " --out " + other, nullptr, &err), 1);
  EXPECT_NE(err.find(missing), std::string::npos) << err;
  const std::string empty_dir = temp / "empty";
  fs::create_directories(empty_dir);
  EXPECT_EQ(test::RunSemap("render " + empty_dir + " --out " + other, nullptr, &err), 1);
  EXPECT_NE(err.find(empty_dir + "/map.pcd"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(other));
}

TEST(PlotsCli, MapDrawsProfileAndTopdownUnlessNoPlots) {
  const test::TempDir temp("plots_map");
  const std::string seq = temp / "seq";
  ASSERT_EQ(test::RunSemap("synth " + seq + " --frames 8 --size 96x72 --gt-voxel 0.05 -q"), 0);
  std::string err;
  for (const char* method : {"hysteresis", "posts"}) {
    const std::string out = temp / (std::string("out_") + method);
    ASSERT_EQ(test::RunSemap("map " + seq + " --out " + out + " --method " + method +
                                 " --poses groundtruth --voxel 0.05 -q",
                             nullptr, &err),
              0)
        << err;
    const cv::Mat profile = cv::imread(out + "/profile.png", cv::IMREAD_COLOR);
    const cv::Mat topdown = cv::imread(out + "/topdown.png", cv::IMREAD_COLOR);
    ASSERT_FALSE(profile.empty()) << method;
    ASSERT_FALSE(topdown.empty()) << method;
    EXPECT_EQ(profile.cols, 1200);
    EXPECT_EQ(std::max(topdown.cols, topdown.rows), 1200);
    // Not blank: the first label's colour in both, grey unlabeled or labeled points over much of the top view.
    const cv::Vec3b first = Bgr(LabelColorBgr(0));
    EXPECT_GT(CountColor(profile, cv::Rect(0, 0, profile.cols, profile.rows), first), 200) << method;
    EXPECT_GT(CountColor(topdown, cv::Rect(0, 0, topdown.cols, topdown.rows), kWhite), 0);
    EXPECT_LT(CountColor(topdown, cv::Rect(0, 0, topdown.cols, topdown.rows), kWhite), topdown.total() * 0.8)
        << method;
  }
  const std::string bare = temp / "bare";
  ASSERT_EQ(test::RunSemap("map " + seq + " --out " + bare + " --poses groundtruth --voxel 0.05 -q --no-plots"), 0);
  EXPECT_TRUE(fs::exists(bare + "/map.pcd"));
  for (const auto& entry : fs::recursive_directory_iterator(bare)) {
    EXPECT_NE(entry.path().extension(), ".png") << entry.path();
  }
  EXPECT_NE(test::ReadText(bare + "/config.ini").find("no-plots = true"), std::string::npos);
}

}  // namespace
}  // namespace semap
