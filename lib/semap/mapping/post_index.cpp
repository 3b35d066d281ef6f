#include "semap/mapping/post_index.hpp"

#include <algorithm>
#include <cmath>

#include "semap/base/error.hpp"
#include "semap/base/parallel_for.hpp"

namespace semap {
namespace {

using Cell = PostIndex::Cell;

inline Cell CellAt(float x, float y, float z, float inv_cell) {
  return Cell(static_cast<int64_t>(std::floor(x * inv_cell)), static_cast<int64_t>(std::floor(y * inv_cell)),
              static_cast<int64_t>(std::floor(z * inv_cell)));
}

inline uint64_t HashKey(uint64_t key) { return key * 0x9E3779B97F4A7C15ull; }

/// Stable order of `keys` (ascending). LSD radix sort on 11-bit digits of
/// (key << 32 | index) when keys fit in 32 bits, else std::stable_sort.
std::vector<uint32_t> SortedOrder(const std::vector<uint64_t>& keys) {
  const size_t n = keys.size();
  std::vector<uint32_t> order(n);
  uint64_t max_key = 0;
  for (uint64_t k : keys) max_key = std::max(max_key, k);
  if (max_key >> 32) {
    for (size_t i = 0; i < n; ++i) order[i] = static_cast<uint32_t>(i);
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return keys[a] < keys[b]; });
    return order;
  }
  std::vector<uint64_t> a(n), b(n);
  for (size_t i = 0; i < n; ++i) a[i] = (keys[i] << 32) | i;
  constexpr int kBits = 11;
  constexpr uint64_t kMask = (1u << kBits) - 1;
  for (int shift = 32; shift < 64 && (max_key >> (shift - 32)) != 0; shift += kBits) {
    std::vector<size_t> count(kMask + 2, 0);
    for (uint64_t v : a) ++count[((v >> shift) & kMask) + 1];
    for (size_t d = 1; d < count.size(); ++d) count[d] += count[d - 1];
    for (uint64_t v : a) b[count[(v >> shift) & kMask]++] = v;
    a.swap(b);
  }
  for (size_t i = 0; i < n; ++i) order[i] = static_cast<uint32_t>(a[i] & 0xffffffffu);
  return order;
}

/// Linear key of `d` (a cell offset inside a box of `dims` cells).
inline uint64_t LinearKey(const Cell& d, const Cell& dims) {
  return static_cast<uint64_t>(d.x()) +
         static_cast<uint64_t>(dims.x()) * (static_cast<uint64_t>(d.y()) + static_cast<uint64_t>(dims.y()) * static_cast<uint64_t>(d.z()));
}

/// A box of at most 2n + 2^20 cells gets dense CSR offsets.
inline bool DenseFits(const Cell& dims, size_t n) {
  const double cells = static_cast<double>(dims.x()) * static_cast<double>(dims.y()) * static_cast<double>(dims.z());
  return cells <= 2.0 * static_cast<double>(n) + static_cast<double>(1u << 20);
}

}  // namespace

Cell PostIndex::CellOf(const Eigen::Vector3f& p) const { return CellAt(p.x(), p.y(), p.z(), inv_cell_); }

std::vector<uint32_t> PostIndex::SortByCell(const std::vector<Eigen::Vector3f>& points, int64_t reach, int threads,
                                            std::vector<Eigen::Vector3f>* sorted_W) const {
  std::vector<Eigen::Vector3f>& sorted_points = *sorted_W;
  const Cell lo = min_cell_ - Cell::Constant(reach);
  const Cell dims = dims_ + Cell::Constant(2 * reach);
  constexpr uint64_t kOutside = ~uint64_t{0};
  std::vector<uint64_t> keys(points.size());
  ParallelFor(threads, points.size(), [&](int, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const Eigen::Vector3f& p = points[i];
      keys[i] = kOutside;
      if (!p.allFinite()) continue;
      const Cell d = CellAt(p.x(), p.y(), p.z(), inv_cell_) - lo;
      if ((d.array() < 0).any() || (d.array() >= dims.array()).any()) continue;
      keys[i] = LinearKey(d, dims);
    }
  });
  size_t inside = 0;
  for (uint64_t k : keys) inside += k != kOutside;
  std::vector<uint32_t> order(inside);
  if (DenseFits(dims, inside)) {  // counting sort
    const size_t n_cells = static_cast<size_t>(dims.prod());
    std::vector<uint32_t> start(n_cells + 1, 0);
    for (uint64_t k : keys) {
      if (k != kOutside) ++start[k + 1];
    }
    for (size_t c = 1; c <= n_cells; ++c) start[c] += start[c - 1];
    for (size_t i = 0; i < keys.size(); ++i) {
      if (keys[i] != kOutside) order[start[keys[i]]++] = static_cast<uint32_t>(i);
    }
  } else {
    std::vector<uint64_t> inside_keys;
    std::vector<uint32_t> inside_index;
    for (size_t i = 0; i < keys.size(); ++i) {
      if (keys[i] == kOutside) continue;
      inside_keys.push_back(keys[i]);
      inside_index.push_back(static_cast<uint32_t>(i));
    }
    const std::vector<uint32_t> sorted = SortedOrder(inside_keys);
    for (size_t k = 0; k < sorted.size(); ++k) order[k] = inside_index[sorted[k]];
  }
  // Sorted copies: the labeling loop then reads points sequentially.
  sorted_points.resize(order.size());
  ParallelFor(threads, order.size(), [&](int, size_t b, size_t e) {
    for (size_t k = b; k < e; ++k) sorted_points[k] = points[order[k]];
  });
  return order;
}

