#include "semap/mapping/post_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "semap/base/error.hpp"
#include "semap/mapping/mapping_settings.hpp"
#include "semap/mapping/beam.hpp"

namespace semap {
namespace {

constexpr int kAxisBits = 21;
constexpr int64_t kAxisOffset = int64_t{1} << (kAxisBits - 1);
constexpr uint64_t kAxisMask = (uint64_t{1} << kAxisBits) - 1;

uint64_t PackCell(int64_t x, int64_t y, int64_t z) {
  return ((static_cast<uint64_t>(x + kAxisOffset) & kAxisMask) << (2 * kAxisBits)) |
         ((static_cast<uint64_t>(y + kAxisOffset) & kAxisMask) << kAxisBits) |
         (static_cast<uint64_t>(z + kAxisOffset) & kAxisMask);
}

/// Frame depth at pixel (u, v) rounded to the nearest pixel [m]; 0 when there
/// is no reading in [min_depth_m, max_depth_m] or the pixel is outside.
double DepthAt(const cv::Mat& depth, const Intrinsics& k, double u, double v, double min_m, double max_m) {
  if (depth.empty() || depth.type() != CV_16UC1) return 0.0;
  const long ui = std::lround(u), vi = std::lround(v);
  if (ui < 0 || vi < 0 || ui >= depth.cols || vi >= depth.rows) return 0.0;
  const double z = depth.at<uint16_t>(static_cast<int>(vi), static_cast<int>(ui)) / k.depth_scale;
  return (z >= min_m && z <= max_m) ? z : 0.0;
}

inline uint64_t MixKey(uint64_t key) {  // splitmix64 finalizer
  key ^= key >> 30;
  key *= 0xbf58476d1ce4e5b9ULL;
  key ^= key >> 27;
  key *= 0x94d049bb133111ebULL;
  return key ^ (key >> 31);
}

}  // namespace

PostsReport& PostsReport::operator+=(const PostsReport& o) {
  boxes += o.boxes;
  beams_cast += o.beams_cast;
  map_hits += o.map_hits;
  depth_fallbacks += o.depth_fallbacks;
  no_post += o.no_post;
  behind_object += o.behind_object;
  posts_placed += o.posts_placed;
  merged += o.merged;
  weakened += o.weakened;
  removed += o.removed;
  return *this;
}

void Validate(const PostsConfig& c) {
  PostsConfig copy = c;  // the table binds to fields
  CheckSettings(Settings(copy));
  // A post counts at most 255 unsupported views: by then it must be removed
  // or its strength negligible.
  if (c.decay > 0.0 && !(std::pow(1.0 - c.decay, 255) < std::max(c.remove_below, 1e-3))) {
    throw UsageError("--post-decay", "must be 0 (off) or large enough that (1 - decay)^255 is below "
                                     "max(--post-remove-below, 0.001): posts count at most 255 unsupported views");
  }
  if (!(c.depth_tolerance_m > 0.0)) throw UsageError("--depth-tolerance", "must be > 0");
  if (!(c.min_depth_m >= 0.0 && c.min_depth_m < c.max_depth_m)) {
    throw UsageError("--min-depth", "must be >= 0 and below --max-depth");
  }
  Validate(c.influence);
}

namespace {

constexpr int kLatticeBits = 21;
constexpr int64_t kLatticeOffset = int64_t{1} << (kLatticeBits - 1);
constexpr uint64_t kLatticeMask = (uint64_t{1} << kLatticeBits) - 1;
constexpr int kIndexBits = 27;  ///< merge-table entries: index + 1 below 2^27
constexpr uint32_t kIndexMask = (uint32_t{1} << kIndexBits) - 1;
constexpr uint32_t kMaxPosts = kIndexMask - 1;
constexpr uint32_t kMaxFrames = 0xFFFFFFu;
constexpr size_t kTableMinSlots = 64;

int64_t LatticeAxis(uint64_t q, int axis) {  // axis 0 = x (high bits)
  return static_cast<int64_t>((q >> ((2 - axis) * kLatticeBits)) & kLatticeMask) - kLatticeOffset;
}

uint64_t PackLattice(const int64_t (&c)[3]) {
  return (static_cast<uint64_t>(c[0] + kLatticeOffset) << (2 * kLatticeBits)) |
         (static_cast<uint64_t>(c[1] + kLatticeOffset) << kLatticeBits) | static_cast<uint64_t>(c[2] + kLatticeOffset);
}

uint64_t CellHash(const Eigen::Vector3i& cell) { return MixKey(PackCell(cell.x(), cell.y(), cell.z())); }
uint32_t Fingerprint(uint64_t hash) { return static_cast<uint32_t>(hash & 31u) << kIndexBits; }

}  // namespace

uint64_t PackPostPosition(const Eigen::Vector3f& p_W) {
  int64_t c[3];
  for (int a = 0; a < 3; ++a) {
    const double v = std::round(p_W[a] / kPostLatticeM);
    if (!(v >= -kLatticeOffset && v < kLatticeOffset)) {
      std::ostringstream what;
      what << "posts: a post at (" << p_W.x() << ", " << p_W.y() << ", " << p_W.z() << ") m lies outside +-"
           << kPostRangeM << " m of the world origin, the range of stored posts (express the poses in a "
                                "local frame)";
      throw Error(what.str());
    }
    c[a] = static_cast<int64_t>(v);
  }
  return PackLattice(c);
}

Eigen::Vector3f UnpackPostPosition(uint64_t q) {
  return Eigen::Vector3f(static_cast<float>(LatticeAxis(q, 0) * kPostLatticeM),
                         static_cast<float>(LatticeAxis(q, 1) * kPostLatticeM),
                         static_cast<float>(LatticeAxis(q, 2) * kPostLatticeM));
}

Eigen::Vector3f Post::position_W() const { return UnpackPostPosition(position_q); }

PostMap::PostMap(const PostsConfig& config, double voxel_m, std::vector<std::string> labels)
    : config_(config), merge_m_(config.post_merge_m > 0.0 ? config.post_merge_m : voxel_m) {
  Validate(config_);
  if (!(merge_m_ > 0.0) || !std::isfinite(merge_m_)) throw UsageError("--voxel", "must be > 0");
  cells_per_unit_ = kPostLatticeM / merge_m_;
  const double keep = 1.0 - config_.decay;
  for (int m = 0; m < 256; ++m) strength_of_misses_[m] = static_cast<float>(std::pow(keep, m));
  for (const std::string& name : labels) LabelIndex(name);
}

uint16_t PostMap::LabelIndex(const std::string& name) {
  const auto it = label_index_.find(name);
  if (it != label_index_.end()) return it->second;
  if (labels_.size() >= 65535) throw Error("posts: more than 65535 labels");
  const uint16_t index = static_cast<uint16_t>(labels_.size());
  labels_.push_back(name);
  label_index_.emplace(name, index);
  return index;
}

Eigen::Vector3i PostMap::CellOf(uint64_t q) const {
  return Eigen::Vector3i(static_cast<int>(std::floor(LatticeAxis(q, 0) * cells_per_unit_)),
                         static_cast<int>(std::floor(LatticeAxis(q, 1) * cells_per_unit_)),
                         static_cast<int>(std::floor(LatticeAxis(q, 2) * cells_per_unit_)));
}

uint64_t PostMap::HashOf(uint32_t index) const { return CellHash(CellOf(posts_[index].position_q)); }

size_t PostMap::HomeSlot(uint64_t hash) const {
  return static_cast<size_t>((static_cast<unsigned __int128>(hash) * slots_.size()) >> 64);
}

int64_t PostMap::FindMergeTarget(uint64_t q, uint16_t label) const {
  // Sec. IV-E/F: the nearest same-label post strictly closer than merge_m
  // (ties: the lower index). Its cell is one of the 27 around q's cell; cells
  // farther than merge_m from q are skipped.
  if (slots_.empty()) return -1;
  const Eigen::Vector3f p = UnpackPostPosition(q);
  const Eigen::Vector3i cell = CellOf(q);
  const float merge = static_cast<float>(merge_m_), merge2 = merge * merge;
  float gap2[3][3];  // [axis][offset + 1]: squared distance from p to the neighbour cell on that axis
  for (int a = 0; a < 3; ++a) {
    const float lo = p[a] - static_cast<float>(cell[a] * merge_m_);
    const float hi = static_cast<float>((cell[a] + 1) * merge_m_) - p[a];
    gap2[a][0] = lo * lo;
    gap2[a][1] = 0.0f;
    gap2[a][2] = hi * hi;
  }
  int64_t best = -1;
  float best_d2 = merge2;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (gap2[0][dx + 1] + gap2[1][dy + 1] + gap2[2][dz + 1] >= merge2) continue;
        const uint64_t hash = CellHash(cell + Eigen::Vector3i(dx, dy, dz));
        const uint32_t fingerprint = Fingerprint(hash);
        for (size_t slot = HomeSlot(hash);; slot = slot + 1 == slots_.size() ? 0 : slot + 1) {
          const uint32_t entry = slots_[slot];
          if (entry == 0) break;
          if ((entry & ~kIndexMask) != fingerprint) continue;
          const uint32_t i = (entry & kIndexMask) - 1;
          const Post& post = posts_[i];
          if (post.label != label) continue;
          const float d2 = (post.position_W() - p).squaredNorm();
          if (d2 < best_d2 || (d2 == best_d2 && best >= 0 && i < best)) {
            best_d2 = d2;
            best = i;
          }
        }
      }
  return best;
}

