// Benchmark of post-influence labeling (Sec. IV-C): the cell-list PostIndex
// against brute force, PCL's KdTreeFLANN and PCL's octree radius search, on a
// synthetic room (map points on its walls, floor and furniture; posts on the
// same surfaces). Prints medians of several repetitions, ratios, memory per
// post and the command line.
//
//   bench_influence [--points 1000000] [--posts 100000] [--big-posts 10000000]
//                   [--radius 0.1] [--reps 5] [--queries 100000]
//                   [--post-index both|cells|kdtree]   (full labeling through each index)
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/octree/octree_search.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "semap/mapping/influence.hpp"
#include "semap/mapping/post_kdtree.hpp"
#include "semap/mapping/post_map.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(const std::function<void()>& f) {
  const auto t0 = Clock::now();
  f();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Process CPU time [s] (all threads): unlike wall time it does not grow
// when other jobs share the two cores.
double CpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double g_last_cpu_s = 0.0;  ///< median CPU time of the last MedianOf

double MedianOf(int reps, const std::function<void()>& f) {
  std::vector<double> t, cpu;
  for (int i = 0; i < reps; ++i) {
    const double c0 = CpuSeconds();
    t.push_back(Seconds(f));
    cpu.push_back(CpuSeconds() - c0);
  }
  g_last_cpu_s = Median(cpu);
  return Median(t);
}

// Points on the surfaces of an 8 x 8 x 3 m room with 12 boxes (furniture).
struct Room {
  std::vector<Eigen::Vector3f> boxes_lo, boxes_hi;
  explicit Room(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.5f, 7.0f);
    for (int i = 0; i < 12; ++i) {
      const Eigen::Vector3f lo(u(rng), u(rng), 0.0f);
      boxes_lo.push_back(lo);
      boxes_hi.push_back(lo + Eigen::Vector3f(0.4f + 0.1f * (i % 5), 0.4f + 0.1f * (i % 3), 0.5f + 0.1f * i));
    }
  }
  Eigen::Vector3f Sample(std::mt19937& rng) const {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const float pick = u(rng);
    if (pick < 0.3f) return {8 * u(rng), 8 * u(rng), 0.0f};  // floor
    if (pick < 0.8f) {                                      // walls
      const int wall = static_cast<int>(4 * u(rng)) % 4;
      const float s = 8 * u(rng), z = 3 * u(rng);
      switch (wall) {
        case 0: return {s, 0, z};
        case 1: return {s, 8, z};
        case 2: return {0, s, z};
        default: return {8, s, z};
      }
    }
    const int b = static_cast<int>(12 * u(rng)) % 12;  // box surfaces (top and sides)
    const Eigen::Vector3f lo = boxes_lo[b], hi = boxes_hi[b];
    Eigen::Vector3f p(lo.x() + (hi.x() - lo.x()) * u(rng), lo.y() + (hi.y() - lo.y()) * u(rng),
                      lo.z() + (hi.z() - lo.z()) * u(rng));
    const int face = static_cast<int>(5 * u(rng)) % 5;
    if (face == 0) p.z() = hi.z();
    if (face == 1) p.x() = lo.x();
    if (face == 2) p.x() = hi.x();
    if (face == 3) p.y() = lo.y();
    if (face == 4) p.y() = hi.y();
    return p;
  }
};

// Resident set size of the process [B] (/proc/self/statm).
double ResidentBytes() {
  long pages = 0, resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return static_cast<double>(resident) * 4096.0;
}

// Posts: surface samples jittered by 1 cm, label by 1 m region (20 labels).
semap::InfluencePosts MakePosts(const Room& room, size_t n, std::mt19937& rng) {
  std::normal_distribution<float> jitter(0.0f, 0.01f);
  std::uniform_real_distribution<float> score(0.25f, 1.0f);
  semap::InfluencePosts posts;
  posts.positions_W.reserve(n);
  posts.labels.reserve(n);
  posts.weights.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    Eigen::Vector3f p = room.Sample(rng) + Eigen::Vector3f(jitter(rng), jitter(rng), jitter(rng));
    const int region = static_cast<int>(p.x()) * 7 + static_cast<int>(p.y()) * 3 + static_cast<int>(p.z());
    posts.positions_W.push_back(p);
    posts.labels.push_back(((region % 20) + 20) % 20);
    posts.weights.push_back(score(rng));
  }
  return posts;
}

}  // namespace

