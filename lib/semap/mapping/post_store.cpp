#include "semap/mapping/post_store.hpp"

#include <algorithm>
#include <cmath>

#include "semap/base/cell_key.hpp"
#include "semap/base/error.hpp"

namespace semap {
namespace {

constexpr int kIndexBits = 22;  ///< merge-table entries: rank + 1 below 2^22, above it a fingerprint and a place
constexpr uint32_t kIndexMask = (uint32_t{1} << kIndexBits) - 1;
constexpr size_t kTableMinSlots = 16;
constexpr double kRegionM = 2.0;  ///< largest region edge, in whole merge cells [m]

/// Merge-table key of a post's cell and label. Tables are keyed by bucket
/// (2 x 2 x 2 merge cells, `bucket_shift` 1; one cell when 0): the key's high
/// bits hash the bucket and label (posts of other labels are neither probed
/// nor read), bits 3..9 are a fingerprint of that hash and bits 0..2 the
/// cell's place in its bucket, so the cells a merge search wants in one
/// bucket are one probe run (a cache line or two) instead of one each.
/// Collisions only cost a probe.
inline uint64_t BucketHash(const Eigen::Vector3i& bucket, uint16_t label) {
  return MixBits(PackPostLattice(bucket.x(), bucket.y(), bucket.z()) ^
                (static_cast<uint64_t>(label) * 0x9E3779B97F4A7C15ull)) & ~uint64_t{7};
}
inline uint32_t PlaceInBucket(const Eigen::Vector3i& cell, int bucket_shift) {
  return bucket_shift == 0 ? 0 : static_cast<uint32_t>((cell.x() & 1) << 2 | (cell.y() & 1) << 1 | (cell.z() & 1));
}
inline uint64_t CellHash(const Eigen::Vector3i& cell, uint16_t label, int bucket_shift) {
  const Eigen::Vector3i bucket(cell.x() >> bucket_shift, cell.y() >> bucket_shift, cell.z() >> bucket_shift);
  return BucketHash(bucket, label) | PlaceInBucket(cell, bucket_shift);
}
/// Entry bits above the rank: the fingerprint (7 bits) and the cell's place (3).
uint32_t Fingerprint(uint64_t hash) { return static_cast<uint32_t>(hash & 1023u) << kIndexBits; }
constexpr uint32_t kBucketFingerprintMask = ~((uint32_t{1} << (kIndexBits + 3)) - 1);
uint32_t PlaceOf(uint32_t entry) { return (entry >> kIndexBits) & 7u; }
/// The home slot of a bucket: every cell of a bucket (and label) has the same.
size_t HomeSlot(uint64_t hash, size_t slots) {
  return static_cast<size_t>((static_cast<unsigned __int128>(hash & ~uint64_t{1023}) * slots) >> 64);
}

/// floor() without the libm call (x86-64 without SSE4.1 has no inline floor).
inline int FastFloor(double x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<double>(i));
}

}  // namespace

Eigen::Vector3f Post::position_W() const { return UnpackPostPosition(position_q); }

PostStore::PostStore(double merge_m) : merge_m_(merge_m) {
  if (!(merge_m > 0.0) || !std::isfinite(merge_m)) throw UsageError("--post-merge", "must be > 0");
  cells_per_unit_ = kPostLatticeM / (2.0 * merge_m_);
  // Regions of 2^k merge cells per edge, the largest not above kRegionM (at
  // least one cell): a cell's region is a shift.
  region_shift_ = 0;
  while (region_shift_ < 20 && (2 << region_shift_) * 2.0 * merge_m_ <= kRegionM) ++region_shift_;
  bucket_shift_ = region_shift_ >= 1 ? 1 : 0;  // a bucket never spans two regions
  region_slot_key_.assign(64, 0);
  region_slot_index_.assign(64, 0);
}