void PostMap::TableGrow() {
  // Grow by 1.25 (not 2) so the load stays in 0.6 .. 0.75: 5.3 .. 6.7 bytes per post.
  const size_t n = std::max(kTableMinSlots, slots_.size() + slots_.size() / 4);
  std::vector<uint32_t>(n, 0).swap(slots_);
  slots_used_ = 0;
  for (size_t i = 0; i < posts_.size(); ++i) TableInsert(static_cast<uint32_t>(i));
}

void PostMap::TableInsert(uint32_t index) {
  const uint64_t hash = HashOf(index);
  size_t slot = HomeSlot(hash);
  while (slots_[slot] != 0) slot = slot + 1 == slots_.size() ? 0 : slot + 1;
  slots_[slot] = Fingerprint(hash) | (index + 1);
  ++slots_used_;
}

size_t PostMap::TableFind(uint32_t index) const {
  const uint64_t hash = HashOf(index);
  const uint32_t entry = Fingerprint(hash) | (index + 1);
  size_t slot = HomeSlot(hash);
  while (slots_[slot] != entry) {
    if (slots_[slot] == 0) throw Error("posts: merge table lost post " + std::to_string(index));
    slot = slot + 1 == slots_.size() ? 0 : slot + 1;
  }
  return slot;
}

