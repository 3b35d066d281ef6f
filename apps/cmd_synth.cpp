// semap synth: renders a synthetic labeled RGB-D sequence with ground truth.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <string>

#include "cli.hpp"
#include "semap/io/atomic_file.hpp"
#include "semap/base/error.hpp"
#include "semap/synth/synth.hpp"

namespace semap::cli {

namespace {

/// "640x480" -> width, height. Throws UsageError("--size").
void ParseSize(const std::string& text, int& width, int& height) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X')) {
    throw UsageError("--size", "expected WIDTHxHEIGHT, e.g. 640x480, got '" + text + "'");
  }
  width = w;
  height = h;
}

}  // namespace

int RunSynth(int argc, char** argv) {
  const Command command{
      "synth", "semap synth OUT_DIR [options]",
      "  semap synth /tmp/office                      # 360 degree spin, 63 frames, 640x480\n"
      "  semap synth /tmp/walk --trajectory walk      # 300-frame hand-held walk\n"
      "  semap synth data/sample --size 192x144 --gt-voxel 0.05 --seed 1   # the bundled sample\n"
      "  semap synth /tmp/kitchen --scene kitchen --frames 30\n"
      "  semap synth /tmp/walk5 --trajectory walk --frames 90 --rate 5   # 5 Hz: 6 cm, 4 deg per frame\n"
      "  semap synth /tmp/classroom --scene classroom --trajectory walk --frames 90 --rate 5\n"};
  SynthConfig config;
  std::string out_dir, size = "640x480";
  po::options_description options("Synth options");
  options.add_options()
      ("out", po::value(&out_dir)->required()->value_name("OUT_DIR"), "output sequence directory")
      ("scene", Bound(&config.scene),
       "scene: office | kitchen | open-office | classroom (the last two: several desks, chairs, monitors, "
       "trash cans, bookcases)")
      ("trajectory", Bound(&config.trajectory),
       "camera path: spin (360 degree turn on the spot) | walk (hand-held 6-DoF loop)")
      ("frames", po::value(&config.frames)->default_value(0),
       "number of frames, at most 100000 (0 = trajectory default: spin 63, walk 300)")
      ("size", Bound(&size), "image size WIDTHxHEIGHT [px]")
      ("rate", Bound(&config.rate_hz),
       "frame rate [Hz]: the walk moves farther per frame at a lower rate; the spin keeps its steps")
      ("seed", Bound(&config.seed), "random seed")
      ("gt-voxel", Bound(&config.gt_voxel_m),
       "ground-truth surface voxel size [m]");
  po::positional_options_description positional;
  positional.add("out", 1);
  po::variables_map vm;
  if (!Parse(command, options, positional, argc, argv, vm)) return kOk;
  ParseSize(size, config.width, config.height);
  if (vm.count("frames") && !vm["frames"].defaulted() && config.frames < 1) {
    throw UsageError("--frames", "must be in [1, 100000]");
  }
  Validate(config);

  OutputDir out(out_dir, {"synth", "OUT_DIR", {}, {}});
  const int frames = config.frames > 0 ? config.frames : DefaultFrames(config.trajectory);
  Progress progress("frames", frames, vm["quiet"].as<bool>());
  const SynthReport report =
      WriteSynthSequence(out.Path(""), config, [&](int done, int) { progress.Update(done); });
  progress.Finish();

  nlohmann::json summary;
  summary["generator"] = "semap synth " SEMAP_VERSION;
  summary["scene"] = config.scene;
  summary["trajectory"] = config.trajectory;
  summary["frames"] = report.frames;
  summary["size"] = {report.width, report.height};
  summary["seed"] = config.seed;
  summary["rate_hz"] = config.rate_hz;
  summary["gt_voxel_m"] = config.gt_voxel_m;
  summary["gt_points"] = report.gt_points;
  summary["gt_objects"] = report.gt_objects;
  summary["detections"] = report.detections;
  summary["classes"] = report.classes;
  summary["time_ms"] = {{"render_per_frame", report.render_ms / report.frames},
                        {"sensor_per_frame", report.sensor_ms / report.frames},
                        {"annotate_per_frame", report.annotate_ms / report.frames},
                        {"write_per_frame", report.write_ms / report.frames},
                        {"total", report.total_ms}};
  WriteTextAtomic(out.Path("summary.json"), summary.dump(2) + "\n");
  ThrowIfInterrupted();
  out.Commit();
  std::printf("synthetic sequence: %s (%d frames %dx%d, %zu ground-truth points, %zu object instances seen, "
              "render %.1f ms/frame)\n",
              out.final_dir().c_str(), report.frames, report.width, report.height, report.gt_points,
              report.gt_objects, report.render_ms / report.frames);
  return kOk;
}

}  // namespace semap::cli
