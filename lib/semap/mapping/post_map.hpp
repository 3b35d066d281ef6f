// The post store of the posts method (Sec. IV-B, IV-E, IV-F of "An Efficient
// Probability-Based Method of Fusing Mapping Data with Neural Network Object
// Detection Labels"): every detector box casts beams (beam.hpp) from the
// camera centre into the voxel map of the world frame W; the first occupied
// voxel becomes a post (position, label, score), unless it lies far behind
// the box's other beams (the background). Same-label posts closer than
// post_merge_m are merged; posts that later frames see without a supporting
// detection are weakened and removed. Distances in metres, poses T_W_C
// camera-to-world, pixels as in camera.hpp.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "semap/io/detections.hpp"
#include "semap/io/rgbd.hpp"
#include "semap/mapping/detection_footprints.hpp"
#include "semap/mapping/influence.hpp"
#include "semap/mapping/post_store.hpp"
#include "semap/mapping/voxel_map.hpp"

namespace semap {

struct PostsConfig {
  // Defaults chosen on the synth spin and walk scenes (README table).
  int beams = 9;                 ///< K: a K x K grid of beams per box (1 = the box centre)
  double box_shrink = 0.1;       ///< share of the box width/height trimmed on each side for K > 1 [0, 0.5)
  double max_range_m = 8.0;      ///< beam walk length before falling back to the frame's depth [m]
  double post_merge_m = 0.0;     ///< same-label posts closer than this merge; 0 = one map voxel [m]
  double decay = 0.8;            ///< strength lost per unsupported observation (0 = keep all) [0, 1]
  double remove_below = 0.25;    ///< a post whose strength falls below this is removed [0, 1]
  double depth_tolerance_m = 0.05;  ///< |depth - post depth| for "the surface is there" [m]
  /// A beam whose end lies more than this behind the median end of its
  /// box's beams (depth along the camera axis) hit the background past the
  /// object and places no post; 0 = every beam. Chosen on the office and
  /// open-office walks (scripts/bench_objects.sh) [m]
  double box_depth_gate_m = 0.6;
  double min_depth_m = 0.1;      ///< depth readings used by fallback and decay [m]
  double max_depth_m = 8.0;      ///< [m]
  /// A map voxel takes a label only when at least this many depth samples
  /// fell into it at 640 x 480 (scaled linearly with the image's side, at
  /// least 1): far depth noise scatters single samples off the surfaces;
  /// 0 = every voxel [samples]
  double min_voxel_samples = 3.0;
  /// Labeling of map points (Sec. IV-C): D = 0.1 m, linear, eps = 200/m^2,
  /// no score weighting, min_influence 0.3, 2 threads.
  InfluenceConfig influence{0.1, InfluenceKind::kLinear, 200.0, false, 0.3, 2};
};

/// Throws UsageError naming the flag (--beams, --box-shrink, --max-range,
/// --post-merge, --post-decay, ...). Also validates `influence`.
void Validate(const PostsConfig& config);

/// Counts of one AddFrame call or, summed, of a sequence.
struct PostsReport {
  int64_t boxes = 0;          ///< detections processed
  int64_t beams_cast = 0;
  int64_t map_hits = 0;       ///< beams that hit an occupied voxel within max_range_m
  int64_t depth_fallbacks = 0;///< beams placed by the frame's own depth
  int64_t no_post = 0;        ///< beams with neither a hit nor valid depth
  int64_t behind_object = 0;  ///< beams ending behind their box's object (box_depth_gate_m)
  int64_t posts_placed = 0;   ///< new posts
  int64_t merged = 0;         ///< beams merged into an existing post
  int64_t weakened = 0;       ///< unsupported observations of a post
  int64_t decay_visited = 0;  ///< posts the decay pass projected (those of the regions in view)
  int64_t removed = 0;        ///< posts removed by decay
  PostsReport& operator+=(const PostsReport& o);
};


class PostMap {
 public:
  /// `voxel_m` is the map's voxel (default merge distance). `labels` may fix
  /// the first label indices; new detection labels are appended.
  PostMap(const PostsConfig& config, double voxel_m, std::vector<std::string> labels = {});

  /// One frame (after the frame's cloud is in `map_W`): decay of existing posts
  /// this frame observes without support, then beam casting and merging of the
  /// frame's detections.
  PostsReport AddFrame(const VoxelMap& map_W, const RgbdImage& frame, const Eigen::Isometry3d& T_W_C,
                       const Intrinsics& intrinsics, const std::vector<BoxDetection>& detections);

  size_t size() const { return store_.size(); }
  const std::vector<std::string>& labels() const { return labels_; }
  /// 1 when supported, (1 - decay) per unsupported view since.
  float Strength(const Post& post) const { return strength_of_misses_[post.misses()]; }
  /// Timestamp [s] of the frame a post names (0 for a frame AddFrame never saw).
  double FrameTimestamp(const Post& post) const {
    return post.frame() < frame_timestamps_.size() ? frame_timestamps_[post.frame()] : 0.0;
  }
  /// Calls f(post, alternatives) for every post, always in the same order
  /// for the same sequence of calls (region by region; alternatives: the
  /// top-k (label index, score) of the best detection merged into it).
  template <typename F>
  void ForEachPost(F&& f) const {
    store_.ForEach(f);
  }
  /// Each box's beam ends that placed or merged a post, box by box in the
  /// order AddFrame saw them.
  const DetectionFootprints& footprints() const { return footprints_; }
  const PostsConfig& config() const { return config_; }
  const PostsReport& total() const { return total_; }
  /// Bytes held by the map: posts, merge tables, alternatives, frame table [B].
  size_t MemoryBytes() const;
  double MemoryBytesPerPost() const { return size() == 0 ? 0.0 : static_cast<double>(MemoryBytes()) / size(); }

  /// Adds one post (a beam's result) and merges it; returns true when merged.
  /// `frame` < 2^24. Public for tests and tools.
  bool AddPost(const Eigen::Vector3f& position_W, uint16_t label, float score, uint32_t frame,
               const PostAlternatives& alternatives = {});
  /// A post for AddPosts.
  struct NewPost {
    Eigen::Vector3f position_W = Eigen::Vector3f::Zero();
    uint16_t label = 0;
    float score = 0.0f;
    uint32_t frame = 0;
    const PostAlternatives* alternatives = nullptr;  ///< nullptr = none
  };
  /// AddPost for each post in order, with the same merges and the same
  /// store, faster: each post's merge cells are found and prefetched a few
  /// posts before its turn. Returns how many merged. On Error, a prefix of
  /// the posts (those before the failing one, or fewer) has been added.
  size_t AddPosts(const std::vector<NewPost>& posts);
  /// Label index of `name`, added when new.
  uint16_t LabelIndex(const std::string& name);

 private:
  bool AddPlanned(const PostStore::MergePlan& plan, float score, uint32_t frame,
                  const PostAlternatives& alternatives);
  void Decay(const RgbdImage& frame, const Eigen::Isometry3d& T_W_C, const Intrinsics& intrinsics,
             const std::vector<BoxDetection>& detections, PostsReport& report);

  PostsConfig config_;
  float strength_of_misses_[256];
  PostStore store_;
  std::vector<std::string> labels_;
  std::unordered_map<std::string, uint16_t> label_index_;
  std::vector<double> frame_timestamps_;
  DetectionFootprints footprints_;
  PostsReport total_;
};

/// Posts as influence sources: weight = mean score x strength.
InfluencePosts ToInfluencePosts(const PostMap& posts);

}  // namespace semap
