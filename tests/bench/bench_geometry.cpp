// Benchmark of the objects step's geometry on a finished map (the work that
// `semap map --method posts` does after its last frame, beside the posts'
// labeling): the map's cells, the dominant planes, the segments off the
// planes, each on one thread, medians over the runs. Baseline in the same
// run: the segments' components found with their own hash table of cells
// (ConnectedComponents on the map), as every plane's pieces were before the
// map's cells were found once; both must give the same components.
//   build/tests/bench/bench_geometry OUT_DIR [--reps N]
// OUT_DIR is a `semap map` output directory (its cloud.pcd is the map).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "semap/base/error.hpp"
#include "semap/mapping/saved_map.hpp"
#include "semap/objects/dominant_planes.hpp"
#include "semap/objects/objects_step.hpp"
#include "semap/objects/voxel_components.hpp"

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

double Best(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()); }

template <typename F>
double TimeMs(F&& f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_geometry OUT_DIR [--reps N]\n");
    return 2;
  }
  int reps = 5;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--reps") == 0) reps = std::max(1, std::atoi(argv[i + 1]));
  }
  try {
    const semap::SavedMap saved = semap::ReadSavedMap(argv[1]);
    const semap::VoxelMap& map = saved.map;
    const semap::ObjectsStepConfig config;
    std::vector<double> cells_ms, planes_ms, segments_ms, hashed_ms, whole_ms;
    size_t cells_found = 0, planes_found = 0, segments_found = 0;
    bool same = true;
    for (int rep = 0; rep < reps; ++rep) {
      semap::VoxelCells cells;
      cells_ms.push_back(TimeMs([&] { cells = semap::FindVoxelCells(map, config.planes.cell_voxels); }));
      semap::DominantPlanes planes;
      planes_ms.push_back(TimeMs([&] { planes = semap::FindDominantPlanes(map, cells, config.planes); }));
      std::vector<uint8_t> off(map.size());
      for (uint32_t i = 0; i < map.size(); ++i) off[i] = planes.plane_of[i] < 0;
      semap::VoxelComponents segments, hashed;
      segments_ms.push_back(TimeMs([&] { segments = semap::ConnectedComponents(cells, off); }));
      hashed_ms.push_back(TimeMs([&] { hashed = semap::ConnectedComponents(map, off, config.segment_cell_voxels); }));
      same = same && segments.component_of == hashed.component_of && segments.sizes == hashed.sizes;
      whole_ms.push_back(TimeMs([&] { (void)semap::FindMapGeometry(map, config); }));
      cells_found = cells.count(), planes_found = planes.planes.size(), segments_found = segments.count();
    }
    const double mvoxels = static_cast<double>(map.size()) / 1e6;
    std::printf("[geometry] %s: %zu voxels, %zu cells of %d^3 voxels, %zu dominant planes, %zu segments; "
                "medians of %d runs, 1 thread (RANSAC on a second)\n",
                argv[1], map.size(), cells_found, config.planes.cell_voxels, planes_found, segments_found, reps);
    std::printf("  cells     %7.1f ms (best %.1f)\n", Median(cells_ms), Best(cells_ms));
    std::printf("  planes    %7.1f ms (best %.1f)\n", Median(planes_ms), Best(planes_ms));
    std::printf("  segments  %7.1f ms on the map's cells; %.1f ms with their own hash table (%.2fx); same: %s\n",
                Median(segments_ms), Median(hashed_ms), Median(hashed_ms) / std::max(1e-9, Median(segments_ms)),
                same ? "yes" : "NO");
    std::printf("  geometry  %7.1f ms in all (FindMapGeometry; best %.1f), %.1f ms per million voxels\n",
                Median(whole_ms), Best(whole_ms), Median(whole_ms) / std::max(1e-9, mvoxels));
    return same ? 0 : 1;
  } catch (const semap::Error& e) {
    std::fprintf(stderr, "bench_geometry: %s\n", e.what());
    return 1;
  }
}