Eigen::Vector3i PostStore::CellOf(uint64_t q) const {
  return Eigen::Vector3i(FastFloor(static_cast<double>(PostLatticeAxis(q, 0)) * cells_per_unit_),
                         FastFloor(static_cast<double>(PostLatticeAxis(q, 1)) * cells_per_unit_),
                         FastFloor(static_cast<double>(PostLatticeAxis(q, 2)) * cells_per_unit_));
}

uint64_t PostStore::RegionKeyOf(const Eigen::Vector3i& cell) const {
  // Arithmetic shifts floor negative cells.
  return PackPostLattice(cell.x() >> region_shift_, cell.y() >> region_shift_, cell.z() >> region_shift_);
}

int64_t PostStore::FindRegion(uint64_t key) const {
  const size_t mask = region_slot_key_.size() - 1;
  for (size_t s = MixBits(key) & mask;; s = (s + 1) & mask) {
    if (region_slot_key_[s] == key + 1) return region_slot_index_[s];
    if (region_slot_key_[s] == 0) return -1;
  }
}

uint32_t PostStore::FindOrAddRegion(uint64_t key) {
  const int64_t found = FindRegion(key);
  if (found >= 0) return static_cast<uint32_t>(found);
  if (regions_.size() >= UINT32_MAX / 2) throw Error("posts: too many regions");
  if (2 * (regions_.size() + 1) > region_slot_key_.size()) {  // load below 1/2
    std::vector<uint64_t>(2 * region_slot_key_.size(), 0).swap(region_slot_key_);
    region_slot_index_.assign(region_slot_key_.size(), 0);
    for (uint32_t r = 0; r < regions_.size(); ++r) {
      size_t s = MixBits(regions_[r].key) & (region_slot_key_.size() - 1);
      while (region_slot_key_[s] != 0) s = (s + 1) & (region_slot_key_.size() - 1);
      region_slot_key_[s] = regions_[r].key + 1;
      region_slot_index_[s] = r;
    }
  }
  size_t s = MixBits(key) & (region_slot_key_.size() - 1);
  while (region_slot_key_[s] != 0) s = (s + 1) & (region_slot_key_.size() - 1);
  const uint32_t r = static_cast<uint32_t>(regions_.size());
  region_slot_key_[s] = key + 1;
  region_slot_index_[s] = r;
  regions_.emplace_back();
  regions_.back().key = key;
  return r;
}