void PostMap::TableErase(uint32_t index) {
  // Backward-shift deletion: later entries of the probe run move up into the
  // hole unless their home slot lies after the hole.
  const size_t n = slots_.size();
  size_t hole = TableFind(index);
  slots_[hole] = 0;
  --slots_used_;
  for (size_t slot = hole + 1 == n ? 0 : hole + 1; slots_[slot] != 0; slot = slot + 1 == n ? 0 : slot + 1) {
    const uint32_t i = (slots_[slot] & kIndexMask) - 1;
    const size_t home = HomeSlot(HashOf(i));
    // Distance (cyclic) from home to the entry's slot and to the hole.
    const size_t to_slot = (slot + n - home) % n, to_hole = (hole + n - home) % n;
    if (to_hole < to_slot) {
      slots_[hole] = slots_[slot];
      slots_[slot] = 0;
      hole = slot;
    }
  }
}

bool PostMap::AddPost(const Eigen::Vector3f& position_W, uint16_t label, float score, uint32_t frame,
                      const std::vector<std::pair<uint16_t, float>>& alternatives) {
  if (frame > kMaxFrames) throw Error("posts: more than 16.7 M frames");
  const uint64_t q = PackPostPosition(position_W);
  const int64_t best = FindMergeTarget(q, label);
  if (best < 0) {
    if (posts_.size() >= kMaxPosts) throw Error("posts: more than 134 M posts; raise --post-merge");
    if (4 * (slots_used_ + 1) > 3 * slots_.size()) TableGrow();
    Post post;
    post.position_q = q;
    post.score_max = post.score_sum = score;
    post.frame_misses = frame;
    post.label = label;
    const uint32_t index = static_cast<uint32_t>(posts_.size());
    posts_.push_back(post);
    TableInsert(index);
    if (!alternatives.empty()) alternatives_[index] = alternatives;
    return false;
  }
  const uint32_t b = static_cast<uint32_t>(best);
  Post& post = posts_[b];
  const uint64_t old_q = post.position_q;
  if (post.count < 65535) {
    // Running mean on the lattice: round((old * n + new) / (n + 1)) per axis, halves away from 0.
    const double n = post.count;
    int64_t c[3];
    for (int a = 0; a < 3; ++a) {
      c[a] = static_cast<int64_t>(std::round((LatticeAxis(old_q, a) * n + LatticeAxis(q, a)) / (n + 1.0)));
    }
    post.score_sum += score;
    ++post.count;
    if (CellOf(PackLattice(c)) != CellOf(old_q)) {
      TableErase(b);
      post.position_q = PackLattice(c);
      TableInsert(b);
    } else {
      post.position_q = PackLattice(c);
    }
  }
  if (score > post.score_max) {
    post.score_max = score;
    if (alternatives.empty()) {
      alternatives_.erase(b);
    } else {
      alternatives_[b] = alternatives;
    }
  }
  post.frame_misses = frame;  // supported: misses = 0
  return true;
}

