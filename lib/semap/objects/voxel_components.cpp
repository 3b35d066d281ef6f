#include "semap/objects/voxel_components.hpp"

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

}  // namespace

VoxelComponents ConnectedComponents(const VoxelMap& map, const std::vector<uint32_t>& voxels, int cell_voxels) {
  if (cell_voxels < 1) throw Error("ConnectedComponents: cell_voxels must be >= 1");
  // The cells that hold a listed voxel, numbered in order of first voxel.
  CellTable cell_index(voxels.size() / 8 + 16);
  std::vector<Eigen::Vector3i> cells;
  std::vector<int> cell_of(voxels.size());
  uint64_t last_cell = ~uint64_t{0};  // voxels come in runs of one cell (the map's order): hash once per run
  int last_index = -1;
  for (size_t k = 0; k < voxels.size(); ++k) {
    if (voxels[k] >= map.size()) throw Error("ConnectedComponents: voxel index beyond the map");
    const VoxelKey& key = map.Key(voxels[k]);
    const Eigen::Vector3i c(FloorDiv(key.x(), cell_voxels), FloorDiv(key.y(), cell_voxels),
                            FloorDiv(key.z(), cell_voxels));
    const uint64_t packed = PackCell(c);
    if (packed != last_cell) {
      bool added = false;
      last_index = cell_index.FindOrAdd(packed, static_cast<int>(cells.size()), &added);
      if (added) cells.push_back(c);
      last_cell = packed;
    }
    cell_of[k] = last_index;
  }
  std::vector<int> parent(cells.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (size_t c = 0; c < cells.size(); ++c) {
    // Half of the 26 neighbours suffice: the other half see this cell.
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx * 9 + dy * 3 + dz <= 0) continue;
          const int neighbour = cell_index.Find(PackCell(cells[c] + Eigen::Vector3i(dx, dy, dz)));
          if (neighbour >= 0) Join(parent, static_cast<int>(c), neighbour);
        }
      }
    }
  }
  VoxelComponents out;
  out.component_of.assign(voxels.size(), -1);
  std::vector<int> number(cells.size(), -1);
  for (size_t k = 0; k < voxels.size(); ++k) {
    const int root = Root(parent, cell_of[k]);
    if (number[root] < 0) {
      number[root] = static_cast<int>(out.sizes.size());
      out.sizes.push_back(0);
    }
    out.component_of[k] = number[root];
    ++out.sizes[number[root]];
  }
  return out;
}

VoxelComponents ConnectedComponents(const VoxelMap& map, const std::vector<uint8_t>& selected, int cell_voxels) {
  if (selected.size() != map.size()) throw Error("ConnectedComponents: selection size differs from the map");
  std::vector<uint32_t> voxels;
  for (uint32_t i = 0; i < map.size(); ++i) {
    if (selected[i]) voxels.push_back(i);
  }
  const VoxelComponents listed = ConnectedComponents(map, voxels, cell_voxels);
  VoxelComponents out;
  out.sizes = listed.sizes;
  out.component_of.assign(map.size(), -1);
  for (size_t k = 0; k < voxels.size(); ++k) out.component_of[voxels[k]] = listed.component_of[k];
  return out;
}

}  // namespace semap
