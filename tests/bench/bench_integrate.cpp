// Benchmark of voxel integration: each frame of a sequence (ground-truth
// poses), back-projected once beforehand, inserted into semap's VoxelMap as
// `semap map` does (the map grows over the sequence), against two baselines
// on the same clouds: a flat open-addressing hash of voxel accumulators (one
// table, linear probing, grown by doubling) and PCL's VoxelGrid filter on the
// frame alone (which keeps no map). One core; times are the thread's CPU
// time, which other jobs on the machine do not inflate. Prints medians over
// the frames of the median run, the ratios and the command.
//
//   bench_integrate SEQ_DIR [--frames N] [--reps R] [--voxel 0.01] [--baselines 1|0]
#include <pcl/filters/voxel_grid.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <sys/resource.h>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "semap/base/cell_key.hpp"
#include "semap/io/rgbd.hpp"
#include "semap/io/sequence.hpp"
#include "semap/io/trajectory.hpp"
#include "semap/mapping/voxel_map.hpp"

namespace {

/// CPU time of the calling thread [ms].
double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * ts.tv_sec + 1e-6 * ts.tv_nsec;
}

/// Kernel (system) CPU time of the calling thread [ms]: here, the page
/// faults that give a growing map its new memory.
double ThreadKernelMs() {
  rusage usage;
  getrusage(RUSAGE_THREAD, &usage);
  return 1e3 * usage.ru_stime.tv_sec + 1e-3 * usage.ru_stime.tv_usec;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The baseline hash: voxel key -> accumulator, open addressing with linear
// probing over 64-bit packed keys, load <= 1/2, grown by doubling.
class FlatVoxelHash {
 public:
  explicit FlatVoxelHash(double voxel_m) : inv_voxel_(static_cast<float>(1.0 / voxel_m)) { Resize(1 << 16); }
  size_t size() const { return size_; }
  void Insert(const semap::ColorCloud& cloud) {
    for (const auto& p : cloud.points) {
      const uint64_t key = Key(p.x, p.y, p.z);
      if (2 * (size_ + 1) > keys_.size()) Resize(2 * keys_.size());
      size_t i = Hash(key) & (keys_.size() - 1);
      while (keys_[i] != key && keys_[i] != kEmpty) i = (i + 1) & (keys_.size() - 1);
      if (keys_[i] == kEmpty) {
        keys_[i] = key;
        ++size_;
      }
      Cell& c = cells_[i];
      c.sum[0] += p.x, c.sum[1] += p.y, c.sum[2] += p.z;
      c.rgb[0] += p.r, c.rgb[1] += p.g, c.rgb[2] += p.b;
      ++c.count;
    }
  }

 private:
  static constexpr uint64_t kEmpty = ~uint64_t{0};
  struct Cell {
    float sum[3] = {0, 0, 0}, rgb[3] = {0, 0, 0};
    uint32_t count = 0;
  };
  uint64_t Key(float x, float y, float z) const {
    const auto axis = [&](float v) { return static_cast<int64_t>(std::floor(v * inv_voxel_)); };
    return semap::PackCell(axis(x), axis(y), axis(z));
  }
  static uint64_t Hash(uint64_t k) { return semap::MixBits(k); }
  void Resize(size_t n) {
    std::vector<uint64_t> old_keys(n, kEmpty);
    std::vector<Cell> old_cells(n);
    old_keys.swap(keys_);
    old_cells.swap(cells_);
    for (size_t j = 0; j < old_keys.size(); ++j) {
      if (old_keys[j] == kEmpty) continue;
      size_t i = Hash(old_keys[j]) & (n - 1);
      while (keys_[i] != kEmpty) i = (i + 1) & (n - 1);
      keys_[i] = old_keys[j];
      cells_[i] = old_cells[j];
    }
  }
  float inv_voxel_;
  size_t size_ = 0;
  std::vector<uint64_t> keys_;
  std::vector<Cell> cells_;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_integrate SEQ_DIR [--frames N] [--reps R] [--voxel V]\n");
    return 2;
  }
  const std::string dir = argv[1];
  int max_frames = 63, reps = 3, baselines = 1;
  double voxel_m = 0.01;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--frames")) max_frames = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--reps")) reps = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--voxel")) voxel_m = std::atof(argv[i + 1]);
    if (!std::strcmp(argv[i], "--baselines")) baselines = std::atoi(argv[i + 1]);
  }
  const semap::Sequence sequence = semap::OpenSequence(dir);
  if (!sequence.groundtruth) {
    std::fprintf(stderr, "bench_integrate: %s has no ground-truth poses\n", dir.c_str());
    return 1;
  }
  // 1. Back-project every frame once (timed apart: `semap map` does it on
  //    the decoding thread, before the integration).
  std::vector<semap::WorldCloud> clouds;
  std::vector<double> backproject_ms;
  for (const semap::FrameEntry& entry : sequence.frames) {
    if (static_cast<int>(clouds.size()) >= max_frames) break;
    const auto T_W_C = semap::InterpolatePose(*sequence.groundtruth, entry.timestamp);
    if (!T_W_C) continue;
    const semap::RgbdImage frame = semap::LoadRgbd(entry, sequence.intrinsics);
    clouds.emplace_back();
    // The clouds of `semap map` come from a pool: the first pass fills this
    // one's memory, the timed ones reuse it.
    for (int r = 0; r <= reps; ++r) {
      const double t0 = ThreadCpuMs();
      semap::BackProjectToWorld(frame.depth, frame.color, sequence.intrinsics, semap::BackProjectConfig{},
                                T_W_C->cast<float>(), clouds.back());
      if (r > 0) backproject_ms.push_back(ThreadCpuMs() - t0);
    }
  }
  size_t points = 0;
  for (const auto& c : clouds) points += c.points_W.size();
  const double mean_points = static_cast<double>(points) / std::max<size_t>(1, clouds.size());

  // 2. Per-frame times over the sequence, each method; the run with the
  //    median total is reported.
  struct Result {
    double median_ms = 0, mean_ms = 0, mean_kernel_ms = 0;
    size_t final_size = 0;
  };
  const auto per_frame = [&](auto&& make, auto&& insert) {
    std::vector<std::vector<double>> runs;
    std::vector<double> totals, kernel_totals;
    size_t final_size = 0;
    for (int r = 0; r < reps; ++r) {
      auto state = make();
      std::vector<double> ms;
      double kernel = 0;
      for (const auto& c : clouds) {
        const double t0 = ThreadCpuMs(), k0 = ThreadKernelMs();
        final_size = insert(state, c);
        ms.push_back(ThreadCpuMs() - t0);
        kernel += ThreadKernelMs() - k0;
      }
      double total = 0;
      for (double m : ms) total += m;
      totals.push_back(total);
      kernel_totals.push_back(kernel);
      runs.push_back(ms);
    }
    const size_t median_run = std::min_element(totals.begin(), totals.end(),
                                               [&](double a, double b) {
                                                 return std::abs(a - Median(totals)) < std::abs(b - Median(totals));
                                               }) - totals.begin();
    const double frames = static_cast<double>(std::max<size_t>(1, clouds.size()));
    return Result{Median(runs[median_run]), totals[median_run] / frames, kernel_totals[median_run] / frames,
                  final_size};
  };
  std::vector<uint32_t> touched;
  size_t map_bytes = 0;
  const auto semap_result = per_frame([&] { return semap::VoxelMap(voxel_m); },
                                      [&](semap::VoxelMap& map, const semap::WorldCloud& c) {
                                        map.Insert(c.points_W, &touched);
                                        map_bytes = map.MemoryBytes();
                                        return map.size();
                                      });
  std::string command;
  for (int i = 0; i < argc; ++i) command += std::string(i ? " " : "") + argv[i];
  std::printf("command: %s\n", command.c_str());
  std::printf("frames=%zu size=%dx%d points_per_frame=%.0f voxel=%.3f m, one core, median CPU ms per frame of the "
              "median of %d runs\n",
              clouds.size(), sequence.intrinsics.width, sequence.intrinsics.height, mean_points, voxel_m, reps);
  const auto print = [](const char* name, const Result& r) {
    std::printf("%-24s %6.2f ms/frame  (mean %.2f, of which kernel %.2f: page faults)", name, r.median_ms, r.mean_ms,
                r.mean_kernel_ms);
  };
  std::printf("%-24s %6.2f ms/frame  (median of %zu, BackProjectToWorld into a reused cloud)\n",
              "back-projection", Median(backproject_ms), backproject_ms.size());
  print("semap VoxelMap::Insert", semap_result);
  std::printf("  (map of %zu voxels at the end, %.1f MB)\n", semap_result.final_size, map_bytes / 1e6);
  if (!baselines) return 0;
  const auto flat_result = per_frame([&] { return FlatVoxelHash(voxel_m); },
                                     [&](FlatVoxelHash& hash, const semap::WorldCloud& c) {
                                       hash.Insert(c.points_W);
                                       return hash.size();
                                     });
  // PCL's filter takes a shared pointer: the copies are made before timing.
  std::vector<semap::ColorCloud::ConstPtr> shared;
  for (const auto& c : clouds) shared.push_back(c.points_W.makeShared());
  semap::ColorCloud filtered;
  const auto pcl_result = per_frame([&] { return 0; },
                                    [&](int&, const semap::WorldCloud& c) {
                                      pcl::VoxelGrid<pcl::PointXYZRGB> grid;
                                      grid.setInputCloud(shared[static_cast<size_t>(&c - clouds.data())]);
                                      grid.setLeafSize(voxel_m, voxel_m, voxel_m);
                                      grid.filter(filtered);
                                      return filtered.size();
                                    });
  print("flat open-addressing", flat_result);
  std::printf("  (%zu voxels)  semap is %.2fx faster\n", flat_result.final_size,
              flat_result.median_ms / semap_result.median_ms);
  print("PCL VoxelGrid (frame)", pcl_result);
  std::printf("  (%zu voxels in the last frame)  semap is %.2fx faster\n", pcl_result.final_size,
              pcl_result.median_ms / semap_result.median_ms);
  return 0;
}