void PostStore::Plan(uint64_t q, uint16_t label, MergePlan* plan) const {
  // Sec. IV-E/F: merge cells have edges of 2 merge_m, so the posts strictly
  // closer than merge_m lie in the cell of q and in the neighbour on the
  // nearer side of each axis: at most 8 cells, the ones farther than
  // merge_m skipped. Their home slots are prefetched.
  const Eigen::Vector3f p = UnpackPostPosition(q);
  const Eigen::Vector3i cell = CellOf(q);
  const Eigen::Vector3i home_region(cell.x() >> region_shift_, cell.y() >> region_shift_, cell.z() >> region_shift_);
  plan->position_q = q;
  plan->label = label;
  plan->home = HomeOf(cell, label);
  plan->regions_seen = regions_.size();
  plan->n_probes = 0;
  const float merge = static_cast<float>(merge_m_), merge2 = merge * merge;
  const float edge = static_cast<float>(2.0 * merge_m_);
  const float skip2 = merge2 * (1.0f + 1e-4f);  // a margin for rounding: an extra cell costs a probe, no result
  // Per axis the cell offsets to probe (0, and the neighbours nearer than
  // merge_m), their squared gaps and whether they step into the next region.
  const int last_local = (1 << region_shift_) - 1;
  int offsets[3][3], steps[3][3], n_offsets[3];
  float gaps[3][3];
  for (int a = 0; a < 3; ++a) {
    const float lo = std::max(p[a] - static_cast<float>(cell[a]) * edge, 0.0f);
    const float hi = std::max(static_cast<float>(cell[a] + 1) * edge - p[a], 0.0f);
    const int local = cell[a] & last_local;
    int n = 0;
    offsets[a][n] = 0, steps[a][n] = 0, gaps[a][n++] = 0.0f;
    if (lo * lo < skip2) offsets[a][n] = -1, steps[a][n] = local == 0 ? -1 : 0, gaps[a][n++] = lo * lo;
    if (hi * hi < skip2) offsets[a][n] = 1, steps[a][n] = local == last_local ? 1 : 0, gaps[a][n++] = hi * hi;
    n_offsets[a] = n;
  }
  // The candidate cells by bucket: bucket offsets -1..1 per axis from the
  // post's bucket (index 9 bx + 3 by + bz over offsets + 1), each with the
  // places of its cells wanted and the region step it takes.
  const int bs = bucket_shift_;
  int bucket_step[3][3];  // per axis and candidate: bucket offset
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < n_offsets[a]; ++i) bucket_step[a][i] = ((cell[a] + offsets[a][i]) >> bs) - (cell[a] >> bs);
  }
  uint32_t places[27] = {};
  int8_t region_step[27][3];
  int used[27], n_used = 0;
  if (n_offsets[0] == 2 && n_offsets[1] == 2 && n_offsets[2] == 2) {
    // The usual case, one neighbour per axis: the 8 cells by subsets m of
    // the axes that take their neighbour (bit a = axis a), each subset's gap,
    // bucket and place built from the subset without its lowest axis.
    const uint32_t home_place = PlaceInBucket(cell, bs);
    float gap_of[8];
    int bucket_of[8];
    uint32_t flip_of[8];
    gap_of[0] = 0.0f, bucket_of[0] = 13, flip_of[0] = 0;
    for (int m = 1; m < 8; ++m) {
      const int a = __builtin_ctz(m), rest = m & (m - 1);
      gap_of[m] = gap_of[rest] + gaps[a][1];
      bucket_of[m] = bucket_of[rest] + (a == 0 ? 9 : a == 1 ? 3 : 1) * bucket_step[a][1];
      flip_of[m] = flip_of[rest] | (bs == 0 ? 0u : 4u >> a);
    }
    for (int m = 0; m < 8; ++m) {
      if (gap_of[m] >= skip2) continue;
      const int g = bucket_of[m];
      if (places[g] == 0) {
        used[n_used++] = g;
        for (int a = 0; a < 3; ++a) region_step[g][a] = static_cast<int8_t>((m >> a) & 1 ? steps[a][1] : 0);
      }
      places[g] |= 1u << (home_place ^ flip_of[m]);
    }
  } else {  // an axis with both neighbours near, or none (a point at a cell's centre, to rounding)
    for (int iz = 0; iz < n_offsets[2]; ++iz)
      for (int iy = 0; iy < n_offsets[1]; ++iy)
        for (int ix = 0; ix < n_offsets[0]; ++ix) {
          if (gaps[0][ix] + gaps[1][iy] + gaps[2][iz] >= skip2) continue;
          const int g = 9 * (bucket_step[0][ix] + 1) + 3 * (bucket_step[1][iy] + 1) + (bucket_step[2][iz] + 1);
          if (places[g] == 0) {
            used[n_used++] = g;
            region_step[g][0] = static_cast<int8_t>(steps[0][ix]);
            region_step[g][1] = static_cast<int8_t>(steps[1][iy]);
            region_step[g][2] = static_cast<int8_t>(steps[2][iz]);
          }
          const Eigen::Vector3i c = cell + Eigen::Vector3i(offsets[0][ix], offsets[1][iy], offsets[2][iz]);
          places[g] |= 1u << PlaceInBucket(c, bs);
        }
  }
  const Eigen::Vector3i home_bucket(cell.x() >> bs, cell.y() >> bs, cell.z() >> bs);
  for (int u = 0; u < n_used; ++u) {
    const int g = used[u];
    const int sx = region_step[g][0], sy = region_step[g][1], sz = region_step[g][2];
    const int64_t r = (sx | sy | sz) == 0 ? plan->home.home_region
                                            : FindRegion(PackPostLattice(home_region.x() + sx, home_region.y() + sy,
                                                                  home_region.z() + sz));
    if (r < 0) continue;  // no region there yet: nothing to merge with
    const uint64_t key = g == 13 ? plan->home.home_hash & ~uint64_t{7}
                                 : BucketHash(home_bucket + Eigen::Vector3i(g / 9 - 1, (g / 3) % 3 - 1, g % 3 - 1), label);
    const Region& region = regions_[r];
    if (!region.slots.empty()) __builtin_prefetch(&region.slots[HomeSlot(key, region.slots.size())]);
    plan->probes[plan->n_probes++] = {static_cast<uint32_t>(r), places[g], key};
  }
}

