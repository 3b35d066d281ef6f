#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "semap/base/error.hpp"
#include "semap/grid/grid.hpp"
#include "semap/grid/grid_file.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

using Cells = std::vector<GridCell>;

std::vector<std::pair<int, int>> Sorted(const Cells& cells) {
  std::vector<std::pair<int, int>> v;
  for (const auto& c : cells) v.emplace_back(c.x(), c.y());
  std::sort(v.begin(), v.end());
  return v;
}

Cells Reversed(Cells c) {
  std::reverse(c.begin(), c.end());
  return c;
}

TEST(Grid, DiskOffsetsEqualBruteForceForRadius0To64) {
  for (int r = 0; r <= 64; ++r) {
    std::vector<std::pair<int, int>> brute;
    for (int dx = -r; dx <= r; ++dx)
      for (int dy = -r; dy <= r; ++dy)
        if (dx * dx + dy * dy <= r * r) brute.emplace_back(dx, dy);
    std::sort(brute.begin(), brute.end());
    const auto disk = Sorted(DiskOffsets(r));
    ASSERT_EQ(disk, brute) << "r = " << r;  // equal as sorted lists: no duplicates either
  }
  EXPECT_EQ(DiskOffsets(0), (Cells{{0, 0}}));
  EXPECT_EQ(DiskOffsets(1), (Cells{{0, -1}, {-1, 0}, {0, 0}, {1, 0}, {0, 1}}));
  EXPECT_TRUE(DiskOffsets(-1).empty());
}

TEST(Grid, PaperMidpointCircleAddsCellsJustOutsideTheDisk) {
  size_t total_extra = 0;
  for (int r = 0; r <= 64; ++r) {
    const auto mid = Sorted(MidpointCircleOffsets(r));
    const auto disk = Sorted(DiskOffsets(r));
    const std::set<std::pair<int, int>> unique(mid.begin(), mid.end());
    ASSERT_EQ(unique.size(), mid.size()) << "duplicates at r = " << r;
    ASSERT_TRUE(std::includes(mid.begin(), mid.end(), disk.begin(), disk.end())) << "r = " << r;
    for (const auto& [dx, dy] : mid) {
      const int d2 = dx * dx + dy * dy;
      if (d2 <= r * r) continue;
      ++total_extra;
      ASSERT_LT(d2, (r + 0.5) * (r + 0.5)) << "r = " << r;
    }
    if (r == 1) EXPECT_EQ(mid.size() - disk.size(), 4u);  // the 3 x 3 square
    if (r == 2) EXPECT_EQ(mid.size() - disk.size(), 8u);
  }
  EXPECT_EQ(total_extra, 6860u);
}

TEST(Grid, BeamCellsLiteralAndReversed) {
  // x boundaries at t = 1/6, 1/2, 5/6; y boundary at t = 0.357.
  const Cells shallow = {{0, 0}, {1, 0}, {1, 1}, {2, 1}, {3, 1}};
  EXPECT_EQ(BeamCells({0.5, 0.5}, {3.5, 1.9}), shallow);
  EXPECT_EQ(BeamCells({3.5, 1.9}, {0.5, 0.5}), Reversed(shallow));
  const Cells steep = {{0, 0}, {0, 1}, {0, 2}, {0, 3}};
  EXPECT_EQ(BeamCells({0.2, 0.3}, {0.7, 3.6}), steep);
  EXPECT_EQ(BeamCells({0.7, 3.6}, {0.2, 0.3}), Reversed(steep));
  // Through cell corners: diagonal steps, symmetric under reversal.
  const Cells diagonal = {{0, 0}, {1, 1}, {2, 2}};
  EXPECT_EQ(BeamCells({0.5, 0.5}, {2.5, 2.5}), diagonal);
  EXPECT_EQ(BeamCells({2.5, 2.5}, {0.5, 0.5}), Reversed(diagonal));
  // Negative coordinates and a single cell.
  EXPECT_EQ(BeamCells({-0.5, -1.5}, {1.5, -1.5}), (Cells{{-1, -2}, {0, -2}, {1, -2}}));
  EXPECT_EQ(BeamCells({0.2, 0.2}, {0.8, 0.3}), (Cells{{0, 0}}));
}

