#include "semap/grid/grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "semap/base/error.hpp"
#include "semap/grid/grid_settings.hpp"

namespace semap {
namespace {

/// Row extents of one quadrant: ext[y] = largest x with x^2 + y^2 <= r^2,
/// by an integer walk of the boundary with e = r^2 - x^2 - y^2.
std::vector<int> ExactExtents(int r) {
  std::vector<int> ext(r + 1);
  int64_t x = r, e = 0;
  for (int64_t y = 0; y <= r; ++y) {
    if (y > 0) e -= 2 * y - 1;  // y^2 - (y-1)^2
    while (e < 0) {
      --x;
      e += 2 * x + 1;           // (x+1)^2 - x^2
    }
    ext[y] = static_cast<int>(x);
  }
  return ext;
}

/// Row extents of the classic midpoint circle (P = 1 - r, eight octants).
std::vector<int> MidpointExtents(int r) {
  std::vector<int> ext(r + 1, -1);
  int x = r, y = 0, p = 1 - r;
  while (x >= y) {
    ext[y] = std::max(ext[y], x);
    ext[x] = std::max(ext[x], y);
    ++y;
    if (p <= 0) {
      p += 2 * y + 1;
    } else {
      --x;
      p += 2 * y - 2 * x + 1;
    }
  }
  return ext;
}

/// Rows -r..r, each filled between its mirrored extents.
std::vector<GridCell> MirrorRows(const std::vector<int>& ext) {
  std::vector<GridCell> offsets;
  const int r = static_cast<int>(ext.size()) - 1;
  for (int dy = -r; dy <= r; ++dy) {
    const int a = ext[std::abs(dy)];
    for (int dx = -a; dx <= a; ++dx) offsets.emplace_back(dx, dy);
  }
  return offsets;
}

}  // namespace

GridCell OccupancyGrid::CellOf(const Eigen::Vector2d& p_W) const {
  const Eigen::Vector2d g = ToGrid(p_W);
  return GridCell(static_cast<int>(std::floor(g.x())), static_cast<int>(std::floor(g.y())));
}

void Validate(const GridConfig& config) {
  GridConfig copy = config;  // the table binds to fields
  CheckSettings(Settings(copy));
  if (!(config.z_max_m > config.z_min_m)) {
    throw UsageError("--z-max", "must be above --z-min");
  }
  if (config.padding_cells < 0) throw UsageError("padding_cells", "must be >= 0");
}

OccupancyGrid BuildOccupancyGrid(const std::vector<Eigen::Vector3f>& points_W, const GridConfig& config) {
  Validate(config);
  OccupancyGrid grid;
  grid.resolution_m = config.resolution_m;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
  for (const auto& p : points_W) {
    if (!p.allFinite() || p.z() > config.z_max_m) continue;
    lo = lo.cwiseMin(p.head<2>().cast<double>());
    hi = hi.cwiseMax(p.head<2>().cast<double>());
  }
  if (!(lo.x() <= hi.x())) return grid;
  const double r = config.resolution_m;
  const Eigen::Vector2d lo_cell = (lo / r).array().floor(), hi_cell = (hi / r).array().floor();
  grid.origin_m = (lo_cell - Eigen::Vector2d::Constant(config.padding_cells)) * r;
  const Eigen::Vector2d cells = hi_cell - lo_cell + Eigen::Vector2d::Constant(1 + 2 * config.padding_cells);
  if (!(cells.x() * cells.y() <= kMaxGridCells)) {
    char text[240];
    std::snprintf(text, sizeof text,
                  "the map's %.1f x %.1f m extent at %g m per cell makes %.3g cells; at most %.0f M are allowed: "
                  "raise --resolution to at least %.3g m",
                  hi.x() - lo.x(), hi.y() - lo.y(), r, cells.x() * cells.y(), kMaxGridCells / 1e6,
                  r * std::sqrt(cells.x() * cells.y() / kMaxGridCells) * 1.01);
    throw UsageError("--resolution", text);
  }
  grid.width = static_cast<int>(cells.x());
  grid.height = static_cast<int>(cells.y());
  grid.cells.assign(static_cast<size_t>(grid.width) * grid.height, OccupancyGrid::kUnknown);
  for (const auto& p : points_W) {
    if (!p.allFinite() || p.z() > config.z_max_m) continue;
    const GridCell c = grid.CellOf(p.head<2>().cast<double>());
    if (!grid.Inside(c)) continue;
    int8_t& cell = grid.cells[static_cast<size_t>(c.y()) * grid.width + c.x()];
    if (p.z() >= config.z_min_m) {
      cell = OccupancyGrid::kOccupied;
    } else if (cell == OccupancyGrid::kUnknown) {
      cell = OccupancyGrid::kFree;
    }
  }
  return grid;
}

std::vector<GridCell> BeamCells(const Eigen::Vector2d& start, const Eigen::Vector2d& end) {
  GridCell cell(static_cast<int>(std::floor(start.x())), static_cast<int>(std::floor(start.y())));
  const GridCell last(static_cast<int>(std::floor(end.x())), static_cast<int>(std::floor(end.y())));
  std::vector<GridCell> cells{cell};
  if (!start.allFinite() || !end.allFinite()) return cells;
  const Eigen::Vector2d d = end - start;
  // t in [0, 1] along the segment: t_max = next boundary crossing per axis,
  // t_delta = t per cell on that axis.
  Eigen::Vector2i step;
  Eigen::Vector2d t_max, t_delta;
  for (int a = 0; a < 2; ++a) {
    if (d[a] > 0) {
      step[a] = 1;
      t_max[a] = (cell[a] + 1 - start[a]) / d[a];
      t_delta[a] = 1.0 / d[a];
    } else if (d[a] < 0) {
      step[a] = -1;
      t_max[a] = (cell[a] - start[a]) / d[a];
      t_delta[a] = -1.0 / d[a];
    } else {
      step[a] = 0;
      t_max[a] = t_delta[a] = INFINITY;
    }
  }
  const int max_steps = std::abs(last.x() - cell.x()) + std::abs(last.y() - cell.y());
  for (int i = 0; i < max_steps && cell != last; ++i) {
    const double tie = 1e-9 * std::max(1.0, std::min(t_max.x(), t_max.y()));
    if (std::abs(t_max.x() - t_max.y()) <= tie) {  // exactly through a corner
      cell += step;
      t_max += t_delta;
    } else if (t_max.x() < t_max.y()) {
      cell.x() += step.x();
      t_max.x() += t_delta.x();
    } else {
      cell.y() += step.y();
      t_max.y() += t_delta.y();
    }
    cells.push_back(cell);
  }
  return cells;
}

std::vector<GridCell> FixedStepCells(const Eigen::Vector2d& start, double heading_rad, int steps) {
  std::vector<GridCell> cells;
  const Eigen::Vector2d dir(std::cos(heading_rad), std::sin(heading_rad));
  for (int k = 0; k <= steps; ++k) {
    const Eigen::Vector2d p = start + k * dir;
    cells.emplace_back(static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y())));
  }
  return cells;
}

