// The cell list over posts that labeling searches (the default index; the
// kd-tree of post_kdtree.hpp is the alternative). Cubic cells of edge cell_m
// (normally D) in frame W, posts sorted by cell into CSR arrays. Distances in
// metres; radius searches compare squared distances against radius^2.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace semap {

/// Posts as structure-of-arrays; weights empty = all 1. Labels >= 0.
struct InfluencePosts {
  std::vector<Eigen::Vector3f> positions_W;  ///< [m]
  std::vector<int32_t> labels;
  std::vector<float> weights;                ///< used when score_weight is set
};

/// Posts near one cell, grouped by ascending label (within a label in the
/// index's cell order), as structure-of-arrays.
struct GatheredPosts {
  std::vector<float> x, y, z, weight;
  std::vector<int32_t> label;
  std::vector<uint32_t> scratch;  ///< reused between calls
};

/// A static cell list: when the posts' bounding box holds at most 2N + 2^20
/// cells the CSR offsets are dense over the box (a counting sort, O(N), two
/// threads; a cell lookup is one array access); otherwise only non-empty
/// cells are kept (LSD radix sort) with an open-addressing table from cell to
/// range. A query of radius r visits the cells within ceil(r / cell_m) cells
/// of the point's cell. Non-finite positions are dropped.
class PostIndex {
 public:
  using Cell = Eigen::Matrix<int64_t, 3, 1>;

  PostIndex() = default;
  /// Throws UsageError("--radius") unless cell_m > 0.
  PostIndex(const InfluencePosts& posts, double cell_m, int threads = 2);

  size_t size() const { return label_.size(); }
  bool empty() const { return label_.empty(); }
  double cell_m() const { return cell_m_; }
  /// Non-empty cells.
  size_t cells() const { return non_empty_cells_; }
  bool dense() const { return dense_; }
  /// Bytes held by the index.
  size_t MemoryBytes() const;

  /// Indices (into the build input) of posts with ||x - p||^2 <= radius_m^2.
  /// Order unspecified. For tests and tools.
  std::vector<uint32_t> RadiusSearch(const Eigen::Vector3f& x_W, double radius_m) const;

  /// The cell of a point (floor(x / cell_m) per axis).
  Cell CellOf(const Eigen::Vector3f& x_W) const;
  /// Order of `points_W` sorted by cell (stable) within the index's box grown
  /// by `reach` cells; points outside it (no post within reach cells) and
  /// non-finite points are left out. `sorted_W` receives the points in order.
  std::vector<uint32_t> SortByCell(const std::vector<Eigen::Vector3f>& points_W, int64_t reach, int threads,
                                   std::vector<Eigen::Vector3f>* sorted_W) const;
  /// Whether a post may lie within `reach` cells of each cell: one byte per
  /// cell of the index's box grown by `reach` (the cells within reach of a
  /// non-empty cell), for NearPosts. Empty for a sparse index, whose box may
  /// be too large to hold it.
  std::vector<uint8_t> CellsNearPosts(int64_t reach) const;
  /// False when no post lies within `reach` cells of x_W's cell, as
  /// `near` (CellsNearPosts(reach), or empty: the grown box alone) tells.
  bool NearPosts(const Eigen::Vector3f& x_W, int64_t reach, const std::vector<uint8_t>& near) const;
  /// Posts within radius_m of the box of `cell` (searched within `reach`
  /// cells of it), grouped by label into `out`.
  void GatherNearCell(const Cell& cell, int64_t reach, double radius_m, GatheredPosts* out) const;

 private:
  /// Posts of cell (cx, cy, cz) are [*begin, *end); false when empty/absent.
  bool FindRange(int64_t cx, int64_t cy, int64_t cz, uint32_t* begin, uint32_t* end) const;

  double cell_m_ = 1.0;
  float inv_cell_ = 1.0f;
  bool dense_ = true;
  size_t non_empty_cells_ = 0;
  Cell min_cell_ = Cell::Zero();
  Cell dims_ = Cell::Zero();          ///< cells per axis of the posts' box
  std::vector<uint32_t> cell_start_;  ///< CSR offsets: per box cell (dense) or per non-empty cell
  std::vector<uint64_t> table_key_;   ///< sparse only: hash table of linear key + 1 (0 = empty)
  std::vector<uint32_t> table_cell_;  ///< sparse only: slot -> non-empty cell
  // Posts in cell order.
  std::vector<float> x_, y_, z_, weight_;
  std::vector<int32_t> label_;
  std::vector<uint32_t> original_;    ///< index in the build input
};

}  // namespace semap
