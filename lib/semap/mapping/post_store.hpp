// The storage of the posts method's posts: 24-byte records on a lattice of
// 2^-11 m, grouped by region (cubes of 1-2 m) so that a frame's decay
// visits only the regions in its view and a merge search touches one
// region's small table. Each region keeps its posts in pages of 16 records
// and a merge table keyed by bucket (2 x 2 x 2 merge cells, each cell a cube
// of twice the merge distance): a search looks at 8 cells at most, in about
// 3 buckets on average, one probe run each. Positions in metres in frame W.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "semap/base/chunked.hpp"
#include "semap/mapping/post_lattice.hpp"

namespace semap {

/// A stored post: 24 bytes, so that with its region's merge table a post
/// costs at most 32 bytes (100 M posts in 3.2 GB). Top-k alternatives live
/// in a side table of the store, the frame timestamp in the PostMap's
/// per-frame table; strength is (1 - decay)^misses (PostMap::Strength).
struct Post {
  uint64_t position_q = 0;     ///< lattice coordinates, 21 bits per axis (x high, z low), offset by 2^20
  float score_max = 0.0f;      ///< max detector score of merged detections
  float score_sum = 0.0f;      ///< sum of scores (mean = score_sum / count)
  uint32_t frame_misses = 0;   ///< last frame that placed or merged it (low 24 bits) | misses (high 8 bits)
  uint16_t label = 0;          ///< index into PostMap::labels()
  uint16_t count = 1;          ///< merged posts (saturates at 65535)

  /// Mean of the merged positions, on the lattice [m].
  Eigen::Vector3f position_W() const;
  /// Index of the last frame that placed or merged the post.
  uint32_t frame() const { return frame_misses & 0xFFFFFFu; }
  /// Unsupported views since the post was last supported (saturates at 255).
  int misses() const { return static_cast<int>(frame_misses >> 24); }
  float score_mean() const { return score_sum / count; }
};
static_assert(sizeof(Post) == 24, "a post must fit in 24 bytes");

/// Top-k alternatives of a post: (label index, score).
using PostAlternatives = std::vector<std::pair<uint16_t, float>>;

/// A post's place: region and rank in it. Valid until the next Add, Move or
/// Remove.
struct PostId {
  uint32_t region = 0;
  uint32_t k = 0;
};

class PostStore {
 public:
  /// Posts closer than `merge_m` may merge (FindMergeTarget). Throws
  /// UsageError("--post-merge") unless merge_m > 0.
  explicit PostStore(double merge_m);

  size_t size() const { return size_; }
  double merge_m() const { return merge_m_; }
  Post& at(PostId id) { return store_[Slot(id)]; }
  const Post& at(PostId id) const { return store_[Slot(id)]; }

  /// What FindMergeTarget found, and what Add can reuse of its search.
  struct MergeSearch {
    bool found = false;
    PostId target;            ///< when found
    uint64_t region_key = 0;  ///< the region of the position searched
    int64_t home_region = -1; ///< its index, -1 when it has none yet
    uint64_t home_hash = 0;   ///< merge-table key of its cell and label
  };
  /// The buckets and cells a merge search will probe, found ahead of the
  /// search with their merge-table slots prefetched, so that posts added in
  /// a batch find their slots in cache (PostMap::AddPosts). A plan stays
  /// valid across Add, Move and Remove; FindMergeTarget(plan) redoes it when
  /// regions were made since.
  struct MergePlan {
    uint64_t position_q = 0;
    uint16_t label = 0;
    MergeSearch home;         ///< region key, region index and hash of the post's own cell
    size_t regions_seen = 0;  ///< regions() when planned
    int n_probes = 0;
    struct Probe {  ///< one bucket of merge cells
      uint32_t region;
      uint32_t places;    ///< the bucket's cells to look at: bit i = place i
      uint64_t hash;      ///< of the bucket and label (place bits 0)
    } probes[27];
  };
  void Plan(uint64_t position_q, uint16_t label, MergePlan* plan) const;
  /// The post with the plan's label nearest to its position and strictly
  /// closer than merge_m (search->target); ties go to the lower position_q.
  /// False when there is none.
  bool FindMergeTarget(const MergePlan& plan, MergeSearch* search) const;
  /// Stores `post` (a copy) in the region of its position.
  PostId Add(const Post& post);
  /// The same, `search` being FindMergeTarget's for post.position_q and
  /// post.label with no change to the store since.
  PostId Add(const Post& post, const MergeSearch& search);
  /// Sets the position of post `id`, which may move it to another region.
  PostId Move(PostId id, uint64_t position_q);
  /// Removes post `id`: the last post of its region takes its rank.
  void Remove(PostId id);