void PostMap::RemovePost(uint32_t i) {
  // Swap-remove: the last post moves to index i.
  TableErase(i);
  alternatives_.erase(i);
  const uint32_t last = static_cast<uint32_t>(posts_.size() - 1);
  if (i != last) {
    const size_t slot = TableFind(last);
    slots_[slot] = (slots_[slot] & ~kIndexMask) | (i + 1);
    posts_[i] = posts_[last];
    const auto alt = alternatives_.find(last);
    if (alt != alternatives_.end()) {
      alternatives_[i] = std::move(alt->second);
      alternatives_.erase(last);
    }
  }
  posts_.pop_back();
}

void PostMap::Decay(const RgbdImage& frame, const Eigen::Isometry3d& T_W_C, const Intrinsics& k,
                    const std::vector<BoxDetection>& detections, PostsReport& report) {
  // Sec. IV: a post this frame looks at (inside the image, and the depth
  // there agrees with the post's depth) whose label no detection box covering
  // it supports loses strength; below remove_below it is removed.
  if (config_.decay <= 0.0 || posts_.empty()) return;
  const Eigen::Isometry3f T_C_W = T_W_C.inverse().cast<float>();
  for (size_t n = posts_.size(); n-- > 0;) {
    Post& post = posts_[n];
    const Eigen::Vector3f p_C = T_C_W * post.position_W();
    if (p_C.z() < config_.min_depth_m) continue;
    const double u = k.fx * p_C.x() / p_C.z() + k.cx, v = k.fy * p_C.y() / p_C.z() + k.cy;
    if (u < -0.5 || v < -0.5 || u >= k.width - 0.5 || v >= k.height - 0.5) continue;
    const double z = DepthAt(frame.depth, k, u, v, config_.min_depth_m, config_.max_depth_m);
    if (z <= 0.0 || std::abs(z - p_C.z()) > config_.depth_tolerance_m) continue;
    bool supported = false;
    for (const BoxDetection& d : detections) {
      if (u >= d.x_min && u <= d.x_max && v >= d.y_min && v <= d.y_max) {
        const auto it = label_index_.find(d.label);
        if (it != label_index_.end() && it->second == post.label) {
          supported = true;
          break;
        }
      }
    }
    if (supported) continue;
    ++report.weakened;
    if (post.misses() < 255) post.frame_misses += uint32_t{1} << 24;
    if (Strength(post) < config_.remove_below) {
      RemovePost(static_cast<uint32_t>(n));
      ++report.removed;
    }
  }
}