std::vector<uint8_t> PostIndex::CellsNearPosts(int64_t reach) const {
  if (!dense_ || empty()) return {};
  const Cell dims = dims_ + Cell::Constant(2 * reach);
  std::vector<uint8_t> near(static_cast<size_t>(dims.prod()), 0);
  for (int64_t z = 0; z < dims_.z(); ++z)
    for (int64_t y = 0; y < dims_.y(); ++y)
      for (int64_t x = 0; x < dims_.x(); ++x) {
        const size_t cell = LinearKey(Cell(x, y, z), dims_);
        if (cell_start_[cell + 1] == cell_start_[cell]) continue;
        // In the grown box the cell is at (x, y, z) + reach: its
        // neighbourhood starts at (x, y, z).
        for (int64_t dz = 0; dz <= 2 * reach; ++dz)
          for (int64_t dy = 0; dy <= 2 * reach; ++dy) {
            uint8_t* row = &near[LinearKey(Cell(x, y + dy, z + dz), dims)];
            std::fill(row, row + 2 * reach + 1, uint8_t{1});
          }
      }
  return near;
}

bool PostIndex::NearPosts(const Eigen::Vector3f& x_W, int64_t reach, const std::vector<uint8_t>& near) const {
  if (empty() || !x_W.allFinite()) return false;
  const Cell dims = dims_ + Cell::Constant(2 * reach);
  const Cell d = CellAt(x_W.x(), x_W.y(), x_W.z(), inv_cell_) - (min_cell_ - Cell::Constant(reach));
  if ((d.array() < 0).any() || (d.array() >= dims.array()).any()) return false;
  return near.empty() || near[LinearKey(d, dims)] != 0;
}

void PostIndex::GatherNearCell(const Cell& c, int64_t reach, double radius_m, GatheredPosts* out) const {
  const float r2 = static_cast<float>(radius_m * radius_m);
  const float cell = static_cast<float>(cell_m_);
  const Eigen::Vector3f box_lo = c.cast<float>() * cell;
  const Eigen::Vector3f box_hi = box_lo + Eigen::Vector3f::Constant(cell);
  std::vector<uint32_t>& gathered = out->scratch;
  gathered.clear();
  for (int64_t dz = -reach; dz <= reach; ++dz)
    for (int64_t dy = -reach; dy <= reach; ++dy)
      for (int64_t dx = -reach; dx <= reach; ++dx) {
        uint32_t b, e;
        if (!FindRange(c.x() + dx, c.y() + dy, c.z() + dz, &b, &e)) continue;
        for (uint32_t j = b; j < e; ++j) {
          // Squared distance from the post to the cell's box.
          const Eigen::Vector3f q(x_[j], y_[j], z_[j]);
          const Eigen::Vector3f gap = (box_lo - q).cwiseMax(q - box_hi).cwiseMax(0.0f);
          if (gap.squaredNorm() <= r2) gathered.push_back(j);
        }
      }
  // Grouped by label once per cell, so each point's neighbours come out
  // grouped and need no sort.
  std::stable_sort(gathered.begin(), gathered.end(), [&](uint32_t a, uint32_t b) { return label_[a] < label_[b]; });
  const size_t m = gathered.size();
  out->x.resize(m);
  out->y.resize(m);
  out->z.resize(m);
  out->weight.resize(m);
  out->label.resize(m);
  for (size_t k = 0; k < m; ++k) {
    const uint32_t j = gathered[k];
    out->x[k] = x_[j];
    out->y[k] = y_[j];
    out->z[k] = z_[j];
    out->weight[k] = weight_[j];
    out->label[k] = label_[j];
  }
}

