#include "semap/objects/voxel_components.hpp"

#include <climits>
#include <numeric>
#include <vector>

#include "semap/base/cell_key.hpp"
#include "semap/base/error.hpp"

namespace semap {

namespace {

/// Cell key -> cell index: open addressing with linear probing over a
/// power-of-two table at most half full (std::unordered_map's nodes cost a
/// cache miss more per lookup, and each cell is looked up 14 times).
class CellTable {
 public:
  explicit CellTable(size_t expected) { Resize(Capacity(expected)); }

  /// The index stored for `key`, or `value` stored for it when absent
  /// (then *added is true).
  int FindOrAdd(uint64_t key, int value, bool* added) {
    if (2 * (size_ + 1) > keys_.size()) Resize(2 * keys_.size());
    size_t i = Slot(key);
    for (; keys_[i] != kEmpty; i = (i + 1) & mask_) {
      if (keys_[i] == key) {
        *added = false;
        return values_[i];
      }
    }
    keys_[i] = key, values_[i] = value, ++size_;
    *added = true;
    return value;
  }

  /// The index of `key`, or -1.
  int Find(uint64_t key) const {
    for (size_t i = Slot(key);; i = (i + 1) & mask_) {
      if (keys_[i] == key) return values_[i];
      if (keys_[i] == kEmpty) return -1;
    }
  }

 private:
  static constexpr uint64_t kEmpty = ~uint64_t{0};  // no packed cell (PackCell keeps bit 63 clear)
  static size_t Capacity(size_t expected) {
    size_t n = 16;
    while (n < 2 * expected) n *= 2;
    return n;
  }
  size_t Slot(uint64_t key) const {
    return MixBits(key) & mask_;
  }
  void Resize(size_t n) {
    std::vector<uint64_t> keys(n, kEmpty);
    std::vector<int> values(n, -1);
    keys.swap(keys_), values.swap(values_);
    mask_ = n - 1;
    for (size_t j = 0; j < keys.size(); ++j) {
      if (keys[j] == kEmpty) continue;
      size_t i = Slot(keys[j]);
      while (keys_[i] != kEmpty) i = (i + 1) & mask_;
      keys_[i] = keys[j], values_[i] = values[j];
    }
  }

  std::vector<uint64_t> keys_;
  std::vector<int> values_;
  size_t mask_ = 0, size_ = 0;
};

int FloorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// The cells of a map's voxels (all, or a list), numbered. Where the box of
// their cells takes at most kBitsPerVoxel bits per voxel (a room), an occupancy bitmap over
// the box numbers the occupied cells in the box's order (x, then y, then z:
// a cell's number is the count of occupied cells before it, from a prefix
// count per 64-bit word), and a cell's neighbours are near it in the bitmap,
// which stays in cache; otherwise a hash table numbers them in the order of
// their first voxel. Finding the cells of a room's 3 M voxels took 230-330
// ms with the hash table alone; the numbering changes no component.
class CellNumbers {
 public:
  /// For the voxels `voxels` of `map` (every voxel when null). Throws Error
  /// for an index beyond the map.
  CellNumbers(const VoxelMap& map, const std::vector<uint32_t>* voxels, int cell_voxels)
      : cell_voxels_(cell_voxels),
        reciprocal_(((uint64_t{1} << kShift) + static_cast<uint64_t>(cell_voxels) - 1) / static_cast<uint64_t>(cell_voxels)),
        table_(16) {
    VoxelKey lo_key = map.min_key(), hi_key = map.max_key();
    size_t n = map.size();
    if (voxels) {
      lo_key = VoxelKey::Constant(INT_MAX), hi_key = VoxelKey::Constant(INT_MIN);
      for (const uint32_t v : *voxels) {
        if (v >= map.size()) throw Error("ConnectedComponents: voxel index beyond the map");
        lo_key = lo_key.cwiseMin(map.Key(v)), hi_key = hi_key.cwiseMax(map.Key(v));
      }
      n = voxels->size();
    }
    if (n == 0) return;
    lo_ = CellOf(lo_key);
    size_ = (CellOf(hi_key) - lo_).array() + 1;
    const double bits = size_.cast<double>().prod();
    const bool near = ((hi_key - lo_ * cell_voxels).array() < (1 << kRelativeBits)).all();
    dense_ = near && bits <= kBitsPerVoxel * static_cast<double>(n) && bits < 4e9;
    if (dense_) words_.assign(static_cast<size_t>(bits / 64) + 1, 0);
    if (!dense_) table_ = CellTable(n / 8 + 16);
  }

