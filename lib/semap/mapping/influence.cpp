#include "semap/mapping/influence.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include "semap/base/error.hpp"

namespace semap {
namespace {

using Cell = Eigen::Matrix<int64_t, 3, 1>;

using Neighbour = LabeledDistance;

inline Cell CellOf(float x, float y, float z, float inv_cell) {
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

/// Sec. IV-C: influence of the neighbours (sorted by label) of one point;
/// returns the best label (ties: smaller label) and its influence.
void Evaluate(Neighbour* nb, int n, const InfluenceConfig& config, int32_t* label, float* influence,
              bool sorted = false) {
  // Insertion sort by label (stable; n is small).
  for (int i = 1; i < n && !sorted; ++i) {
    const Neighbour v = nb[i];
    int j = i - 1;
    while (j >= 0 && nb[j].label > v.label) {
      nb[j + 1] = nb[j];
      --j;
    }
    nb[j + 1] = v;
  }
  const double radius = config.radius_m;
  double best = -1.0;
  int32_t best_label = -1;
  for (int begin = 0; begin < n;) {
    int end = begin + 1;
    while (end < n && nb[end].label == nb[begin].label) ++end;
    const int count = end - begin;
    double sum = 0.0;
    double value;
    if (config.kind == InfluenceKind::kLinear) {
      for (int i = begin; i < end; ++i) {
        const double w = config.score_weight ? nb[i].weight : 1.0;
        sum += w * (radius - std::sqrt(static_cast<double>(nb[i].dist2_m2)));
      }
      const double base = std::max(0.0, sum / (count * radius));
      value = count == 1 ? base : std::pow(base, 1.0 / count);
    } else {
      const double k = config.epsilon_per_m2 / std::sqrt(static_cast<double>(count));
      for (int i = begin; i < end; ++i) {
        const double w = config.score_weight ? nb[i].weight : 1.0;
        sum += w * std::exp(-k * nb[i].dist2_m2);
      }
      value = sum / count;
    }
    if (value > best) {
      best = value;
      best_label = nb[begin].label;
    }
    begin = end;
  }
  if (best_label >= 0 && best >= config.min_influence) {
    *label = best_label;
  } else {
    *label = -1;
  }
  *influence = best_label >= 0 ? static_cast<float>(best) : 0.0f;
}

}  // namespace


namespace {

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

/// Runs f(thread, begin, end) over [0, n) split into `threads` parts.
template <typename F>
void ParallelFor(int threads, size_t n, F f) {
  threads = std::max(1, std::min<int>(threads, static_cast<int>(n / 4096) + 1));
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) workers.emplace_back([&, t] { f(t, n * t / threads, n * (t + 1) / threads); });
  f(0, 0, n / threads);
  for (auto& w : workers) w.join();
}

}  // namespace

struct PostIndexAccess {
  // Order of the points sorted by cell (stable) in the index's box grown by
  // `reach` cells; points outside it (no post within reach) are left out.
  static std::vector<uint32_t> SortPoints(const PostIndex& idx, const std::vector<Eigen::Vector3f>& points,
                                          int64_t reach, int threads, std::vector<Eigen::Vector3f>& sorted_points) {
    const Cell lo = idx.min_cell_ - Cell::Constant(reach);
    const Cell dims = idx.dims_ + Cell::Constant(2 * reach);
    constexpr uint64_t kOutside = ~uint64_t{0};
    std::vector<uint64_t> keys(points.size());
    ParallelFor(threads, points.size(), [&](int, size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) {
        const Eigen::Vector3f& p = points[i];
        keys[i] = kOutside;
        if (!p.allFinite()) continue;
        const Cell d = CellOf(p.x(), p.y(), p.z(), idx.inv_cell_) - lo;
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

  // Labels points order[begin, end) (sorted by cell) against the index. For
  // each run of points in one cell, the posts within radius of that cell's box
  // are copied into contiguous buffers once; each point then scans them.
  static void LabelRange(const PostIndex& idx, const std::vector<Eigen::Vector3f>& sorted_points,
                         const std::vector<uint32_t>& order, size_t begin, size_t end, int64_t reach,
                         const InfluenceConfig& config, Labeling& out) {
    const float r2 = static_cast<float>(config.radius_m * config.radius_m);
    const float cell = static_cast<float>(idx.cell_m_);
    std::vector<Neighbour> nb;
    std::vector<float> bx, by, bz, bw, d2;
    std::vector<int32_t> bl;
    std::vector<uint32_t> gathered;
    Cell run_cell(INT64_MIN, 0, 0);
    for (size_t o = begin; o < end; ++o) {
      const Eigen::Vector3f& p = sorted_points[o];
      const Cell c = CellOf(p.x(), p.y(), p.z(), idx.inv_cell_);
      if (c != run_cell) {
        run_cell = c;
        gathered.clear();
        const Eigen::Vector3f box_lo = c.cast<float>() * cell;
        const Eigen::Vector3f box_hi = box_lo + Eigen::Vector3f::Constant(cell);
        for (int64_t dz = -reach; dz <= reach; ++dz)
          for (int64_t dy = -reach; dy <= reach; ++dy)
            for (int64_t dx = -reach; dx <= reach; ++dx) {
              uint32_t b, e;
              if (!idx.FindRange(c.x() + dx, c.y() + dy, c.z() + dz, &b, &e)) continue;
              for (uint32_t j = b; j < e; ++j) {
                // Squared distance from the post to the run cell's box.
                const Eigen::Vector3f q(idx.x_[j], idx.y_[j], idx.z_[j]);
                const Eigen::Vector3f gap = (box_lo - q).cwiseMax(q - box_hi).cwiseMax(0.0f);
                if (gap.squaredNorm() <= r2) gathered.push_back(j);
              }
            }
        // Grouped by label once per run, so each point's neighbours come out
        // grouped and Evaluate needs no sort.
        std::stable_sort(gathered.begin(), gathered.end(),
                         [&](uint32_t a, uint32_t b) { return idx.label_[a] < idx.label_[b]; });
        const size_t m = gathered.size();
        bx.resize(m);
        by.resize(m);
        bz.resize(m);
        bw.resize(m);
        bl.resize(m);
        for (size_t k = 0; k < m; ++k) {
          const uint32_t j = gathered[k];
          bx[k] = idx.x_[j];
          by[k] = idx.y_[j];
          bz[k] = idx.z_[j];
          bw[k] = idx.weight_[j];
          bl[k] = idx.label_[j];
        }
        d2.resize(bx.size());
        nb.resize(bx.size());
      }
      const size_t m = bx.size();
      const float px = p.x(), py = p.y(), pz = p.z();
      const float* __restrict xs = bx.data();
      const float* __restrict ys = by.data();
      const float* __restrict zs = bz.data();
      float* __restrict ds = d2.data();
      for (size_t j = 0; j < m; ++j) {  // vectorized
        const float ex = xs[j] - px, ey = ys[j] - py, ez = zs[j] - pz;
        ds[j] = ex * ex + ey * ey + ez * ez;
      }
      int found = 0;
      for (size_t j = 0; j < m; ++j) {  // branch-free compaction
        nb[found] = {bl[j], ds[j], bw[j]};
        found += ds[j] <= r2;
      }
      const uint32_t i = order[o];
      Evaluate(nb.data(), found, config, &out.labels[i], &out.influence[i], /*sorted=*/true);
    }
  }
};

void StrongestLabel(LabeledDistance* neighbours, int n, const InfluenceConfig& config, int32_t* label,
                    float* influence) {
  Evaluate(neighbours, n, config, label, influence);
}

InfluenceKind ParseInfluenceKind(const std::string& name) {
  if (name == "linear") return InfluenceKind::kLinear;
  if (name == "gaussian") return InfluenceKind::kGaussian;
  throw UsageError("--influence", "expected 'linear' or 'gaussian', got '" + name + "'");
}

const char* ToString(InfluenceKind kind) { return kind == InfluenceKind::kLinear ? "linear" : "gaussian"; }

void Validate(const InfluenceConfig& config) {
  if (!(config.radius_m > 0.0) || !std::isfinite(config.radius_m)) throw UsageError("--radius", "must be > 0");
  if (!(config.epsilon_per_m2 > 0.0) || !std::isfinite(config.epsilon_per_m2)) {
    throw UsageError("--epsilon", "must be > 0");
  }
  if (!std::isfinite(config.min_influence) || config.min_influence < 0.0) {
    throw UsageError("--min-influence", "must be >= 0");
  }
  if (config.threads < 1) throw UsageError("threads", "must be >= 1");
}

double LinearInfluence(const float* dist_m, const float* weight, int n, double radius_m) {
  if (n <= 0) return 0.0;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) sum += (weight ? weight[i] : 1.0) * (radius_m - dist_m[i]);
  return std::pow(std::max(0.0, sum / (n * radius_m)), 1.0 / n);
}

double GaussianInfluence(const float* dist2_m2, const float* weight, int n, double epsilon_per_m2) {
  if (n <= 0) return 0.0;
  const double k = epsilon_per_m2 / std::sqrt(static_cast<double>(n));
  double sum = 0.0;
  for (int i = 0; i < n; ++i) sum += (weight ? weight[i] : 1.0) * std::exp(-k * dist2_m2[i]);
  return sum / n;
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
      const Cell c = CellOf(p.x(), p.y(), p.z(), inv_cell_);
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
      keys[i] = p.allFinite() ? LinearKey(CellOf(p.x(), p.y(), p.z(), inv_cell_) - lo, dims_) : kInvalid;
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
  const Cell c = CellOf(x_W.x(), x_W.y(), x_W.z(), inv_cell_);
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

Labeling LabelPoints(const std::vector<Eigen::Vector3f>& points_W, const PostIndex& index,
                     const InfluenceConfig& config) {
  Validate(config);
  const size_t n = points_W.size();
  Labeling out;
  out.labels.assign(n, -1);
  out.influence.assign(n, 0.0f);
  if (n == 0 || index.empty()) return out;
  // Sort the points by cell so that neighbouring cells are gathered once per
  // run of points in the same cell.
  const int64_t reach = static_cast<int64_t>(std::ceil(config.radius_m / index.cell_m() - 1e-9));
  std::vector<Eigen::Vector3f> sorted;
  const std::vector<uint32_t> order = PostIndexAccess::SortPoints(index, points_W, reach, config.threads, sorted);
  // Split at run boundaries into one chunk per thread.
  const int threads = std::max(1, std::min<int>(config.threads, static_cast<int>(order.size() / 4096) + 1));
  const float inv_cell = static_cast<float>(1.0 / index.cell_m());
  const auto cell_of = [&](size_t k) {
    const Eigen::Vector3f& p = sorted[k];
    return CellOf(p.x(), p.y(), p.z(), inv_cell);
  };
  std::vector<size_t> bounds{0};
  for (int t = 1; t < threads; ++t) {
    size_t b = std::max(bounds.back(), order.size() * t / threads);
    while (b > 0 && b < order.size() && cell_of(b) == cell_of(b - 1)) ++b;
    bounds.push_back(b);
  }
  bounds.push_back(order.size());
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) {
    workers.emplace_back([&, t] {
      PostIndexAccess::LabelRange(index, sorted, order, bounds[t], bounds[t + 1], reach, config, out);
    });
  }
  PostIndexAccess::LabelRange(index, sorted, order, bounds[0], bounds[1], reach, config, out);
  for (auto& w : workers) w.join();
  for (int32_t l : out.labels) out.labeled += l >= 0;
  return out;
}

Labeling LabelPointsBruteForce(const std::vector<Eigen::Vector3f>& points_W, const InfluencePosts& posts,
                               const InfluenceConfig& config) {
  Validate(config);
  const size_t n = points_W.size();
  Labeling out;
  out.labels.assign(n, -1);
  out.influence.assign(n, 0.0f);
  const double r2 = config.radius_m * config.radius_m;
  std::vector<Neighbour> nb;
  for (size_t i = 0; i < n; ++i) {
    nb.clear();
    for (size_t j = 0; j < posts.positions_W.size(); ++j) {
      const Eigen::Vector3f& q = posts.positions_W[j];
      if (!q.allFinite()) continue;
      const float d2 = (q - points_W[i]).squaredNorm();
      if (d2 <= r2) nb.push_back({posts.labels[j], d2, posts.weights.empty() ? 1.0f : posts.weights[j]});
    }
    Evaluate(nb.data(), static_cast<int>(nb.size()), config, &out.labels[i], &out.influence[i]);
    out.labeled += out.labels[i] >= 0;
  }
  return out;
}

}  // namespace semap