PostsReport PostMap::AddFrame(const VoxelMap& map_W, const RgbdImage& frame, const Eigen::Isometry3d& T_W_C,
                              const Intrinsics& k, const std::vector<BoxDetection>& detections) {
  PostsReport report;
  if (frame_timestamps_.size() > kMaxFrames) throw Error("posts: more than 16.7 M frames");
  const uint32_t frame_index = static_cast<uint32_t>(frame_timestamps_.size());
  frame_timestamps_.push_back(frame.timestamp);
  // 1. Noise resistance: weaken posts this frame sees without support.
  Decay(frame, T_W_C, k, detections, report);
  // 2. Beam casting (Sec. IV-B): each beam's first occupied voxel, else the
  //    frame's depth at the pixel, becomes a post; 3. merge (Sec. IV-E).
  const Eigen::Vector3d origin_W = T_W_C.translation();
  const Eigen::Isometry3d T_C_W = T_W_C.inverse();
  for (const BoxDetection& d : detections) {
    ++report.boxes;
    const uint16_t label = LabelIndex(d.label);
    std::vector<std::pair<uint16_t, float>> alternatives;
    for (const ScoredLabel& alt : d.alternatives) alternatives.emplace_back(LabelIndex(alt.label), alt.score);
    // The box's beam ends (first hit, else the frame's depth) and their depth in the camera [m].
    std::vector<std::pair<Eigen::Vector3f, double>> ends;
    ends.reserve(static_cast<size_t>(config_.beams) * config_.beams);
    for (const Eigen::Vector2d& uv : BeamPixels(d, config_.beams, config_.box_shrink)) {
      ++report.beams_cast;
      const Eigen::Vector3d ray_C((uv.x() - k.cx) / k.fx, (uv.y() - k.cy) / k.fy, 1.0);
      const int64_t hit = CastBeam(map_W, origin_W, T_W_C.linear() * ray_C, config_.max_range_m);
      Eigen::Vector3f p_W;
      if (hit >= 0) {
        ++report.map_hits;
        p_W = map_W.Position(static_cast<uint32_t>(hit));
      } else {
        const double z = DepthAt(frame.depth, k, uv.x(), uv.y(), config_.min_depth_m, config_.max_depth_m);
        if (z <= 0.0) {
          ++report.no_post;
          continue;
        }
        ++report.depth_fallbacks;
        const double u = std::lround(uv.x()), v = std::lround(uv.y());
        p_W = (T_W_C * Eigen::Vector3d((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z)).cast<float>();
      }
      ends.emplace_back(p_W, (T_C_W * p_W.cast<double>()).z());
    }
    // Ends far behind the box's median end are background seen past the
    // object (between a chair's legs, beside a trash can): no post.
    double max_depth = std::numeric_limits<double>::infinity();
    if (config_.box_depth_gate_m > 0 && !ends.empty()) {
      std::vector<double> depths;
      depths.reserve(ends.size());
      for (const auto& e : ends) depths.push_back(e.second);
      const auto median = depths.begin() + depths.size() / 2;
      std::nth_element(depths.begin(), median, depths.end());
      max_depth = *median + config_.box_depth_gate_m;
    }
    for (const auto& [p_W, depth] : ends) {
      if (depth > max_depth) {
        ++report.behind_object;
        continue;
      }
      if (AddPost(p_W, label, d.score, frame_index, alternatives)) {
        ++report.merged;
      } else {
        ++report.posts_placed;
      }
    }
  }
  total_ += report;
  return report;
}

std::vector<std::pair<uint16_t, float>> PostMap::Alternatives(size_t i) const {
  const auto it = alternatives_.find(static_cast<uint32_t>(i));
  return it == alternatives_.end() ? std::vector<std::pair<uint16_t, float>>{} : it->second;
}

size_t PostMap::MemoryBytes() const {
  // The top-k side table is an unordered_map: about 48 bytes per node.
  size_t bytes = posts_.MemoryBytes() + slots_.capacity() * sizeof(uint32_t) +
                 frame_timestamps_.capacity() * sizeof(double);
  for (const auto& [key, v] : alternatives_) bytes += 48 + v.capacity() * sizeof(v[0]);
  return bytes;
}

InfluencePosts ToInfluencePosts(const PostMap& posts) {
  InfluencePosts out;
  out.positions_W.reserve(posts.size());
  out.labels.reserve(posts.size());
  out.weights.reserve(posts.size());
  for (size_t i = 0; i < posts.size(); ++i) {
    const Post& p = posts.post(i);
    out.positions_W.push_back(p.position_W());
    out.labels.push_back(p.label);
    out.weights.push_back(p.score_mean() * posts.Strength(p));
  }
  return out;
}

Labeling LabelPoints(const std::vector<Eigen::Vector3f>& points_W, const PostMap& posts,
                     const InfluenceConfig& config) {
  return LabelPoints(points_W, ToInfluencePosts(posts), config);
}

}  // namespace semap
