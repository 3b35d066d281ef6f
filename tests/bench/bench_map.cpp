// Benchmark of the hysteresis mapping pipeline with given poses (the work of
// `semap map --poses groundtruth`, outputs excluded): frames/s including image
// decoding, and the peak memory of the first run (the process's high-water
// mark when it ends; with --reps > 1 the process's peak over all runs is
// printed beside it). Run one sequence per process so that the peak RSS
// belongs to that sequence alone:
//   build/tests/bench/bench_map SEQ_DIR [--reps N] [--stride S] [--voxel V] [--noise-merge SIGMAS]
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "semap/mapping/pipeline.hpp"
#include "semap/io/rgbd.hpp"

namespace {

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // ru_maxrss is in KiB on Linux
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_map SEQ_DIR [--reps N] [--stride S] [--voxel V] [--noise-merge SIGMAS]\n");
    return 2;
  }
  const std::string dir = argv[1];
  int reps = 5;
  semap::MapConfig config;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--reps")) reps = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--stride")) config.cloud.stride = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--voxel")) config.voxel_m = std::atof(argv[i + 1]);
    if (!std::strcmp(argv[i], "--noise-merge")) config.noise_merge_sigmas = std::atof(argv[i + 1]);
  }
  const semap::Sequence sequence = semap::OpenSequence(dir);
  const int frames = static_cast<int>(sequence.frames.size());

  // Decoding alone, on one core, for reference.
  auto start = std::chrono::steady_clock::now();
  const int decode_frames = std::min(frames, 60);
  for (int i = 0; i < decode_frames; ++i) semap::LoadRgbd(sequence.frames[i], sequence.intrinsics);
  const double decode_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() / decode_frames;

  std::vector<double> fps, integrate_ms, labels_ms;
  size_t voxels = 0;
  double first_run_peak_mb = 0.0;  // later runs reuse memory the allocator kept, so only the first is one run's peak
  for (int r = 0; r < reps; ++r) {
    semap::PoseConfig poses;
    poses.source = "groundtruth";
    semap::MapInputs inputs;
    inputs.labels_path = dir + "/labels.csv";
    start = std::chrono::steady_clock::now();
    const semap::MapRun run = semap::MapSequence(sequence, inputs, poses, config);
    const semap::MapResult& result = run.result;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    fps.push_back(result.frames_integrated / s);
    integrate_ms.push_back((result.time.cloud_ms + result.time.integrate_ms) / result.frames_integrated);
    labels_ms.push_back(result.time.labels_ms / result.frames_integrated);
    voxels = run.mapper.map().size();
    if (r == 0) first_run_peak_mb = PeakRssMb();
  }
  std::printf("command: bench_map %s --reps %d --stride %d --voxel %g --noise-merge %g\n", dir.c_str(), reps,
              config.cloud.stride, config.voxel_m, config.noise_merge_sigmas);
  std::printf("frames=%d size=%dx%d voxels=%zu\n", frames, sequence.intrinsics.width, sequence.intrinsics.height,
              voxels);
  std::printf("decode_only_ms_per_frame=%.2f (one core)\n", decode_ms);
  std::printf("cloud+integrate_ms_per_frame=%.2f labels_ms_per_frame=%.2f (median)\n", Median(integrate_ms),
              Median(labels_ms));
  std::printf("frames_per_s_median=%.1f min=%.1f max=%.1f over %d runs\n", Median(fps),
              *std::min_element(fps.begin(), fps.end()), *std::max_element(fps.begin(), fps.end()), reps);
  std::printf("peak_rss_mb=%.1f (the first run) all_runs=%.1f\n", first_run_peak_mb, PeakRssMb());
  return 0;
}