bool PostStore::FindMergeTarget(const MergePlan& planned, MergeSearch* search) const {
  // A region made since the plan may hold candidates the plan skipped.
  MergePlan replanned;
  const MergePlan* plan = &planned;
  if (planned.regions_seen != regions_.size()) {
    Plan(planned.position_q, planned.label, &replanned);
    plan = &replanned;
  }
  *search = plan->home;
  if (size_ == 0) return false;
  const Eigen::Vector3f p = UnpackPostPosition(plan->position_q);
  const uint16_t label = plan->label;
  float best_d2 = static_cast<float>(merge_m_) * static_cast<float>(merge_m_);
  uint64_t best_q = 0;
  for (int i = 0; i < plan->n_probes; ++i) {
    const uint32_t r = static_cast<uint32_t>(plan->probes[i].region);
    const Region& region = regions_[r];
    const size_t n = region.slots.size();
    if (n == 0) continue;
    const uint32_t fingerprint = Fingerprint(plan->probes[i].hash), places = plan->probes[i].places;
    for (size_t slot = HomeSlot(plan->probes[i].hash, n);; slot = slot + 1 == n ? 0 : slot + 1) {
      const uint32_t entry = region.slots[slot];
      if (entry == 0) break;
      if ((entry & kBucketFingerprintMask) != fingerprint || !((places >> PlaceOf(entry)) & 1u)) continue;
      const PostId id{r, (entry & kIndexMask) - 1};
      const Post& post = at(id);
      if (post.label != label) continue;  // a hash collision
      const float d2 = (post.position_W() - p).squaredNorm();
      if (d2 < best_d2 || (search->found && d2 == best_d2 && post.position_q < best_q)) {
        best_d2 = d2;
        best_q = post.position_q;
        search->target = id;
        search->found = true;
      }
    }
  }
  return search->found;
}

PostStore::MergeSearch PostStore::HomeOf(const Eigen::Vector3i& cell, uint16_t label) const {
  MergeSearch search;
  search.region_key = RegionKeyOf(cell);
  search.home_region = FindRegion(search.region_key);
  search.home_hash = CellHash(cell, label, bucket_shift_);
  return search;
}

PostId PostStore::Add(const Post& post) { return Add(post, HomeOf(CellOf(post.position_q), post.label)); }

PostId PostStore::Add(const Post& post, const MergeSearch& search) {
  if (size_ >= (uint32_t{1} << 27)) throw Error("posts: more than 134 M posts; raise --post-merge");
  const uint32_t r =
      search.home_region >= 0 ? static_cast<uint32_t>(search.home_region) : FindOrAddRegion(search.region_key);
  Region& region = regions_[r];
  if (region.size >= kIndexMask - 1) {
    throw Error("posts: more than 4.2 M posts in one region of the map (a cube of 1-2 m); raise --post-merge");
  }
  if ((region.size & ((1u << kPageBits) - 1)) == 0) {
    if (free_pages_.empty()) {
      region.pages.push_back(static_cast<uint32_t>(store_.Append(size_t{1} << kPageBits, Post{}) >> kPageBits));
    } else {
      region.pages.push_back(free_pages_.back());
      free_pages_.pop_back();
    }
  }
  if (4 * (region.slots_used + 1) > 3 * region.slots.size()) TableGrow(region);
  const PostId id{r, region.size++};
  ++size_;
  at(id) = post;
  for (int a = 0; a < 3; ++a) {
    const int32_t v = static_cast<int32_t>(PostLatticeAxis(post.position_q, a));
    region.lo_q[a] = std::min(region.lo_q[a], v);
    region.hi_q[a] = std::max(region.hi_q[a], v);
  }
  TableInsert(region, id.k, search.home_hash);
  return id;
}

