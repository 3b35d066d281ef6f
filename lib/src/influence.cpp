#include "semap/influence.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include "semap/error.hpp"

namespace semap {
namespace {

using Cell = Eigen::Matrix<int64_t, 3, 1>;

struct Neighbour {
  int32_t label;
  float dist2_m2;  ///< squared distance [m^2]
  float weight;
};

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
void Evaluate(Neighbour* nb, int n, const InfluenceConfig& config, int32_t* label, float* influence) {
  // Insertion sort by label (stable; n is small).
  for (int i = 1; i < n; ++i) {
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

struct PostIndexAccess {
  // Keys of the points in the index's box grown by one cell; `inside` lists
  // the points that have one.
  static void QueryKeys(const PostIndex& idx, const std::vector<Eigen::Vector3f>& points,
                        std::vector<uint64_t>& keys, std::vector<uint32_t>& inside) {
    const Cell lo = idx.min_cell_ - Cell::Ones();
    const Cell dims = idx.dims_ + Cell::Constant(2);
    keys.clear();
    inside.clear();
    keys.reserve(points.size());
    inside.reserve(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3f& p = points[i];
      if (!p.allFinite()) continue;
      const Cell d = CellOf(p.x(), p.y(), p.z(), idx.inv_cell_) - lo;
      if ((d.array() < 0).any() || (d.array() >= dims.array()).any()) continue;
      keys.push_back(static_cast<uint64_t>(d.x()) +
                     static_cast<uint64_t>(dims.x()) *
                         (static_cast<uint64_t>(d.y()) + static_cast<uint64_t>(dims.y()) * static_cast<uint64_t>(d.z())));
      inside.push_back(static_cast<uint32_t>(i));
    }
  }

  // Labels points order[begin, end) (sorted by cell) against the index.
  static void LabelRange(const PostIndex& idx, const std::vector<Eigen::Vector3f>& points,
                         const std::vector<uint32_t>& order, size_t begin, size_t end,
                         const InfluenceConfig& config, Labeling& out) {
    const float r2 = static_cast<float>(config.radius_m * config.radius_m);
    std::vector<Neighbour> nb;
    std::vector<std::pair<uint32_t, uint32_t>> ranges;
    Cell run_cell(INT64_MIN, 0, 0);
    for (size_t o = begin; o < end; ++o) {
      const uint32_t i = order[o];
      const Eigen::Vector3f& p = points[i];
      const Cell c = CellOf(p.x(), p.y(), p.z(), idx.inv_cell_);
      if (c != run_cell) {
        run_cell = c;
        ranges.clear();
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int64_t cell = idx.FindCell(c.x() + dx, c.y() + dy, c.z() + dz);
              if (cell >= 0) ranges.emplace_back(idx.cell_start_[cell], idx.cell_start_[cell + 1]);
            }
      }
      nb.clear();
      for (const auto& [b, e] : ranges) {
        for (uint32_t j = b; j < e; ++j) {
          const float dx = idx.x_[j] - p.x(), dy = idx.y_[j] - p.y(), dz = idx.z_[j] - p.z();
          const float d2 = dx * dx + dy * dy + dz * dz;
          if (d2 <= r2) nb.push_back({idx.label_[j], d2, idx.weight_[j]});
        }
      }
      Evaluate(nb.data(), static_cast<int>(nb.size()), config, &out.labels[i], &out.influence[i]);
    }
  }
};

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

PostIndex::PostIndex(const InfluencePosts& posts, double cell_m) : cell_m_(cell_m) {
  if (!(cell_m > 0.0) || !std::isfinite(cell_m)) throw UsageError("--radius", "must be > 0");
  inv_cell_ = static_cast<float>(1.0 / cell_m);
  const size_t n_in = posts.positions_W.size();
  if (posts.labels.size() != n_in || (!posts.weights.empty() && posts.weights.size() != n_in)) {
    throw UsageError("posts", "positions, labels and weights differ in size");
  }
  std::vector<uint32_t> valid;
  valid.reserve(n_in);
  std::vector<Cell> cells;
  cells.reserve(n_in);
  Cell lo = Cell::Constant(INT64_MAX), hi = Cell::Constant(INT64_MIN);
  for (size_t i = 0; i < n_in; ++i) {
    const Eigen::Vector3f& p = posts.positions_W[i];
    if (!p.allFinite()) continue;
    const Cell c = CellOf(p.x(), p.y(), p.z(), inv_cell_);
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
    valid.push_back(static_cast<uint32_t>(i));
    cells.push_back(c);
  }
  const size_t n = valid.size();
  if (n == 0) return;
  min_cell_ = lo;
  dims_ = hi - lo + Cell::Ones();
  std::vector<uint64_t> keys(n);
  for (size_t k = 0; k < n; ++k) {
    const Cell d = cells[k] - lo;
    keys[k] = static_cast<uint64_t>(d.x()) +
              static_cast<uint64_t>(dims_.x()) * (static_cast<uint64_t>(d.y()) + static_cast<uint64_t>(dims_.y()) * static_cast<uint64_t>(d.z()));
  }
  cells.clear();
  cells.shrink_to_fit();
  const std::vector<uint32_t> order = SortedOrder(keys);
  x_.resize(n);
  y_.resize(n);
  z_.resize(n);
  weight_.resize(n);
  label_.resize(n);
  original_.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const uint32_t src = valid[order[k]];
    const Eigen::Vector3f& p = posts.positions_W[src];
    x_[k] = p.x();
    y_[k] = p.y();
    z_[k] = p.z();
    weight_[k] = posts.weights.empty() ? 1.0f : posts.weights[src];
    label_[k] = posts.labels[src];
    original_[k] = src;
    const uint64_t key = keys[order[k]];
    if (cell_key_.empty() || cell_key_.back() != key) {
      cell_key_.push_back(key);
      cell_start_.push_back(static_cast<uint32_t>(k));
    }
  }
  cell_start_.push_back(static_cast<uint32_t>(n));
  size_t capacity = 16;
  while (capacity < 2 * cell_key_.size()) capacity *= 2;
  table_key_.assign(capacity, 0);
  table_cell_.assign(capacity, 0);
  for (size_t c = 0; c < cell_key_.size(); ++c) {
    size_t slot = HashKey(cell_key_[c]) & (capacity - 1);
    while (table_key_[slot] != 0) slot = (slot + 1) & (capacity - 1);
    table_key_[slot] = cell_key_[c] + 1;
    table_cell_[slot] = static_cast<uint32_t>(c);
  }
}

int64_t PostIndex::FindCell(int64_t cx, int64_t cy, int64_t cz) const {
  const int64_t dx = cx - min_cell_.x(), dy = cy - min_cell_.y(), dz = cz - min_cell_.z();
  if (dx < 0 || dy < 0 || dz < 0 || dx >= dims_.x() || dy >= dims_.y() || dz >= dims_.z()) return -1;
  if (table_key_.empty()) return -1;
  const uint64_t key = static_cast<uint64_t>(dx) +
                       static_cast<uint64_t>(dims_.x()) * (static_cast<uint64_t>(dy) + static_cast<uint64_t>(dims_.y()) * static_cast<uint64_t>(dz));
  const size_t mask = table_key_.size() - 1;
  for (size_t slot = HashKey(key) & mask;; slot = (slot + 1) & mask) {
    if (table_key_[slot] == key + 1) return table_cell_[slot];
    if (table_key_[slot] == 0) return -1;
  }
}

size_t PostIndex::MemoryBytes() const {
  return sizeof(*this) + cell_key_.capacity() * 8 + cell_start_.capacity() * 4 + table_key_.capacity() * 8 +
         table_cell_.capacity() * 4 + (x_.capacity() + y_.capacity() + z_.capacity() + weight_.capacity()) * 4 +
         label_.capacity() * 4 + original_.capacity() * 4;
}

std::vector<uint32_t> PostIndex::RadiusSearch(const Eigen::Vector3f& x_W, double radius_m) const {
  std::vector<uint32_t> result;
  if (empty() || !x_W.allFinite()) return result;
  const float r2 = static_cast<float>(radius_m * radius_m);
  const Cell c = CellOf(x_W.x(), x_W.y(), x_W.z(), inv_cell_);
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int64_t cell = FindCell(c.x() + dx, c.y() + dy, c.z() + dz);
        if (cell < 0) continue;
        for (uint32_t j = cell_start_[cell]; j < cell_start_[cell + 1]; ++j) {
          const float ex = x_[j] - x_W.x(), ey = y_[j] - x_W.y(), ez = z_[j] - x_W.z();
          if (ex * ex + ey * ey + ez * ez <= r2) result.push_back(original_[j]);
        }
      }
  return result;
}

Labeling LabelPoints(const std::vector<Eigen::Vector3f>& points_W, const PostIndex& index,
                     const InfluenceConfig& config) {
  Validate(config);
  if (config.radius_m > index.cell_m() * (1.0 + 1e-9)) {
    throw UsageError("--radius", "exceeds the cell size of the post index");
  }
  const size_t n = points_W.size();
  Labeling out;
  out.labels.assign(n, -1);
  out.influence.assign(n, 0.0f);
  if (n == 0 || index.empty()) return out;
  // Sort the points by cell so that neighbouring cells are looked up once per
  // run of points in the same cell. Points whose 27 cells all lie outside the
  // index's box stay unlabeled.
  std::vector<uint64_t> keys;
  std::vector<uint32_t> inside;
  PostIndexAccess::QueryKeys(index, points_W, keys, inside);
  const std::vector<uint32_t> sorted = SortedOrder(keys);
  std::vector<uint32_t> order(sorted.size());
  for (size_t k = 0; k < sorted.size(); ++k) order[k] = inside[sorted[k]];
  // Split at run boundaries into one chunk per thread.
  const int threads = std::max(1, std::min<int>(config.threads, static_cast<int>(order.size() / 1024) + 1));
  std::vector<size_t> bounds{0};
  for (int t = 1; t < threads; ++t) {
    size_t b = std::max(bounds.back(), order.size() * t / threads);
    while (b > 0 && b < order.size() && keys[sorted[b]] == keys[sorted[b - 1]]) ++b;
    bounds.push_back(b);
  }
  bounds.push_back(order.size());
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) {
    workers.emplace_back([&, t] {
      PostIndexAccess::LabelRange(index, points_W, order, bounds[t], bounds[t + 1], config, out);
    });
  }
  PostIndexAccess::LabelRange(index, points_W, order, bounds[0], bounds[1], config, out);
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
