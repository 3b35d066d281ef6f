// 2D occupancy grid of the world's x-y plane (Sec. IV-B, IV-D, Appendix A of
// the posts paper) and its kernels: projection, beam walks, disks, labeling
// (the files: grid_file.hpp). Cell (x, y) covers
// [origin.x + x r, origin.x + (x+1) r) x [origin.y + y r, ...) for resolution
// r; cells are stored row-major from y = 0 (lowest world y). In grid.pgm, as
// in map_server, the first image row is the highest y. Kernels take cells in
// grid coordinates (continuous: cell (i, j) covers [i, i+1) x [j, j+1)).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "semap/mapping/influence.hpp"

namespace semap {

using GridCell = Eigen::Vector2i;

struct OccupancyGrid {
  static constexpr int8_t kUnknown = -1;
  static constexpr int8_t kFree = 0;
  static constexpr int8_t kOccupied = 100;

  double resolution_m = 0.05;                          ///< cell edge [m]
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();  ///< world x, y of cell (0, 0)'s lower-left corner [m]
  int width = 0;                                       ///< cells along x
  int height = 0;                                      ///< cells along y
  std::vector<int8_t> cells;                           ///< row-major, index y * width + x

  bool Inside(const GridCell& c) const { return c.x() >= 0 && c.y() >= 0 && c.x() < width && c.y() < height; }
  int8_t At(const GridCell& c) const { return cells[static_cast<size_t>(c.y()) * width + c.x()]; }
  bool Occupied(const GridCell& c) const { return Inside(c) && At(c) == kOccupied; }
  /// Continuous grid coordinates of a world point (cell (i, j) = [i, i+1) x [j, j+1)).
  Eigen::Vector2d ToGrid(const Eigen::Vector2d& p_W) const { return (p_W - origin_m) / resolution_m; }
  GridCell CellOf(const Eigen::Vector2d& p_W) const;
  Eigen::Vector2d CenterOf(const GridCell& c) const {
    return origin_m + (c.cast<double>() + Eigen::Vector2d::Constant(0.5)) * resolution_m;
  }
};

struct GridConfig {
  double resolution_m = 0.05;  ///< cell edge [m]
  double z_min_m = 0.1;        ///< points with z in [z_min, z_max] are obstacles [m]
  double z_max_m = 2.0;        ///< [m]
  int padding_cells = 2;       ///< unknown border around the map's extent [cells]
};

/// Throws UsageError naming --resolution, --z-min or --z-max.
void Validate(const GridConfig& config);

/// The most cells a grid may have (100 M: 100 MB of cells, about 1 GB with
/// the labeling); a finer grid is a UsageError naming --resolution.
inline constexpr double kMaxGridCells = 1e8;

/// Projects map points: a cell is occupied when a point with z in
/// [z_min, z_max] falls in it, free when only points below z_min (the floor)
/// do, unknown otherwise. The grid spans the points' x-y extent plus padding.
/// No points give an empty grid (0 x 0).
OccupancyGrid BuildOccupancyGrid(const std::vector<Eigen::Vector3f>& points_W, const GridConfig& config);

/// 2D beam walk (Amanatides-Woo in 2D) from `start` to `end` in grid
/// coordinates: every cell the segment passes through, in order, starting with
/// start's cell and ending with end's cell. Where the segment passes exactly
/// through a cell corner it steps diagonally (neither side cell's interior is
/// crossed), so the reversed segment gives the reversed cells.
///
/// The paper's step formula samples the beam at fixed steps of one cell,
/// p_k = start + k (cos t, sin t), and takes the cell of each sample: where
/// the beam cuts a cell corner over less than one cell of length that cell
/// can fall between two samples (skipped), and where it runs more than one
/// cell of length inside a cell two samples land in it (repeated).
/// See FixedStepCells.
std::vector<GridCell> BeamCells(const Eigen::Vector2d& start, const Eigen::Vector2d& end);

/// The paper's fixed-step sampling, for comparison: cells of start + k * dir
/// (|dir| = 1 cell), k = 0 .. steps.
std::vector<GridCell> FixedStepCells(const Eigen::Vector2d& start, double heading_rad, int steps);

/// Walks from the world point `start_W` along `heading_rad` (from +x towards
/// +y) for at most max_range_m; returns the first occupied cell, if any.
/// `visited` (optional) receives the cells walked, up to the hit.
std::optional<GridCell> CastBeam2D(const OccupancyGrid& grid, const Eigen::Vector2d& start_W, double heading_rad,
                                   double max_range_m, std::vector<GridCell>* visited = nullptr);

/// Offsets (dx, dy) with dx^2 + dy^2 <= r^2, each exactly once (Appendix A):
/// the row extents of one quadrant are found by an integer midpoint-style walk
/// of the boundary (error term updated incrementally, no square roots), then
/// mirrored to the four quadrants without repeating the axes. Rows ascending
/// in dy, then dx ascending. r < 0 gives none.
std::vector<GridCell> DiskOffsets(int r);

/// The paper's variant: the classic midpoint circle (decision variable
/// P = 1 - r, boundary pixels mirrored into eight octants) with each row
/// filled between its boundary pixels. It contains every cell of DiskOffsets(r)
/// and adds cells with r^2 < dx^2 + dy^2 < (r + 1/2)^2 (it rounds the boundary
/// to the nearest pixel instead of staying inside): 4 extra cells at r = 1 (a
/// 3 x 3 square), 8 at r = 2, 6860 over r = 0..64. Same order and uniqueness.
std::vector<GridCell> MidpointCircleOffsets(int r);

/// Occupied cells within radius r cells of `centre` (dx^2 + dy^2 <= r^2).
std::vector<GridCell> OccupiedCellsWithin(const OccupancyGrid& grid, const GridCell& centre, int r);

/// A post projected to the grid plane.
struct Post2D {
  Eigen::Vector2d position_W = Eigen::Vector2d::Zero();  ///< [m]
  int32_t label = 0;
  float weight = 1.0f;  ///< mean score x strength
};

/// Per cell label (-1 = none) and influence.
struct GridLabeling {
  std::vector<int32_t> labels;   ///< row-major like the grid
  std::vector<float> influence;
  size_t labeled = 0;
};

/// Sec. IV-D: each post influences the occupied cells in the disk of radius
/// D = config.radius_m around it (DiskOffsets, plain distance from the post to
/// the cell centre <= D); every occupied cell takes the label of strongest
/// influence (the formulas of influence.hpp).
GridLabeling LabelGrid(const OccupancyGrid& grid, const std::vector<Post2D>& posts, const InfluenceConfig& config);

}  // namespace semap
