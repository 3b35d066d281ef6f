// The mapping pipeline of `semap map --method posts`: every frame is loaded,
// back-projected, placed in the world frame W and integrated into the voxel
// map; its detector boxes then cast beams into the map and update the posts
// (Sec. IV-B/E/F). After the last frame every map voxel is labeled by post
// influence (Sec. IV-C). Same layout of outputs as the hysteresis method plus
// posts.pcd, posts.csv and cloud.pcd (all voxels, for `semap grid`).
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "semap/atomic_file.hpp"
#include "semap/detections.hpp"
#include "semap/pipeline.hpp"
#include "semap/posts.hpp"

namespace semap {

/// What one frame did.
struct PostsFrameReport {
  double timestamp = 0.0;  ///< [s]
  size_t points = 0;       ///< back-projected points
  size_t voxels = 0;       ///< voxels the frame touched
  PostsReport posts;       ///< beams, hits, fallbacks, merges, decay
  double cloud_ms = 0.0, integrate_ms = 0.0, posts_ms = 0.0;
};

/// The state of a posts-method run: the voxel map and the posts over it.
class PostsMapper {
 public:
  PostsMapper(const Intrinsics& intrinsics, const MapConfig& map_config, const PostsConfig& posts_config);

  /// One frame with its detector boxes; T_W_C places the camera in the world.
  PostsFrameReport ProcessFrame(const RgbdImage& frame, const Eigen::Isometry3d& T_W_C,
                                const std::vector<BoxDetection>& detections);

  const VoxelMap& map() const { return map_; }
  const PostMap& posts() const { return posts_; }

 private:
  Intrinsics intrinsics_;
  MapConfig map_config_;
  VoxelMap map_;
  PostMap posts_;
  ColorCloud points_C_, points_W_;  // reused buffers
  std::vector<uint32_t> touched_;
};

struct PostsMapResult {
  Trajectory poses;                ///< poses used, integrated frames
  int frames_total = 0;            ///< associated color+depth frames
  int frames_integrated = 0;
  int frames_without_pose = 0;     ///< outside the trajectory: skipped
  int unmatched_color = 0;         ///< color images without depth
  int detections_read = 0;
  int detections_unmatched = 0;    ///< rows matching no frame within max_dt
  PostsReport posts;               ///< summed over the frames
  Labeling labeling;               ///< per map voxel (VoxelMap index order)
  double decode_wait_ms = 0.0, cloud_ms = 0.0, integrate_ms = 0.0, posts_ms = 0.0, label_ms = 0.0,
         total_ms = 0.0;
};

/// Runs the posts method over `sequence` with its detections.csv.
PostsMapResult MapSequencePosts(const Sequence& sequence, const std::string& detections_path,
                                const PoseOptions& poses, const MapConfig& map_config,
                                const PostsConfig& posts_config, std::unique_ptr<PostsMapper>& mapper,
                                const std::function<void(int, int)>& progress = {});

/// labels/<label>.pcd/.ply, map.pcd/.ply (labeled voxels, label = line of
/// classes.txt), classes.txt (the posts' labels), poses.txt, posts.pcd,
/// posts.csv, cloud.pcd (all voxels) and summary.json.
void WritePostsMapOutputs(const OutputDir& out, const PostsMapResult& result, const PostsMapper& mapper,
                          const MapConfig& map_config, const PostsConfig& posts_config,
                          const std::string& config_text);

}  // namespace semap