  Eigen::Vector3i CellOf(const VoxelKey& key) const {
    return Eigen::Vector3i(FloorDiv(key.x(), cell_voxels_), FloorDiv(key.y(), cell_voxels_),
                           FloorDiv(key.z(), cell_voxels_));
  }

  /// Numbers the cells of the voxels (as given to the constructor): the
  /// cell of each (in their order) and each cell's coordinates.
  void Number(const VoxelMap& map, const std::vector<uint32_t>* voxels, std::vector<uint32_t>* cell_of,
              Eigen::Matrix3Xi* cells_out) {
    const size_t n = voxels ? voxels->size() : map.size();
    const auto key = [&](size_t k) -> const VoxelKey& {
      return map.Key(voxels ? (*voxels)[k] : static_cast<uint32_t>(k));
    };
    cell_of->resize(n);
    std::vector<Eigen::Vector3i> cells;
    if (dense_) {
      // First the bit of each voxel's cell. Keys relative to the box are
      // small and not negative: a multiply by the reciprocal divides them
      // exactly, where three divisions per voxel cost more than the rest.
      const VoxelKey origin = lo_ * cell_voxels_;
      const auto size_y = static_cast<uint32_t>(size_.y()), size_z = static_cast<uint32_t>(size_.z());
      for (size_t k = 0; k < n; ++k) {
        const VoxelKey r = key(k) - origin;
        const uint32_t bit = (Divide(r.x()) * size_y + Divide(r.y())) * size_z + Divide(r.z());
        words_[bit >> 6] |= uint64_t{1} << (bit & 63);
        (*cell_of)[k] = bit;
      }
      prefix_.resize(words_.size());
      uint32_t before = 0;
      for (size_t w = 0; w < words_.size(); ++w) {
        prefix_[w] = before;
        for (uint64_t word = words_[w]; word; word &= word - 1) cells.push_back(CellAt(64 * w + __builtin_ctzll(word)));
        before += PopCount(words_[w]);
      }
      for (uint32_t& c : *cell_of) c = Rank(c);
    } else {
      Eigen::Vector3i last_cell(INT_MIN, INT_MIN, INT_MIN);  // voxels come in runs of one cell: hash once per run
      int last_index = -1;
      for (size_t k = 0; k < n; ++k) {
        const Eigen::Vector3i c = CellOf(key(k));
        if (c != last_cell) {
          bool added = false;
          last_index = table_.FindOrAdd(PackCell(c), static_cast<int>(cells.size()), &added);
          if (added) cells.push_back(c);
          last_cell = c;
        }
        (*cell_of)[k] = static_cast<uint32_t>(last_index);
      }
    }
    cells_out->resize(3, static_cast<Eigen::Index>(cells.size()));
    for (size_t c = 0; c < cells.size(); ++c) cells_out->col(static_cast<Eigen::Index>(c)) = cells[c];
  }

  /// The number of cell c, or -1 when no voxel is in it (after Number).
  int Find(const Eigen::Vector3i& c) const {
    if (!dense_) return table_.Find(PackCell(c));
    const Eigen::Vector3i d = c - lo_;
    if (static_cast<uint32_t>(d.x()) >= static_cast<uint32_t>(size_.x()) ||
        static_cast<uint32_t>(d.y()) >= static_cast<uint32_t>(size_.y()) ||
        static_cast<uint32_t>(d.z()) >= static_cast<uint32_t>(size_.z())) {
      return -1;  // outside the box (a negative d wraps to a large one)
    }
    const uint32_t bit = Bit(c);
    if (!(words_[bit >> 6] >> (bit & 63) & 1)) return -1;
    return static_cast<int>(Rank(bit));
  }