PostId PostStore::Move(PostId id, uint64_t q) {
  Post& post = at(id);
  const Eigen::Vector3i old_cell = CellOf(post.position_q), new_cell = CellOf(q);
  Region& region = regions_[id.region];
  if (old_cell == new_cell) {
    post.position_q = q;
  } else if (RegionKeyOf(new_cell) == region.key) {
    TableErase(region, id.k);
    post.position_q = q;
    TableInsert(region, id.k);
  } else {
    Post moved = post;
    PostAlternatives alternatives = Alternatives(id);
    Remove(id);
    moved.position_q = q;
    const PostId to = Add(moved);
    if (!alternatives.empty()) SetAlternatives(to, std::move(alternatives));
    return to;
  }
  for (int a = 0; a < 3; ++a) {
    const int32_t v = static_cast<int32_t>(PostLatticeAxis(q, a));
    region.lo_q[a] = std::min(region.lo_q[a], v);
    region.hi_q[a] = std::max(region.hi_q[a], v);
  }
  return id;
}

void PostStore::Remove(PostId id) {
  // Swap-remove inside the region: its last post takes rank k.
  Region& region = regions_[id.region];
  TableErase(region, id.k);
  region.alternatives.erase(id.k);
  const uint32_t last = region.size - 1;
  if (id.k != last) {
    const size_t slot = TableFind(region, last);
    region.slots[slot] = (region.slots[slot] & ~kIndexMask) | (id.k + 1);
    at(id) = at({id.region, last});
    const auto alt = region.alternatives.find(last);
    if (alt != region.alternatives.end()) {
      region.alternatives[id.k] = std::move(alt->second);
      region.alternatives.erase(last);
    }
  }
  --region.size;
  --size_;
  if ((region.size & ((1u << kPageBits) - 1)) == 0) {
    free_pages_.push_back(region.pages.back());
    region.pages.pop_back();
  }
}

const PostAlternatives& PostStore::Alternatives(PostId id) const {
  static const PostAlternatives kNone;
  const Region& region = regions_[id.region];
  if (region.alternatives.empty()) return kNone;
  const auto it = region.alternatives.find(id.k);
  return it == region.alternatives.end() ? kNone : it->second;
}

void PostStore::SetAlternatives(PostId id, PostAlternatives alternatives) {
  Region& region = regions_[id.region];
  if (alternatives.empty()) {
    region.alternatives.erase(id.k);
  } else {
    region.alternatives[id.k] = std::move(alternatives);
  }
}

void PostStore::RegionBounds(uint32_t r, Eigen::Vector3f* lo_W, Eigen::Vector3f* hi_W) const {
  const Region& region = regions_[r];
  for (int a = 0; a < 3; ++a) {
    (*lo_W)[a] = static_cast<float>(region.lo_q[a] * kPostLatticeM);
    (*hi_W)[a] = static_cast<float>(region.hi_q[a] * kPostLatticeM);
  }
}