  /// Alternatives of post `id` (empty when it has none).
  const PostAlternatives& Alternatives(PostId id) const;
  void SetAlternatives(PostId id, PostAlternatives alternatives);

  size_t regions() const { return regions_.size(); }
  /// Posts of region r are PostId{r, 0 .. RegionSize(r) - 1}.
  uint32_t RegionSize(uint32_t r) const { return regions_[r].size; }
  /// Box around every position region r held since it was made [m].
  void RegionBounds(uint32_t r, Eigen::Vector3f* lo_W, Eigen::Vector3f* hi_W) const;

  /// Calls f(post, alternatives) for every post, region by region in the
  /// order they were made, each region's posts by rank.
  template <typename F>
  void ForEach(F&& f) const {
    for (uint32_t r = 0; r < regions_.size(); ++r) {
      for (uint32_t k = 0; k < regions_[r].size; ++k) f(at({r, k}), Alternatives({r, k}));
    }
  }

  /// Bytes held: records, pages, merge tables, alternatives, region table [B].
  size_t MemoryBytes() const;

 private:
  static constexpr int kPageBits = 4;  ///< 16 posts (384 B) per page
  struct Region {
    uint64_t key = 0;             ///< packed region coordinates
    uint32_t size = 0;
    std::vector<uint32_t> pages;  ///< page indices into store_
    // Merge table: open addressing (linear probing) over ranks, keyed by the
    // post's bucket and label; an entry is (7-bit fingerprint << 25) | (the
    // cell's place in its bucket << 22) | (k + 1), 0 = empty. Grows by 1.25 so
    // the load stays in 0.6 .. 0.75.
    std::vector<uint32_t> slots;
    uint32_t slots_used = 0;
    int32_t lo_q[3] = {INT32_MAX, INT32_MAX, INT32_MAX}, hi_q[3] = {INT32_MIN, INT32_MIN, INT32_MIN};
    std::unordered_map<uint32_t, PostAlternatives> alternatives;  ///< by rank
  };

  size_t Slot(PostId id) const {
    return (static_cast<size_t>(regions_[id.region].pages[id.k >> kPageBits]) << kPageBits) |
           (id.k & ((1u << kPageBits) - 1));
  }
  Eigen::Vector3i CellOf(uint64_t position_q) const;
  /// The region and merge-table hash of merge cell `cell` and `label` (not found).
  MergeSearch HomeOf(const Eigen::Vector3i& cell, uint16_t label) const;
  uint64_t RegionKeyOf(const Eigen::Vector3i& cell) const;
  /// Region index of `key`, or -1.
  int64_t FindRegion(uint64_t key) const;
  uint32_t FindOrAddRegion(uint64_t key);
  /// Merge-table hash of post k of `region` (its cell and label).
  uint64_t HashOf(const Region& region, uint32_t k) const;
  void TableInsert(Region& region, uint32_t k);
  void TableInsert(Region& region, uint32_t k, uint64_t hash);
  size_t TableFind(const Region& region, uint32_t k) const;
  void TableErase(Region& region, uint32_t k);
  void TableGrow(Region& region);

  double merge_m_;
  double cells_per_unit_;   ///< lattice units -> merge cells (edge 2 merge_m)
  int region_shift_;        ///< 2^region_shift_ merge cells per region edge
  int bucket_shift_;        ///< 2^bucket_shift_ merge cells per merge-table bucket edge (1, or 0 in one-cell regions)
  size_t size_ = 0;
  Chunked<Post, 12> store_;  ///< pages of all regions, 256 pages per 96 KB chunk
  std::vector<uint32_t> free_pages_;
  std::vector<Region> regions_;
  std::vector<uint64_t> region_slot_key_;  ///< region table: key + 1 (0 = empty)
  std::vector<uint32_t> region_slot_index_;
};

}  // namespace semap