int main(int argc, char** argv) {
  size_t n_points = 1000000, n_posts = 100000, n_big = 10000000, n_queries = 100000;
  double radius = 0.1;
  int reps = 5;
  std::string post_index = "both";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    const double v = std::atof(argv[i + 1]);
    if (flag == "--post-index" && (std::string(argv[i + 1]) == "both" || std::string(argv[i + 1]) == "cells" ||
                                   std::string(argv[i + 1]) == "kdtree")) post_index = argv[i + 1];
    else if (flag == "--points") n_points = static_cast<size_t>(v);
    else if (flag == "--posts") n_posts = static_cast<size_t>(v);
    else if (flag == "--big-posts") n_big = static_cast<size_t>(v);
    else if (flag == "--queries") n_queries = static_cast<size_t>(v);
    else if (flag == "--radius") radius = v;
    else if (flag == "--reps") reps = static_cast<int>(v);
    else {
      std::fprintf(stderr, "unknown flag %s\n", argv[i]);
      return 2;
    }
  }
  std::string command;
  for (int i = 0; i < argc; ++i) command += std::string(i ? " " : "") + argv[i];
  std::printf("command: %s\n", command.c_str());
  std::printf("scene: 8x8x3 m room + 12 boxes; %zu map points, %zu posts (20 labels), D = %.3f m, %d reps (median)\n",
              n_points, n_posts, radius, reps);

  std::mt19937 rng(42);
  const Room room(rng);
  std::vector<Eigen::Vector3f> points(n_points);
  for (auto& p : points) p = room.Sample(rng);
  const semap::InfluencePosts posts = MakePosts(room, n_posts, rng);
  semap::InfluenceConfig config;
  config.radius_m = radius;
  config.threads = 2;

  // 1. Cell-list index: build and full labeling (2 threads).
  semap::PostIndex index;
  const double t_build = MedianOf(reps, [&] { index = semap::PostIndex(posts, radius); });
  semap::Labeling labeling;
  const double t_label = MedianOf(reps, [&] { labeling = semap::LabelPoints(points, index, config); });
  const double cpu_label = g_last_cpu_s;
  config.kind = semap::InfluenceKind::kGaussian;
  const double t_label_g = MedianOf(reps, [&] { semap::LabelPoints(points, index, config); });
  config.kind = semap::InfluenceKind::kLinear;
  config.threads = 1;
  const double t_label_1 = MedianOf(reps, [&] { semap::LabelPoints(points, index, config); });
  const double cpu_label_1 = g_last_cpu_s;
  config.threads = 2;
  // Variant: cells of D/2 (5 x 5 x 5 neighbourhood, fewer candidates per point).
  const semap::PostIndex half_index(posts, radius / 2);
  const double t_label_half = MedianOf(reps, [&] { semap::LabelPoints(points, half_index, config); });
  const double cpu_label_half = g_last_cpu_s;
  std::printf("\n[cell list, cell = D/2] label %zu points: %.2f M points/s (2 threads), CPU %.1f ms\n", n_points,
              n_points / t_label_half / 1e6, 1e3 * cpu_label_half);
  std::printf("\n[cell list] build %zu posts: %.1f ms; %zu cells; %.1f bytes/post in the index\n", n_posts,
              1e3 * t_build, index.cells(), static_cast<double>(index.MemoryBytes()) / index.size());
  std::printf("[cell list] label %zu points: linear %.1f ms = %.2f M points/s (2 threads), %.2f M points/s (1 thread); "
              "gaussian %.2f M points/s (2 threads); %zu labeled\n",
              n_points, 1e3 * t_label, n_points / t_label / 1e6, n_points / t_label_1 / 1e6,
              n_points / t_label_g / 1e6, labeling.labeled);
  std::printf("[cell list] CPU time of the labeling (load-independent): %.1f ms with 2 threads, %.1f ms with 1 "
              "thread = %.2f M points/s per core, %.2f M points/s on 2 idle cores; load average %s",
              1e3 * cpu_label, 1e3 * cpu_label_1, n_points / cpu_label_1 / 1e6, 2 * n_points / cpu_label / 1e6,
              [] {
                static char buf[64] = "?\n";
                if (FILE* f = std::fopen("/proc/loadavg", "r")) {
                  if (!std::fgets(buf, sizeof buf, f)) buf[0] = 0;
                  std::fclose(f);
                }
                return buf;
              }());

  // 1b. Full labeling through each index, as LabelPoints(points, posts,
  //     config) runs it in semap map (--post-index): index build + labeling,
  //     2 threads, linear.
  {
    double t_cells = 0, t_kd = 0, t_kd_label = 0;
    semap::Labeling by_cells, by_kd;
    if (post_index != "kdtree") {
      config.index = semap::PostIndexKind::kCells;
      t_cells = MedianOf(reps, [&] { by_cells = semap::LabelPoints(points, posts, config); });
    }
    if (post_index != "cells") {
      config.index = semap::PostIndexKind::kKdTree;
      t_kd = MedianOf(reps, [&] { by_kd = semap::LabelPoints(points, posts, config); });
      const semap::PostKdTree tree(posts);
      t_kd_label = MedianOf(reps, [&] { semap::LabelPoints(points, tree, config); });
      config.index = semap::PostIndexKind::kCells;
    }
    std::printf("\n[--post-index] build + label %zu points over %zu posts (2 threads, median of %d):", n_points,
                n_posts, reps);
    if (t_cells > 0) std::printf(" cells %.1f ms;", 1e3 * t_cells);
    if (t_kd > 0) std::printf(" kdtree %.1f ms (%.1f ms without the build);", 1e3 * t_kd, 1e3 * t_kd_label);
    if (t_cells > 0 && t_kd > 0) {
      std::printf(" kdtree / cells = %.2fx; labels identical: %s", t_kd / t_cells,
                  by_cells.labels == by_kd.labels && by_cells.influence == by_kd.influence ? "yes" : "NO");
    }
    std::printf("\n");
  }

  // 2. Brute force on a subset, checked against the index.
  const size_t n_brute = std::min<size_t>(2000, n_points);
  const std::vector<Eigen::Vector3f> subset(points.begin(), points.begin() + n_brute);
  semap::Labeling brute;
  const double t_brute = Seconds([&] { brute = semap::LabelPointsBruteForce(subset, posts, config); });
  size_t agree = 0;
  for (size_t i = 0; i < n_brute; ++i) agree += brute.labels[i] == labeling.labels[i];
  std::printf("[brute force] %zu points x %zu posts: %.3f M points/s (1 thread); labels agree with the index on "
              "%zu/%zu\n",
              n_brute, n_posts, n_brute / t_brute / 1e6, agree, n_brute);

  // 3. Search only (no influence evaluation), 1 thread, n_queries points:
  //    cell list, PCL KdTreeFLANN (plain radius, returns squared distances),
  //    PCL octree (plain radius).
  const size_t nq = std::min(n_queries, n_points);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : posts.positions_W) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  size_t found_cell = 0, found_kd = 0, found_oct = 0;
  const double t_cell_q = MedianOf(reps, [&] {
    found_cell = 0;
    for (size_t i = 0; i < nq; ++i) found_cell += index.RadiusSearch(points[i], radius).size();
  });
  pcl::KdTreeFLANN<pcl::PointXYZ> kdtree;
  const double t_kd_build = MedianOf(reps, [&] { kdtree.setInputCloud(cloud); });
  std::vector<int> ids;
  std::vector<float> sq_dists;  // KdTreeFLANN returns squared distances
  const double t_kd_q = MedianOf(reps, [&] {
    found_kd = 0;
    for (size_t i = 0; i < nq; ++i) {
      const pcl::PointXYZ q(points[i].x(), points[i].y(), points[i].z());
      found_kd += kdtree.radiusSearch(q, radius, ids, sq_dists);  // plain radius [m]
    }
  });
  pcl::octree::OctreePointCloudSearch<pcl::PointXYZ> octree(radius / 2);
  const double t_oct_build = MedianOf(reps, [&] {
    octree.deleteTree();
    octree.setInputCloud(cloud);
    octree.addPointsFromInputCloud();
  });
  const double t_oct_q = MedianOf(reps, [&] {
    found_oct = 0;
    for (size_t i = 0; i < nq; ++i) {
      const pcl::PointXYZ q(points[i].x(), points[i].y(), points[i].z());
      found_oct += octree.radiusSearch(q, radius, ids, sq_dists);  // plain radius [m]
    }
  });
  const double q_cell = nq / t_cell_q, q_kd = nq / t_kd_q, q_oct = nq / t_oct_q;
  std::printf("\n[search only, 1 thread, %zu queries, %.3f m] neighbours found: cell list %zu, kdtree %zu, octree %zu\n",
              nq, radius, found_cell, found_kd, found_oct);
  std::printf("  cell list     build %7.1f ms  %8.0f k queries/s  1.00x\n", 1e3 * t_build, q_cell / 1e3);
  std::printf("  KdTreeFLANN   build %7.1f ms  %8.0f k queries/s  %.2fx (cell list / kdtree = %.2f)\n",
              1e3 * t_kd_build, q_kd / 1e3, q_kd / q_cell, q_cell / q_kd);
  std::printf("  octree (D/2)  build %7.1f ms  %8.0f k queries/s  %.2fx (cell list / octree = %.2f)\n",
              1e3 * t_oct_build, q_oct / 1e3, q_oct / q_cell, q_cell / q_oct);
  std::printf("  full labeling (search + influence, 2 threads): %.0f k points/s = %.2fx kdtree search-only\n",
              n_points / t_label / 1e3, (n_points / t_label) / q_kd);

  // 4. Index build over n_big posts.
  if (n_big > 0) {
    semap::InfluencePosts big = MakePosts(room, n_big, rng);
    const double t_big = MedianOf(std::min(reps, 3), [&] { semap::PostIndex big_index(big, radius); });
    const double cpu_big = g_last_cpu_s;
    const semap::PostIndex big_index(big, radius);
    std::printf("\n[cell list] build over %zu posts (2 threads): %.2f s wall (median of %d), %.2f s CPU; %s CSR, "
                "index %.1f bytes/post\n",
                n_big, t_big, std::min(reps, 3), cpu_big, big_index.dense() ? "dense" : "sparse",
                static_cast<double>(big_index.MemoryBytes()) / big_index.size());
  }

  // 5. Memory of stored posts (PostMap: 24-byte Post + merge table + chunk slack),
  //    at the default 1 cm merge and, for the 3.2 GB question, n_big posts
  //    at a 1 mm merge (nearly all stored); cross-checked by the RSS growth.
  semap::PostMap post_map(semap::PostsConfig{}, 0.01);
  for (size_t i = 0; i < n_posts; ++i) {
    post_map.AddPost(posts.positions_W[i], static_cast<uint16_t>(posts.labels[i]), posts.weights[i], 0);
  }
  std::printf("\n[post map] sizeof(Post) = %zu bytes; %zu posts stored (of %zu added, 1 cm merge): %.1f bytes/post "
              "including the merge table\n",
              sizeof(semap::Post), post_map.size(), n_posts, post_map.MemoryBytesPerPost());
  if (n_big > 0) {
    const semap::InfluencePosts big = MakePosts(room, n_big, rng);
    semap::PostsConfig fine;
    fine.post_merge_m = 0.001;
    // In random order (the worst case: every insertion a cache miss) and in
    // the order a camera places them: frames of posts from one 0.25 m cube
    // of the room at a time, the cubes in random order.
    std::vector<size_t> coherent(n_big);
    {
      std::vector<uint64_t> cube(n_big);
      for (size_t i = 0; i < n_big; ++i) {
        const Eigen::Vector3f& p = big.positions_W[i];
        const uint64_t key = static_cast<uint64_t>(std::max(0.0f, p.x() + 1) * 4) * 1000000 +
                             static_cast<uint64_t>(std::max(0.0f, p.y() + 1) * 4) * 1000 +
                             static_cast<uint64_t>(std::max(0.0f, p.z() + 1) * 4);
        cube[i] = (key * 0x9E3779B97F4A7C15ull) >> 16;
        coherent[i] = i;
      }
      std::stable_sort(coherent.begin(), coherent.end(), [&](size_t a, size_t b) { return cube[a] < cube[b]; });
    }
    double t_coherent = 0.0;
    size_t coherent_stored = 0;
    {
      semap::PostMap map(fine, 0.01);
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<semap::PostMap::NewPost> batch;
      for (size_t i = 0; i < n_big; i += 1000) {
        batch.clear();
        for (size_t j = i; j < std::min(n_big, i + 1000); ++j) {
          const size_t c = coherent[j];
          batch.push_back({big.positions_W[c], static_cast<uint16_t>(big.labels[c]), big.weights[c], 0, nullptr});
        }
        map.AddPosts(batch);
      }
      t_coherent = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      coherent_stored = map.size();
    }
    // One at a time (AddPost), then as AddFrame adds them: a frame's posts
    // together (AddPosts), in batches of a frame's worth (1000 posts: about
    // a dozen boxes of 9 x 9 beams).
    semap::PostMap one_map(fine, 0.01);
    const auto t_one0 = std::chrono::steady_clock::now();
    for (size_t i = 0; i < n_big; ++i) {
      one_map.AddPost(big.positions_W[i], static_cast<uint16_t>(big.labels[i]), big.weights[i], 0);
    }
    const double t_one = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_one0).count();
    const size_t kFramePosts = 1000;
    const double rss_before = ResidentBytes();
    const auto t0 = std::chrono::steady_clock::now();
    semap::PostMap big_map(fine, 0.01);
    std::vector<semap::PostMap::NewPost> batch;
    batch.reserve(kFramePosts);
    for (size_t i = 0; i < n_big; i += kFramePosts) {
      batch.clear();
      for (size_t j = i; j < std::min(n_big, i + kFramePosts); ++j) {
        batch.push_back({big.positions_W[j], static_cast<uint16_t>(big.labels[j]), big.weights[j], 0, nullptr});
      }
      big_map.AddPosts(batch);
    }
    const double t_add = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double rss_growth = ResidentBytes() - rss_before;
    std::printf("[post map] %zu posts stored (of %zu added, 1 mm merge) in random order, %zu per AddPosts call (a "
                "frame's), in %.2f s (%.2f M posts/s, 1 thread): %.1f bytes/post counted, %.1f bytes/post RSS "
                "growth\n",
                big_map.size(), n_big, kFramePosts, t_add, n_big / t_add / 1e6, big_map.MemoryBytesPerPost(),
                rss_growth / big_map.size());
    std::printf("[post map] the same posts one AddPost call each: %zu stored in %.2f s (%.2f M posts/s, 1 thread; "
                "AddPosts is %.2fx faster)\n",
                one_map.size(), t_one, n_big / t_one / 1e6, t_one / t_add);
    {
      std::vector<semap::Post> a, b;
      one_map.ForEachPost([&](const semap::Post& p, const semap::PostAlternatives&) { a.push_back(p); });
      big_map.ForEachPost([&](const semap::Post& p, const semap::PostAlternatives&) { b.push_back(p); });
      const bool same = a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](const auto& x, const auto& y) {
                          return x.position_q == y.position_q && x.label == y.label && x.count == y.count &&
                                 x.score_sum == y.score_sum;
                        });
      std::printf("[post map] AddPosts and AddPost store the same posts in the same order: %s\n", same ? "yes" : "NO");
    }
    std::printf("[post map] the same posts in camera order (0.25 m cubes one after another): %zu stored in %.2f s "
                "(%.2f M posts/s, 1 thread)\n",
                coherent_stored, t_coherent, n_big / t_coherent / 1e6);
    // Per-frame cost of post decay: one 640x480 frame from the room centre
    // looking along +x (a quarter of the room in view), no detections, depth
    // 20 m (so no post is weakened and the map is unchanged).
    semap::RgbdImage frame;
    frame.depth = cv::Mat(480, 640, CV_16UC1, cv::Scalar(60000));
    semap::Intrinsics k;
    k.depth_scale = 3000.0;
    Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
    T_W_C.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // camera z = world x, camera y = world -z
    T_W_C.translation() = Eigen::Vector3d(4.0, 4.0, 1.5);
    const semap::VoxelMap empty_map(0.01);
    semap::PostsReport decay;
    const double t_decay = MedianOf(std::min(reps, 3), [&] { decay = big_map.AddFrame(empty_map, frame, T_W_C, k, {}); });
    // The same projection test on every post (what a decay pass without
    // regions costs): counts the posts in view, as a check.
    const Eigen::Isometry3f T_C_W = T_W_C.inverse().cast<float>();
    size_t in_view = 0;
    const double t_all = MedianOf(std::min(reps, 3), [&] {
      in_view = 0;
      big_map.ForEachPost([&](const semap::Post& post, const semap::PostAlternatives&) {
        const Eigen::Vector3f p_C = T_C_W * post.position_W();
        if (p_C.z() < 0.1f) return;
        const double u = k.fx * p_C.x() / p_C.z() + k.cx, v = k.fy * p_C.y() / p_C.z() + k.cy;
        in_view += u >= -0.5 && v >= -0.5 && u < k.width - 0.5 && v < k.height - 0.5;
      });
    });
    std::printf("[post map] decay pass: %.1f ms per frame; %lld of %zu posts visited (the regions in view; %zu "
                "project into the image); projecting every post instead: %.1f ms (%.2fx)\n",
                1e3 * t_decay, static_cast<long long>(decay.decay_visited), big_map.size(), in_view, 1e3 * t_all,
                t_all / t_decay);
  }
  return 0;
}