TEST(Grid, FixedStepFormulaSkipsAndRepeatsCells) {
  // Heading 30 deg from (0.5, 0.6): the walk crosses (1,0) and (2,2), unit
  // steps jump over both.
  const double heading = M_PI / 6;
  const Eigen::Vector2d start(0.5, 0.6);
  const Cells walk = BeamCells(start, start + 3.0 * Eigen::Vector2d(std::cos(heading), std::sin(heading)));
  EXPECT_EQ(walk, (Cells{{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 2}, {3, 2}}));
  EXPECT_EQ(FixedStepCells(start, heading, 3), (Cells{{0, 0}, {1, 1}, {2, 1}, {3, 2}}));
  // At 45 deg a cell holds up to sqrt(2) cells of beam: (0, 0) is sampled twice.
  EXPECT_EQ(FixedStepCells({0.1, 0.1}, M_PI / 4, 3), (Cells{{0, 0}, {0, 0}, {1, 1}, {2, 2}}));
}

OccupancyGrid EmptyGrid(int w, int h) {
  OccupancyGrid grid;
  grid.resolution_m = 0.1;
  grid.width = w;
  grid.height = h;
  grid.cells.assign(static_cast<size_t>(w) * h, OccupancyGrid::kFree);
  return grid;
}

void Occupy(OccupancyGrid& grid, int x, int y) {
  grid.cells[static_cast<size_t>(y) * grid.width + x] = OccupancyGrid::kOccupied;
}

// The 2D walk is clipped to the grid: a start far away or a huge range costs
// no more than the grid's size and finds what it found before.
TEST(Grid, CastBeam2DIsBoundedByTheGrid) {
  OccupancyGrid grid = EmptyGrid(10, 10);
  Occupy(grid, 5, 2);
  Cells visited;
  const auto hit = CastBeam2D(grid, {-1e7, 0.25}, 0.0, 1e12, &visited);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(*hit, GridCell(5, 2));
  EXPECT_EQ(visited, (Cells{{0, 2}, {1, 2}, {2, 2}, {3, 2}, {4, 2}, {5, 2}}));
  EXPECT_FALSE(CastBeam2D(grid, {0.05, 1e7}, 0.0, 1e12).has_value());  // misses the grid
}

TEST(Grid, TooManyCellsIsAUsageErrorBeforeAllocating) {
  GridConfig config;
  config.resolution_m = 1e-6;
  try {
    BuildOccupancyGrid({{0, 0, 0.5f}, {3, 2, 0.5f}}, config);
    FAIL() << "a 3e12-cell grid was accepted";
  } catch (const UsageError& e) {
    EXPECT_EQ(e.field(), "--resolution");
    EXPECT_NE(std::string(e.what()).find("raise --resolution to at least"), std::string::npos) << e.what();
  }
}

TEST(Grid, CastBeam2DReturnsFirstOccupiedCell) {
  OccupancyGrid grid = EmptyGrid(10, 10);
  Occupy(grid, 5, 2);
  Occupy(grid, 7, 2);
  Cells visited;
  const auto hit = CastBeam2D(grid, {0.05, 0.25}, 0.0, 2.0, &visited);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(*hit, GridCell(5, 2));
  EXPECT_EQ(visited, (Cells{{0, 2}, {1, 2}, {2, 2}, {3, 2}, {4, 2}, {5, 2}}));
  EXPECT_FALSE(CastBeam2D(grid, {0.05, 0.25}, M_PI, 2.0).has_value());  // away from it
  EXPECT_FALSE(CastBeam2D(grid, {0.05, 0.25}, 0.0, 0.3).has_value());   // out of range
  const auto back = CastBeam2D(grid, {0.95, 0.25}, M_PI, 2.0);           // from the right
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(*back, GridCell(7, 2));
}

