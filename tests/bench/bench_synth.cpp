// Synthetic renderer speed: ray casting, depth sensor model and ground-truth
// accumulation per frame, without image encoding.
//   build/tests/bench/bench_synth [WIDTH HEIGHT FRAMES THREADS]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "semap/synth/synth.hpp"

int main(int argc, char** argv) {
  using namespace semap;
  const int width = argc > 1 ? std::atoi(argv[1]) : 640;
  const int height = argc > 2 ? std::atoi(argv[2]) : 480;
  const int frames = argc > 3 ? std::atoi(argv[3]) : 63;
  const int threads = argc > 4 ? std::atoi(argv[4]) : 2;
  const SynthScene scene = MakeScene("office");
  const Intrinsics k = SynthIntrinsics(width, height);
  const Trajectory trajectory = MakeTrajectory(scene, "spin", frames);
  GroundTruthSurface surface(0.01);
  std::mt19937_64 rng(1);
  double render_ms = 0, sensor_ms = 0, truth_ms = 0;
  const auto ms_since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  };
  for (const StampedPose& pose : trajectory) {
    auto t = std::chrono::steady_clock::now();
    const RenderedView view = RenderView(scene, k, pose.T_W_C, threads);
    render_ms += ms_since(t);
    t = std::chrono::steady_clock::now();
    const cv::Mat depth = SimulateDepth(view, DepthSensorModel{}, k.depth_scale, rng);
    sensor_ms += ms_since(t);
    t = std::chrono::steady_clock::now();
    surface.Add(view, LabelImage(scene, view), ObjectImage(scene, view), depth, k, pose.T_W_C);
    truth_ms += ms_since(t);
  }
  std::printf("command: %s %d %d %d %d\n", argv[0], width, height, frames, threads);
  std::printf("office spin %dx%d, %d frames, %d render threads (per frame):\n", width, height, frames, threads);
  std::printf("  ray casting    %6.1f ms\n  depth sensor   %6.1f ms\n  ground truth   %6.1f ms\n  total          %6.1f ms\n",
              render_ms / frames, sensor_ms / frames, truth_ms / frames, (render_ms + sensor_ms + truth_ms) / frames);
  std::printf("  ground-truth points: %zu\n", surface.cloud().size());
  return 0;
}