 private:
  static constexpr double kBitsPerVoxel = 64.0;
  static constexpr int kShift = 40, kRelativeBits = 24;  // exact for n < 2^24 and cell_voxels <= 100
  uint32_t Divide(int n) const {
    return static_cast<uint32_t>((static_cast<uint64_t>(n) * reciprocal_) >> kShift);
  }
  // Without -mpopcnt (the portable build), __builtin_popcountll is a call.
  static uint32_t PopCount(uint64_t x) {
    x -= (x >> 1) & 0x5555555555555555ULL;
    x = (x & 0x3333333333333333ULL) + ((x >> 2) & 0x3333333333333333ULL);
    x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0FULL;
    return static_cast<uint32_t>((x * 0x0101010101010101ULL) >> 56);
  }
  uint32_t Bit(const Eigen::Vector3i& c) const {
    const Eigen::Vector3i d = c - lo_;
    return (static_cast<uint32_t>(d.x()) * static_cast<uint32_t>(size_.y()) + static_cast<uint32_t>(d.y())) *
               static_cast<uint32_t>(size_.z()) +
           static_cast<uint32_t>(d.z());
  }
  Eigen::Vector3i CellAt(size_t bit) const {
    const auto z = static_cast<int>(bit % static_cast<size_t>(size_.z()));
    const size_t xy = bit / static_cast<size_t>(size_.z());
    return lo_ + Eigen::Vector3i(static_cast<int>(xy / static_cast<size_t>(size_.y())),
                                 static_cast<int>(xy % static_cast<size_t>(size_.y())), z);
  }
  uint32_t Rank(uint32_t bit) const {
    const uint64_t below = words_[bit >> 6] & ((uint64_t{1} << (bit & 63)) - 1);
    return prefix_[bit >> 6] + PopCount(below);
  }

  int cell_voxels_;
  uint64_t reciprocal_;  ///< ceil(2^kShift / cell_voxels)
  bool dense_ = false;
  Eigen::Vector3i lo_ = Eigen::Vector3i::Zero();
  Eigen::Array3i size_ = Eigen::Array3i::Zero();
  std::vector<uint64_t> words_;   ///< occupancy bitmap over the box (dense)
  std::vector<uint32_t> prefix_;  ///< occupied cells before each word (dense)
  CellTable table_;               ///< packed cell -> number (not dense)
};

// Calls f(number) for each occupied cell among the 13 neighbours of `cell`
// in the half dx*9 + dy*3 + dz > 0 (the other half have `cell` among theirs).
template <typename F>
void ForEachLaterNeighbour(const Eigen::Vector3i& cell, const CellNumbers& numbers, F&& f) {
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        if (dx * 9 + dy * 3 + dz <= 0) continue;
        const int neighbour = numbers.Find(cell + Eigen::Vector3i(dx, dy, dz));
        if (neighbour >= 0) f(neighbour);
      }
    }
  }
}

// Union-find with path halving and union by index (the smaller root wins:
// the component of the first voxel keeps the smallest root).
int Root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

void Join(std::vector<int>& parent, int a, int b) {
  a = Root(parent, a), b = Root(parent, b);
  if (a < b) parent[b] = a;
  if (b < a) parent[a] = b;
}

// The components of the listed voxels (cell_of[k]: voxel k's cell in
// `parent`), numbered in the order of their first voxel.
VoxelComponents NumberComponents(std::vector<int>& parent, const std::vector<uint32_t>& cell_of) {
  VoxelComponents out;
  out.component_of.assign(cell_of.size(), -1);
  std::vector<int> number(parent.size(), -1);
  for (size_t k = 0; k < cell_of.size(); ++k) {
    const int root = Root(parent, static_cast<int>(cell_of[k]));
    if (number[root] < 0) {
      number[root] = static_cast<int>(out.sizes.size());
      out.sizes.push_back(0);
    }
    out.component_of[k] = number[root];
    ++out.sizes[number[root]];
  }
  return out;
}

// The components of a selection as a list, spread over the whole map.
VoxelComponents SpreadOverMap(const VoxelComponents& listed, const std::vector<uint32_t>& voxels, size_t map_size) {
  VoxelComponents out;
  out.sizes = listed.sizes;
  out.component_of.assign(map_size, -1);
  for (size_t k = 0; k < voxels.size(); ++k) out.component_of[voxels[k]] = listed.component_of[k];
  return out;
}

std::vector<uint32_t> SelectedVoxels(const std::vector<uint8_t>& selected) {
  std::vector<uint32_t> voxels;
  for (uint32_t i = 0; i < selected.size(); ++i) {
    if (selected[i]) voxels.push_back(i);
  }
  return voxels;
}

}  // namespace