void PostStore::TableGrow(Region& region) {
  const size_t n = std::max(kTableMinSlots, region.slots.size() + region.slots.size() / 4);
  std::vector<uint32_t>(n, 0).swap(region.slots);
  region.slots_used = 0;
  constexpr uint32_t kPage = 1u << kPageBits;
  for (uint32_t k = 0; k < region.size; k += kPage) {  // page by page: 16 records side by side
    const size_t page_index = k >> kPageBits;
    const Post* page = &store_[static_cast<size_t>(region.pages[page_index]) << kPageBits];
    if (page_index + 2 < region.pages.size()) {  // the page after next: its 384 B arrive while these are hashed
      const char* ahead = reinterpret_cast<const char*>(&store_[static_cast<size_t>(region.pages[page_index + 2]) << kPageBits]);
      for (size_t b = 0; b < kPage * sizeof(Post); b += 64) __builtin_prefetch(ahead + b);
    }
    // The page's hashes first (independent of each other), then the inserts.
    const uint32_t in_page = std::min(region.size - k, kPage);
    uint64_t hashes[kPage];
    for (uint32_t j = 0; j < in_page; ++j) hashes[j] = CellHash(CellOf(page[j].position_q), page[j].label, bucket_shift_);
    for (uint32_t j = 0; j < in_page; ++j) TableInsert(region, k + j, hashes[j]);
  }
}

uint64_t PostStore::HashOf(const Region& region, uint32_t k) const {
  const Post& post = at({static_cast<uint32_t>(&region - regions_.data()), k});
  return CellHash(CellOf(post.position_q), post.label, bucket_shift_);
}

void PostStore::TableInsert(Region& region, uint32_t k) { TableInsert(region, k, HashOf(region, k)); }

void PostStore::TableInsert(Region& region, uint32_t k, uint64_t hash) {
  const size_t n = region.slots.size();
  size_t slot = HomeSlot(hash, n);
  while (region.slots[slot] != 0) slot = slot + 1 == n ? 0 : slot + 1;
  region.slots[slot] = Fingerprint(hash) | (k + 1);
  ++region.slots_used;
}

size_t PostStore::TableFind(const Region& region, uint32_t k) const {
  const uint64_t hash = HashOf(region, k);
  const uint32_t entry = Fingerprint(hash) | (k + 1);
  const size_t n = region.slots.size();
  size_t slot = HomeSlot(hash, n);
  while (region.slots[slot] != entry) {
    if (region.slots[slot] == 0) throw Error("posts: merge table lost post " + std::to_string(k));
    slot = slot + 1 == n ? 0 : slot + 1;
  }
  return slot;
}

void PostStore::TableErase(Region& region, uint32_t k) {
  // Backward-shift deletion: later entries of the probe run move up into the
  // hole unless their home slot lies after the hole.
  const size_t n = region.slots.size();
  size_t hole = TableFind(region, k);
  region.slots[hole] = 0;
  --region.slots_used;
  for (size_t slot = hole + 1 == n ? 0 : hole + 1; region.slots[slot] != 0; slot = slot + 1 == n ? 0 : slot + 1) {
    const uint32_t j = (region.slots[slot] & kIndexMask) - 1;
    const size_t home = HomeSlot(HashOf(region, j), n);
    // Distance (cyclic) from home to the entry's slot and to the hole.
    const size_t to_slot = (slot + n - home) % n, to_hole = (hole + n - home) % n;
    if (to_hole < to_slot) {
      region.slots[hole] = region.slots[slot];
      region.slots[slot] = 0;
      hole = slot;
    }
  }
}

size_t PostStore::MemoryBytes() const {
  // An alternatives entry is an unordered_map node: about 48 bytes.
  size_t bytes = store_.MemoryBytes() + free_pages_.capacity() * 4 + regions_.capacity() * sizeof(Region) +
                 region_slot_key_.capacity() * 8 + region_slot_index_.capacity() * 4;
  for (const Region& region : regions_) {
    bytes += region.pages.capacity() * 4 + region.slots.capacity() * 4;
    for (const auto& [k, v] : region.alternatives) bytes += 48 + v.capacity() * sizeof(v[0]);
  }
  return bytes;
}

}  // namespace semap