std::optional<GridCell> CastBeam2D(const OccupancyGrid& grid, const Eigen::Vector2d& start_W, double heading_rad,
                                   double max_range_m, std::vector<GridCell>* visited) {
  Eigen::Vector2d start = grid.ToGrid(start_W);
  Eigen::Vector2d end =
      start + (max_range_m / grid.resolution_m) * Eigen::Vector2d(std::cos(heading_rad), std::sin(heading_rad));
  // Clipped to the grid (Liang-Barsky): no cell outside it is occupied, and
  // the walk stays bounded by the grid's size whatever the range or start.
  const Eigen::Vector2d d = end - start, size(grid.width, grid.height);
  double t0 = 0.0, t1 = 1.0;
  for (int a = 0; a < 2; ++a) {
    if (d[a] == 0.0) {
      if (!(start[a] >= 0.0 && start[a] < size[a])) return std::nullopt;
      continue;
    }
    const double ta = -start[a] / d[a], tb = (size[a] - start[a]) / d[a];
    t0 = std::max(t0, std::min(ta, tb));
    t1 = std::min(t1, std::max(ta, tb));
  }
  if (!(t0 <= t1)) return std::nullopt;
  end = start + t1 * d;
  start = start + t0 * d;
  for (const GridCell& c : BeamCells(start, end)) {
    if (visited) visited->push_back(c);
    if (grid.Occupied(c)) return c;
  }
  return std::nullopt;
}

std::vector<GridCell> DiskOffsets(int r) {
  if (r < 0) return {};
  return MirrorRows(ExactExtents(r));
}

std::vector<GridCell> MidpointCircleOffsets(int r) {
  if (r < 0) return {};
  return MirrorRows(MidpointExtents(r));
}

std::vector<GridCell> OccupiedCellsWithin(const OccupancyGrid& grid, const GridCell& centre, int r) {
  std::vector<GridCell> cells;
  for (const GridCell& o : DiskOffsets(r)) {
    if (grid.Occupied(centre + o)) cells.push_back(centre + o);
  }
  return cells;
}

GridLabeling LabelGrid(const OccupancyGrid& grid, const std::vector<Post2D>& posts, const InfluenceConfig& config) {
  Validate(config);
  GridLabeling out;
  const size_t n = static_cast<size_t>(grid.width) * grid.height;
  out.labels.assign(n, -1);
  out.influence.assign(n, 0.0f);
  // A cell centre within D of a post lies within D / r + sqrt(2) / 2 cells of
  // the post's cell.
  const int r_cells = static_cast<int>(std::ceil(config.radius_m / grid.resolution_m + 0.7072));
  const std::vector<GridCell> offsets = DiskOffsets(r_cells);
  const double r2 = config.radius_m * config.radius_m;
  std::vector<std::pair<uint32_t, LabeledDistance>> entries;
  for (const Post2D& post : posts) {
    if (!post.position_W.allFinite()) continue;
    const GridCell c = grid.CellOf(post.position_W);
    for (const GridCell& o : offsets) {
      const GridCell q = c + o;
      if (!grid.Occupied(q)) continue;
      const double d2 = (grid.CenterOf(q) - post.position_W).squaredNorm();
      if (d2 > r2) continue;
      entries.push_back({static_cast<uint32_t>(q.y()) * grid.width + q.x(),
                         {post.label, static_cast<float>(d2), post.weight}});
    }
  }
  std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<LabeledDistance> nb;
  for (size_t b = 0; b < entries.size();) {
    size_t e = b;
    nb.clear();
    while (e < entries.size() && entries[e].first == entries[b].first) nb.push_back(entries[e++].second);
    const uint32_t cell = entries[b].first;
    StrongestLabel(nb.data(), static_cast<int>(nb.size()), config, &out.labels[cell], &out.influence[cell]);
    out.labeled += out.labels[cell] >= 0;
    b = e;
  }
  return out;
}

}  // namespace semap
