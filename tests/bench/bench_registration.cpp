// Registration benchmark: ATE, RPE, time per frame and failed frames of every
// --icp method on the real sequences and on a synthetic walk, with the same
// settings. Prints the exact command first, then one table. PCL methods are
// slow, so they (and a projective run for comparison) use the first
// --pcl-frames frames; the projective method also runs on the whole sequence.
//
//   bench_registration [--data DIR] [--pcl-frames N] [--methods a,b,...]
//                      [--voxel M] [--synth-frames N] [--sequences a,b,...]
//                      [--repeat N] [--pcl-repeat N]   (timing runs; per-frame median)
//                      [--noise-exponent E] [--photometric-scale M]   (projective settings)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "../support/synthetic_scene.hpp"
#include "semap/registration/tracker.hpp"
#include "semap/io/rgbd.hpp"
#include "semap/io/sequence.hpp"
#include "semap/eval/trajectory_eval.hpp"

namespace {

using semap::IcpMethod;

struct Frames {
  std::string name;
  semap::Intrinsics intrinsics;
  std::vector<double> timestamps;
  std::vector<cv::Mat> depth;
  std::vector<cv::Mat> color;  // registered to depth; empty for the synthetic walk
  semap::Trajectory groundtruth;
  double decode_ms = 0;  // mean LoadRgbd time per frame (color + depth)
};

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

Frames LoadSequence(const std::string& dir, const std::string& name) {
  const semap::Sequence seq = semap::OpenSequence(dir);
  Frames f;
  f.name = name;
  f.intrinsics = seq.intrinsics;
  const auto start = std::chrono::steady_clock::now();
  for (const auto& entry : seq.frames) {
    const semap::RgbdImage image = semap::LoadRgbd(entry, seq.intrinsics);
    f.timestamps.push_back(entry.timestamp);
    f.depth.push_back(image.depth);
    f.color.push_back(image.color);
  }
  f.decode_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() /
                std::max<size_t>(1, seq.frames.size());
  if (seq.groundtruth) f.groundtruth = *seq.groundtruth;
  return f;
}

// A walk through the synthetic room: forward and back with a sway and a
// slow turn, 30 Hz, noisy depth with holes.
Frames SynthWalk(int frames) {
  Frames f;
  f.name = "synth-walk";
  const semap::testing::SyntheticScene scene = semap::testing::FurnishedRoom();
  for (int i = 0; i < frames; ++i) {
    const double t = i / 30.0;
    const Eigen::Vector3d position(0.4 * std::sin(0.5 * t), 0.05 * std::sin(1.3 * t), -0.6 + 0.15 * t);
    const Eigen::Isometry3d T_W_C = semap::testing::CameraPose(position, 0.25 * std::sin(0.4 * t), 0.05 * std::sin(0.7 * t));
    f.timestamps.push_back(t);
    f.depth.push_back(semap::testing::RenderDepth(scene, f.intrinsics, T_W_C, 0.0015, 0.02, 100 + i));
    f.groundtruth.push_back({t, T_W_C});
  }
  return f;
}

struct Row {
  std::string sequence, method, note;
  int frames = 0, failed = 0;
  double ate_cm = 0, rpe_cm_s = 0, rpe_deg_s = 0, ms = 0, cpu_ms = 0, iterations = 0;
  int rpe_pairs = 0;
};

// Runs the sequence `repeat` times (results are deterministic) and keeps,
// per frame, the median time: other processes on the 2 shared cores then
// inflate the figure less.
Row Run(const Frames& f, IcpMethod method, int max_frames, int repeat, const semap::RegistrationConfig& base) {
  semap::RegistrationConfig config = base;
  config.method = method;
  Row row;
  row.sequence = f.name;
  row.method = semap::ToString(method);
  const int n = std::min<int>(max_frames, static_cast<int>(f.depth.size()));
  std::vector<std::vector<double>> wall_runs(n), cpu_runs(n);
  semap::Trajectory est;
  for (int k = 0; k < repeat; ++k) {
    semap::Tracker tracker(f.intrinsics, config);
    est.clear();
    row.iterations = 0, row.failed = 0;
    for (int i = 0; i < n; ++i) {
      const cv::Mat color = i < static_cast<int>(f.color.size()) ? f.color[i] : cv::Mat();
      const semap::FrameRegistration r = tracker.Track(f.timestamps[i], f.depth[i], std::nullopt, color);
      wall_runs[i].push_back(r.elapsed_ms);
      cpu_runs[i].push_back(r.cpu_ms);
      row.iterations += r.iterations;
      row.failed += r.fallback ? 1 : 0;
      est.push_back({r.timestamp, r.T_W_C});
    }
  }
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  double total_ms = 0, total_cpu_ms = 0;
  for (int i = 0; i < n; ++i) total_ms += median(wall_runs[i]), total_cpu_ms += median(cpu_runs[i]);
  row.frames = n;
  row.ms = total_ms / std::max(1, n);
  row.cpu_ms = total_cpu_ms / std::max(1, n);
  row.iterations /= std::max(1, n);
  const semap::TrajectoryEvaluation e = semap::EvaluateTrajectory(est, f.groundtruth);
  row.ate_cm = 100 * e.ate.rmse_m;
  row.rpe_cm_s = 100 * e.rpe.trans_rmse_m_per_s;
  row.rpe_deg_s = e.rpe.rot_rmse_deg_per_s;
  row.rpe_pairs = e.rpe.pairs;
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  const char* env = std::getenv("SEMAP_SHARED_DIR");
  std::string data = env ? std::string(env) + "/data" : "../shared/data";
  int pcl_frames = 50, synth_frames = 150, repeat = 3, pcl_repeat = 1;
  std::vector<std::string> methods = semap::IcpMethodNames();
  std::vector<std::string> sequences = {"redkitchen", "icl-livingroom", "princeton-box", "synth-walk"};
  semap::RegistrationConfig config;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "missing value after " << a << "\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--data") data = next();
    else if (a == "--pcl-frames") pcl_frames = std::stoi(next());
    else if (a == "--synth-frames") synth_frames = std::stoi(next());
    else if (a == "--repeat") repeat = std::stoi(next());
    else if (a == "--pcl-repeat") pcl_repeat = std::stoi(next());
    else if (a == "--methods") methods = Split(next());
    else if (a == "--sequences") sequences = Split(next());
    else if (a == "--voxel") config.voxel_m = std::stod(next());
    else if (a == "--model-window") config.model_window_frames = std::stoi(next());
    else if (a == "--no-filter") config.filter_depth = false;
    else if (a == "--iterations") config.max_iterations = std::stoi(next());
    else if (a == "--max-depth") config.max_depth_m = std::stod(next());
    else if (a == "--downsample") config.finest_halvings = std::stoi(next());
    else if (a == "--huber") config.huber_m = std::stod(next());
    else if (a == "--noise-exponent") config.noise_exponent = std::stod(next());
    else if (a == "--photometric-scale") config.photometric_scale_m = std::stod(next());
    else if (a == "--max-correspondence") config.max_correspondence_m = std::stod(next());
    else if (a == "--max-normal-angle") config.max_normal_angle_deg = std::stod(next());
    else {
      std::cerr << "usage: bench_registration [--data DIR] [--pcl-frames N] [--methods a,b] "
                   "[--sequences a,b] [--voxel M] [--synth-frames N] [--repeat N] [--pcl-repeat N]\n";
      return a == "--help" ? 0 : 2;
    }
  }
  std::printf("$");
  for (int i = 0; i < argc; ++i) std::printf(" %s", argv[i]);
  std::printf("\n# voxel %.3f m, model window %d frames, depth %.1f-%.1f m, bilateral filter %s; "
              "PCL methods and 'projective (first)' on the first %d frames; one thread; no loop closure\n"
              "# times: Tracker::Track per frame (depth -> pose, incl. filter and model update; decoding "
              "excluded), per-frame median over %d runs for projective, %d for PCL\n",
              config.voxel_m, config.model_window_frames, config.min_depth_m, config.max_depth_m,
              config.filter_depth ? "on" : "off", pcl_frames, repeat, pcl_repeat);
  std::vector<Row> rows;
  for (const auto& name : sequences) {
    Frames f;
    if (name == "synth-walk") {
      f = SynthWalk(synth_frames);
    } else {
      const std::string dir = data + "/" + name;
      if (!std::filesystem::exists(dir)) {
        std::printf("# %s: not found, skipped\n", dir.c_str());
        continue;
      }
      f = LoadSequence(dir, name);
      std::printf("# %s: %zu frames, decode (color + depth PNG) %.1f ms/frame\n", name.c_str(), f.depth.size(),
                  f.decode_ms);
    }
    std::fflush(stdout);
    for (const auto& m : methods) {
      const IcpMethod method = semap::ParseIcpMethod(m);
      if (method == IcpMethod::kProjective) {
        rows.push_back(Run(f, method, static_cast<int>(f.depth.size()), repeat, config));
        rows.back().note = "all";
        if (methods.size() > 1) {
          rows.push_back(Run(f, method, pcl_frames, repeat, config));
          rows.back().note = "subset";
        }
      } else {
        rows.push_back(Run(f, method, pcl_frames, pcl_repeat, config));
        rows.back().note = "subset";
      }
      std::fprintf(stderr, "%s %s %d frames: %.2f cm, %.1f ms/frame CPU, %.1f iterations\n", name.c_str(),
                   m.c_str(), rows.back().frames, rows.back().ate_cm, rows.back().cpu_ms, rows.back().iterations);
    }
  }
  std::printf("| sequence | method | frames | ATE RMSE [cm] | RPE [cm/s] | RPE [deg/s] | CPU [ms/frame] | wall [ms/frame] | frames/s (CPU) | iterations | failed |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& r : rows) {
    char rpe[64];
    if (r.rpe_pairs > 0) {
      std::snprintf(rpe, sizeof rpe, "%.2f | %.2f", r.rpe_cm_s, r.rpe_deg_s);
    } else {
      std::snprintf(rpe, sizeof rpe, "n/a | n/a");
    }
    std::printf("| %s | %s | %d%s | %.2f | %s | %.1f | %.1f | %.1f | %.1f | %d |\n", r.sequence.c_str(),
                r.method.c_str(), r.frames, r.note == "subset" ? " (first)" : "", r.ate_cm, rpe, r.cpu_ms, r.ms,
                1000.0 / r.cpu_ms, r.iterations, r.failed);
  }
  // The speed criterion, from the rows of this run: projective
  // against GICP on the same first frames (CPU time per frame, and ATE).
  for (const auto& g : rows) {
    if (g.method != "gicp") continue;
    for (const auto& p : rows) {
      if (p.sequence != g.sequence || p.method != "projective" || p.frames != g.frames) continue;
      std::printf("# %s: projective %.1fx faster than GICP (%.1f vs %.1f ms/frame), ATE %.2f vs %.2f cm\n",
                  g.sequence.c_str(), g.cpu_ms / p.cpu_ms, p.cpu_ms, g.cpu_ms, p.ate_cm, g.ate_cm);
      break;
    }
  }
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) == 3) std::printf("# load average at the end: %.2f %.2f %.2f (2 cores)\n", load[0], load[1], load[2]);
  return 0;
}