PostIndex::PostIndex(const InfluencePosts& posts, double cell_m, int threads) : cell_m_(cell_m) {
  threads = std::max(1, threads);
  if (!(cell_m > 0.0) || !std::isfinite(cell_m)) throw UsageError("--radius", "must be > 0");
  inv_cell_ = static_cast<float>(1.0 / cell_m);
  const size_t n_in = posts.positions_W.size();
  if (posts.labels.size() != n_in || (!posts.weights.empty() && posts.weights.size() != n_in)) {
    throw UsageError("posts", "positions, labels and weights differ in size");
  }
  if (n_in >= UINT32_MAX) throw UsageError("posts", "more than 2^32 - 1 posts");
  // 1. Bounding box of the cells (two threads).
  std::vector<Cell> lo_t(threads, Cell::Constant(INT64_MAX)), hi_t(threads, Cell::Constant(INT64_MIN));
  std::vector<size_t> valid_t(threads, 0);
  ParallelFor(threads, n_in, [&](int t, size_t b, size_t e) {
    Cell lo = lo_t[t], hi = hi_t[t];
    size_t valid = 0;
    for (size_t i = b; i < e; ++i) {
      const Eigen::Vector3f& p = posts.positions_W[i];
      if (!p.allFinite()) continue;
      const Cell c = CellAt(p.x(), p.y(), p.z(), inv_cell_);
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
      ++valid;
    }
    lo_t[t] = lo;
    hi_t[t] = hi;
    valid_t[t] = valid;
  });
  Cell lo = Cell::Constant(INT64_MAX), hi = Cell::Constant(INT64_MIN);
  size_t n = 0;
  for (int t = 0; t < threads; ++t) {
    lo = lo.cwiseMin(lo_t[t]);
    hi = hi.cwiseMax(hi_t[t]);
    n += valid_t[t];
  }
  if (n == 0) return;
  min_cell_ = lo;
  dims_ = hi - lo + Cell::Ones();
  dense_ = DenseFits(dims_, n);
  constexpr uint64_t kInvalid = ~uint64_t{0};
  std::vector<uint64_t> keys(n_in);
  ParallelFor(threads, n_in, [&](int, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const Eigen::Vector3f& p = posts.positions_W[i];
      keys[i] = p.allFinite() ? LinearKey(CellAt(p.x(), p.y(), p.z(), inv_cell_) - lo, dims_) : kInvalid;
    }
  });
  x_.resize(n);
  y_.resize(n);
  z_.resize(n);
  weight_.resize(n);
  label_.resize(n);
  original_.resize(n);
  const auto put = [&](size_t k, uint32_t src) {
    const Eigen::Vector3f& p = posts.positions_W[src];
    x_[k] = p.x();
    y_[k] = p.y();
    z_[k] = p.z();
    weight_[k] = posts.weights.empty() ? 1.0f : posts.weights[src];
    label_[k] = posts.labels[src];
    original_[k] = src;
  };
  if (dense_) {
    // 2. Counting sort: per-thread histograms, prefix sums, stable scatter.
    const size_t n_cells = static_cast<size_t>(dims_.prod());
    std::vector<std::vector<uint32_t>> count(threads);
    ParallelFor(threads, n_in, [&](int t, size_t b, size_t e) {
      count[t].assign(n_cells, 0);
      for (size_t i = b; i < e; ++i) {
        if (keys[i] != kInvalid) ++count[t][keys[i]];
      }
    });
    cell_start_.assign(n_cells + 1, 0);
    uint32_t sum = 0;
    for (size_t c = 0; c < n_cells; ++c) {
      cell_start_[c] = sum;
      uint32_t in_cell = 0;
      for (int t = 0; t < threads; ++t) {
        if (count[t].empty()) continue;
        const uint32_t k = count[t][c];
        count[t][c] = sum + in_cell;  // becomes the thread's write offset
        in_cell += k;
      }
      non_empty_cells_ += in_cell > 0;
      sum += in_cell;
    }
    cell_start_[n_cells] = sum;
    ParallelFor(threads, n_in, [&](int t, size_t b, size_t e) {
      uint32_t* offset = count[t].data();
      for (size_t i = b; i < e; ++i) {
        if (keys[i] != kInvalid) put(offset[keys[i]]++, static_cast<uint32_t>(i));
      }
    });
    return;
  }
  // 2'. Sparse: radix sort of the keys, CSR over non-empty cells, hash table.
  std::vector<uint64_t> valid_keys;
  std::vector<uint32_t> valid;
  valid_keys.reserve(n);
  valid.reserve(n);
  for (size_t i = 0; i < n_in; ++i) {
    if (keys[i] == kInvalid) continue;
    valid_keys.push_back(keys[i]);
    valid.push_back(static_cast<uint32_t>(i));
  }
  keys.clear();
  keys.shrink_to_fit();
  const std::vector<uint32_t> order = SortedOrder(valid_keys);
  std::vector<uint64_t> cell_key;
  for (size_t k = 0; k < n; ++k) {
    put(k, valid[order[k]]);
    const uint64_t key = valid_keys[order[k]];
    if (cell_key.empty() || cell_key.back() != key) {
      cell_key.push_back(key);
      cell_start_.push_back(static_cast<uint32_t>(k));
    }
  }
  cell_start_.push_back(static_cast<uint32_t>(n));
  non_empty_cells_ = cell_key.size();
  size_t capacity = 16;
  while (capacity < 2 * cell_key.size()) capacity *= 2;
  table_key_.assign(capacity, 0);
  table_cell_.assign(capacity, 0);
  for (size_t c = 0; c < cell_key.size(); ++c) {
    size_t slot = HashKey(cell_key[c]) & (capacity - 1);
    while (table_key_[slot] != 0) slot = (slot + 1) & (capacity - 1);
    table_key_[slot] = cell_key[c] + 1;
    table_cell_[slot] = static_cast<uint32_t>(c);
  }
}