TEST(Grid, OccupiedCellsWithinRadius) {
  OccupancyGrid grid = EmptyGrid(10, 10);
  Occupy(grid, 5, 5);
  Occupy(grid, 6, 6);  // dx^2 + dy^2 = 2
  Occupy(grid, 7, 5);  // 4
  Occupy(grid, 0, 0);
  EXPECT_EQ(Sorted(OccupiedCellsWithin(grid, {5, 5}, 1)), (std::vector<std::pair<int, int>>{{5, 5}}));
  EXPECT_EQ(Sorted(OccupiedCellsWithin(grid, {5, 5}, 2)),
            (std::vector<std::pair<int, int>>{{5, 5}, {6, 6}, {7, 5}}));
  EXPECT_EQ(Sorted(OccupiedCellsWithin(grid, {1, 1}, 1)), (std::vector<std::pair<int, int>>{}));
}

TEST(Grid, BuildsFromPointsAndRoundTripsMapServerFiles) {
  GridConfig config;
  config.resolution_m = 0.1;
  config.padding_cells = 0;
  const std::vector<Eigen::Vector3f> points = {
      {0.05f, 0.05f, 0.0f}, {0.15f, 0.05f, 0.02f},  // floor: free
      {0.25f, 0.05f, 1.0f}, {0.25f, 0.05f, 0.0f},   // wall: occupied
      {0.05f, 0.15f, 2.5f},                         // above z_max: ignored (extent too)
      {0.25f, 0.15f, 0.5f}};                        // occupied
  const OccupancyGrid grid = BuildOccupancyGrid(points, config);
  ASSERT_EQ(grid.width, 3);
  ASSERT_EQ(grid.height, 2);
  EXPECT_TRUE(grid.origin_m.isApprox(Eigen::Vector2d(0, 0)));
  const std::vector<int8_t> expected = {0, 0, 100, -1, -1, 100};
  EXPECT_EQ(grid.cells, expected);
  EXPECT_EQ(BuildOccupancyGrid({}, config).width, 0);
  config.z_max_m = 0.0;
  EXPECT_THROW(BuildOccupancyGrid(points, config), UsageError);

  const test::TempDir temp("grid");
  const std::filesystem::path& dir = temp.path();
  OccupancyGrid shifted = grid;
  shifted.origin_m = {-1.25, 3.5};
  SaveMapServer((dir / "grid.pgm").string(), (dir / "grid.yaml").string(), shifted);
  const OccupancyGrid back = LoadMapServer((dir / "grid.yaml").string());
  EXPECT_EQ(back.width, 3);
  EXPECT_EQ(back.height, 2);
  EXPECT_DOUBLE_EQ(back.resolution_m, 0.1);
  EXPECT_TRUE(back.origin_m.isApprox(Eigen::Vector2d(-1.25, 3.5)));
  EXPECT_EQ(back.cells, expected);
  // map_server orientation: the first image row is the highest y.
  const cv::Mat image = cv::imread((dir / "grid.pgm").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(image.type(), CV_8UC1);
  EXPECT_EQ(image.at<uint8_t>(0, 0), 205);  // cell (0, 1): unknown
  EXPECT_EQ(image.at<uint8_t>(1, 0), 254);  // cell (0, 0): free
  EXPECT_EQ(image.at<uint8_t>(1, 2), 0);    // cell (2, 0): occupied
  EXPECT_THROW(LoadMapServer((dir / "missing.yaml").string()), InputError);
}

TEST(Grid, LabelsOccupiedCellsByPostInfluenceAndWritesImages) {
  OccupancyGrid grid = EmptyGrid(10, 4);
  for (int x = 0; x < 10; ++x) Occupy(grid, x, 1);  // a wall along row 1
  // Post 0 (label 2) at cell (1, 1)'s centre, post 1 (label 0) at (7, 1)'s.
  const std::vector<Post2D> posts = {{{0.15, 0.15}, 2, 1.0f}, {{0.75, 0.15}, 0, 1.0f}};
  InfluenceConfig config;
  config.radius_m = 0.25;  // 2.5 cells
  const GridLabeling labeling = LabelGrid(grid, posts, config);
  std::vector<int32_t> row1(labeling.labels.begin() + 10, labeling.labels.begin() + 20);
  // Linear influence (D - d) / D >= 0.1: cells up to 2 away from each post.
  EXPECT_EQ(row1, (std::vector<int32_t>{2, 2, 2, 2, -1, 0, 0, 0, 0, 0}));
  EXPECT_NEAR(labeling.influence[10 + 2], 0.6, 1e-5);  // 0.1 m from post 0
  EXPECT_EQ(labeling.labeled, 9u);
  for (int x = 0; x < 10; ++x) EXPECT_EQ(labeling.labels[x], -1);  // free cells stay unlabeled

  const test::TempDir temp("grid");
  const std::filesystem::path& dir = temp.path();
  SaveLabelPgm((dir / "labels.pgm").string(), grid, labeling, 3);
  const cv::Mat pgm = cv::imread((dir / "labels.pgm").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(pgm.rows, 4);
  ASSERT_EQ(pgm.cols, 10);
  ASSERT_EQ(pgm.type(), CV_8UC1);
  // 0 = no label (free, unknown or unreached cells), class index + 1 otherwise.
  EXPECT_EQ(pgm.at<uint8_t>(2, 0), 3);  // label 2; row 1 is image row 4 - 1 - 1
  EXPECT_EQ(pgm.at<uint8_t>(2, 4), 0);  // occupied, no label
  EXPECT_EQ(pgm.at<uint8_t>(2, 9), 1);  // label 0, the first class
  EXPECT_EQ(pgm.at<uint8_t>(3, 0), 0);  // free
  SaveLabelPng((dir / "labels.png").string(), grid, labeling, {"chair", "table", "door"});
  const cv::Mat png = cv::imread((dir / "labels.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(png.empty());
  // Cells are k x k squares (k = 80: 10 cells up to 800 px), the legend to the right.
  const int k = LabelPngCellPx(10, 4);
  EXPECT_EQ(k, 80);
  EXPECT_EQ(png.rows, 4 * k);
  EXPECT_GT(png.cols, 10 * k);
  const Eigen::Vector3i door = ClassColorBgr(2);
  // Every pixel of cell (row 2, column 0) and none of its neighbour's.
  for (const cv::Point& p : {cv::Point(0, 2 * k), cv::Point(k - 1, 3 * k - 1), cv::Point(k / 2, 2 * k + k / 2)}) {
    EXPECT_EQ(png.at<cv::Vec3b>(p), cv::Vec3b(door[0], door[1], door[2])) << p;
  }
  EXPECT_EQ(png.at<cv::Vec3b>(2 * k + k / 2, 4 * k + k / 2), cv::Vec3b(0, 0, 0));  // occupied, unlabeled
  EXPECT_EQ(png.at<cv::Vec3b>(2 * k, 4 * k - 1), cv::Vec3b(door[0], door[1], door[2]));  // cell 3, label 2
  EXPECT_EQ(png.at<cv::Vec3b>(3 * k + 1, 1), cv::Vec3b(255, 255, 255));  // row 0 free
  EXPECT_EQ(LabelPngCellPx(1000, 20), 1);
  EXPECT_EQ(LabelPngCellPx(3, 399), 3);
}

// labels.pgm stores class index + 1: 8 bits hold 255 classes (the last one
// as 255), a 256th makes the image 16-bit; 0 stays "none" in both.
TEST(Grid, LabelPgmWidensPast255Classes) {
  OccupancyGrid grid = EmptyGrid(2, 1);
  Occupy(grid, 0, 0);
  GridLabeling labeling;
  labeling.labels = {254, -1};
  const test::TempDir temp("grid_pgm");
  const std::string path = temp / "labels.pgm";
  SaveLabelPgm(path, grid, labeling, 255);
  cv::Mat pgm = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(pgm.type(), CV_8UC1);
  EXPECT_EQ(pgm.at<uint8_t>(0, 0), 255);
  EXPECT_EQ(pgm.at<uint8_t>(0, 1), 0);
  labeling.labels = {299, -1};
  SaveLabelPgm(path, grid, labeling, 300);
  pgm = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(pgm.type(), CV_16UC1);
  EXPECT_EQ(pgm.at<uint16_t>(0, 0), 300);
  EXPECT_EQ(pgm.at<uint16_t>(0, 1), 0);
  EXPECT_THROW(SaveLabelPgm(path, grid, labeling, 70000), Error);
}

}  // namespace
}  // namespace semap