VoxelComponents ConnectedComponents(const VoxelMap& map, const std::vector<uint32_t>& voxels, int cell_voxels) {
  if (cell_voxels < 1) throw Error("ConnectedComponents: cell_voxels must be >= 1");
  // The cells that hold a listed voxel, and their neighbours among them.
  CellNumbers numbers(map, &voxels, cell_voxels);
  std::vector<uint32_t> cell_of;
  Eigen::Matrix3Xi cells;
  numbers.Number(map, &voxels, &cell_of, &cells);
  std::vector<int> parent(static_cast<size_t>(cells.cols()));
  std::iota(parent.begin(), parent.end(), 0);
  for (Eigen::Index c = 0; c < cells.cols(); ++c) {
    ForEachLaterNeighbour(cells.col(c), numbers, [&](int neighbour) { Join(parent, static_cast<int>(c), neighbour); });
  }
  return NumberComponents(parent, cell_of);
}

VoxelComponents ConnectedComponents(const VoxelMap& map, const std::vector<uint8_t>& selected, int cell_voxels) {
  if (selected.size() != map.size()) throw Error("ConnectedComponents: selection size differs from the map");
  const std::vector<uint32_t> voxels = SelectedVoxels(selected);
  return SpreadOverMap(ConnectedComponents(map, voxels, cell_voxels), voxels, map.size());
}

VoxelCells FindVoxelCells(const VoxelMap& map, int cell_voxels) {
  if (cell_voxels < 1) throw Error("FindVoxelCells: cell_voxels must be >= 1");
  VoxelCells out;
  out.cell_voxels = cell_voxels;
  CellNumbers numbers(map, nullptr, cell_voxels);
  numbers.Number(map, nullptr, &out.cell_of, &out.cells);
  const auto n_cells = static_cast<size_t>(out.cells.cols());
  // Each cell's voxels (a counting sort keeps them increasing).
  out.voxel_begin.assign(n_cells + 1, 0);
  for (const uint32_t c : out.cell_of) ++out.voxel_begin[c + 1];
  for (size_t c = 0; c < n_cells; ++c) out.voxel_begin[c + 1] += out.voxel_begin[c];
  out.voxels.resize(map.size());
  std::vector<uint32_t> fill(out.voxel_begin.begin(), out.voxel_begin.end() - 1);
  for (uint32_t i = 0; i < map.size(); ++i) out.voxels[fill[out.cell_of[i]]++] = i;
  // The occupied half of each cell's 26 neighbours.
  out.neighbour_begin.reserve(n_cells + 1);
  out.neighbour_begin.push_back(0);
  for (size_t c = 0; c < n_cells; ++c) {
    ForEachLaterNeighbour(out.cells.col(static_cast<Eigen::Index>(c)), numbers,
                          [&](int neighbour) { out.neighbours.push_back(static_cast<uint32_t>(neighbour)); });
    out.neighbour_begin.push_back(static_cast<uint32_t>(out.neighbours.size()));
  }
  return out;
}

VoxelComponents ConnectedComponents(const VoxelCells& cells, const std::vector<uint32_t>& voxels) {
  // The listed voxels' cells, numbered in order of first voxel (local).
  std::vector<int> local(cells.count(), -1);
  std::vector<uint32_t> used;  // local -> cell
  std::vector<uint32_t> cell_of(voxels.size());
  for (size_t k = 0; k < voxels.size(); ++k) {
    if (voxels[k] >= cells.cell_of.size()) throw Error("ConnectedComponents: voxel index beyond the map");
    const uint32_t c = cells.cell_of[voxels[k]];
    if (local[c] < 0) local[c] = static_cast<int>(used.size()), used.push_back(c);
    cell_of[k] = static_cast<uint32_t>(local[c]);
  }
  std::vector<int> parent(used.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (size_t l = 0; l < used.size(); ++l) {
    const uint32_t c = used[l];
    for (uint32_t j = cells.neighbour_begin[c]; j < cells.neighbour_begin[c + 1]; ++j) {
      const int neighbour = local[cells.neighbours[j]];
      if (neighbour >= 0) Join(parent, static_cast<int>(l), neighbour);
    }
  }
  return NumberComponents(parent, cell_of);
}

VoxelComponents ConnectedComponents(const VoxelCells& cells, const std::vector<uint8_t>& selected) {
  if (selected.size() != cells.cell_of.size()) throw Error("ConnectedComponents: selection size differs from the map");
  const std::vector<uint32_t> voxels = SelectedVoxels(selected);
  return SpreadOverMap(ConnectedComponents(cells, voxels), voxels, selected.size());
}

}  // namespace semap