bool PostIndex::FindRange(int64_t cx, int64_t cy, int64_t cz, uint32_t* begin, uint32_t* end) const {
  const Cell d(cx - min_cell_.x(), cy - min_cell_.y(), cz - min_cell_.z());
  if (label_.empty() || (d.array() < 0).any() || (d.array() >= dims_.array()).any()) return false;
  const uint64_t key = LinearKey(d, dims_);
  size_t cell;
  if (dense_) {
    cell = key;
  } else {
    const size_t mask = table_key_.size() - 1;
    size_t slot = HashKey(key) & mask;
    while (table_key_[slot] != key + 1) {
      if (table_key_[slot] == 0) return false;
      slot = (slot + 1) & mask;
    }
    cell = table_cell_[slot];
  }
  *begin = cell_start_[cell];
  *end = cell_start_[cell + 1];
  return *end > *begin;
}

size_t PostIndex::MemoryBytes() const {
  return sizeof(*this) + cell_start_.capacity() * 4 + table_key_.capacity() * 8 + table_cell_.capacity() * 4 +
         (x_.capacity() + y_.capacity() + z_.capacity() + weight_.capacity()) * 4 + label_.capacity() * 4 +
         original_.capacity() * 4;
}

std::vector<uint32_t> PostIndex::RadiusSearch(const Eigen::Vector3f& x_W, double radius_m) const {
  std::vector<uint32_t> result;
  if (empty() || !x_W.allFinite()) return result;
  const float r2 = static_cast<float>(radius_m * radius_m);
  const int64_t reach = static_cast<int64_t>(std::ceil(radius_m / cell_m_ - 1e-9));
  const Cell c = CellAt(x_W.x(), x_W.y(), x_W.z(), inv_cell_);
  for (int64_t dz = -reach; dz <= reach; ++dz)
    for (int64_t dy = -reach; dy <= reach; ++dy)
      for (int64_t dx = -reach; dx <= reach; ++dx) {
        uint32_t b, e;
        if (!FindRange(c.x() + dx, c.y() + dy, c.z() + dz, &b, &e)) continue;
        for (uint32_t j = b; j < e; ++j) {
          const float ex = x_[j] - x_W.x(), ey = y_[j] - x_W.y(), ez = z_[j] - x_W.z();
          if (ex * ex + ey * ey + ez * ez <= r2) result.push_back(original_[j]);
        }
      }
  return result;
}

}  // namespace semap
