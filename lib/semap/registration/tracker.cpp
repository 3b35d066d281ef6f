#include "semap/registration/tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <opencv2/imgproc.hpp>

#include "semap/base/error.hpp"
#include "semap/io/trajectory.hpp"
#include "semap/registration/depth_filter.hpp"
#include "semap/registration/local_model.hpp"
#include "semap/registration/loop_detection.hpp"
#include "semap/registration/pcl_icp.hpp"
#include "semap/registration/projective_icp.hpp"

namespace semap {

namespace {

// CPU time of the calling thread [ms]: stage times stay meaningful when other
// processes share the cores.
double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

// Stage times of one Track call: Lap() is the CPU time since the last lap.
class CpuLaps {
 public:
  double Lap() {
    const double now = ThreadCpuMs();
    const double ms = now - lap_;
    lap_ = now;
    return ms;
  }
  void Restart() { lap_ = ThreadCpuMs(); }
  double Total() const { return lap_ - start_; }  ///< start to the last lap [ms]

 private:
  double start_ = ThreadCpuMs();
  double lap_ = start_;
};

// A frame ready for registration.
struct PreparedFrame {
  int valid_depth_pixels = 0;  // at full resolution
  cv::Mat filtered_m;          // the filtered depth, of State::filtered_k [m]
  PointPyramid points_C;       // empty when the frame has too few valid pixels
  IntensityPyramid intensity;  // empty without a photometric term or an image
  cv::Mat grey;                // for the feature front end (empty: no colour, or features off)
  std::optional<FrameFeatures> features;  // extracted on first use
  std::string failure;         // "" or why the frame cannot be registered
};

// An initial guess of the dense alignment and where it came from.
struct Guess {
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
  std::string source;       // FrameRegistration::init
  int feature_inliers = 0;  // > 0: from the feature front end
};

// The result of either method, with its stage times.
struct Alignment {
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
  bool converged = false;
  int iterations = 0;
  double inlier_ratio = 0, rmse_m = 0, conditioning = 0;
  int degenerate_directions = 0;
  double model_ms = 0, align_ms = 0;  // rendering the model, registering [ms]
};

// Constant velocity: the last body-frame motion, scaled to the time step.
Eigen::Isometry3d PredictConstantVelocity(const std::vector<StampedPose>& history, double t) {
  if (history.empty()) return Eigen::Isometry3d::Identity();
  const StampedPose& last = history.back();
  if (history.size() < 2) return last.T_W_C;
  const StampedPose& before = history[history.size() - 2];
  const Eigen::Isometry3d delta = before.T_W_C.inverse() * last.T_W_C;
  const double dt_last = last.timestamp - before.timestamp;
  const double ratio = dt_last > 0 ? std::clamp((t - last.timestamp) / dt_last, 0.0, 3.0) : 1.0;
  const Eigen::AngleAxisd aa(delta.rotation());
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() = Eigen::AngleAxisd(aa.angle() * ratio, aa.axis()).toRotationMatrix();
  scaled.translation() = delta.translation() * ratio;
  return last.T_W_C * scaled;
}

std::string Describe(const char* what, double value, const char* op, double limit) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%s %.4g %s %.4g", what, value, op, limit);
  return buf;
}

// The failure thresholds of RegistrationConfig, in order: "" when the
// alignment passes them all, else the first one it violates.
// A guess from features holds the directions geometry leaves free (the
// degeneracy-aware step keeps them), so it is not failed for degeneracy.
std::string CheckAlignment(const Alignment& a, const Guess& init, const RegistrationConfig& c) {
  const Eigen::Isometry3d deviation = init.T_W_C.inverse() * a.T_W_C;
  const double deviation_deg = Eigen::AngleAxisd(deviation.rotation()).angle() * 180.0 / M_PI;
  if (!a.T_W_C.matrix().allFinite()) return "registration produced a non-finite pose";
  if (a.conditioning < c.min_conditioning && init.feature_inliers == 0) {
    return Describe("degenerate geometry: conditioning", a.conditioning, "<", c.min_conditioning);
  }
  if (a.inlier_ratio < c.min_inlier_ratio) return Describe("inlier ratio", a.inlier_ratio, "<", c.min_inlier_ratio);
  if (a.rmse_m > c.max_rmse_m) return Describe("rmse [m]", a.rmse_m, ">", c.max_rmse_m);
  if (deviation.translation().norm() > c.max_prior_deviation_m) {
    return Describe("jump from prior [m]", deviation.translation().norm(), ">", c.max_prior_deviation_m);
  }
  if (deviation_deg > c.max_prior_deviation_deg) {
    return Describe("jump from prior [deg]", deviation_deg, ">", c.max_prior_deviation_deg);
  }
  return "";
}

// The dense step moved the camera far from where it started: the guess was
// probably off, and the step may have stopped in another minimum.
bool MovedFar(const Alignment& a, const Guess& init, const RegistrationConfig& c) {
  const Eigen::Isometry3d d = init.T_W_C.inverse() * a.T_W_C;
  return d.translation().norm() > c.doubtful_prior_m ||
         Eigen::AngleAxisd(d.rotation()).angle() * 180.0 / M_PI > c.doubtful_prior_deg;
}

// The last frame, for the feature guess of the next one.
struct LastFrame {
  cv::Mat grey, depth_m;
  std::optional<FrameFeatures> features;
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
  bool registered = false;  // its pose is a registration result (not a fallback)
};

}  // namespace

// ------------------------------------------------------------------ Tracker

struct Tracker::State {
  Intrinsics intrinsics;
  Intrinsics finest;  // intrinsics of the finest pyramid level
  Intrinsics filtered_k;  // of the filtered depth: half resolution if the finest level is halved at all
  RegistrationConfig config;
  ProjectiveIcpConfig icp;
  LocalModel model;
  std::vector<StampedPose> history;  // last two poses (for the velocity)
  // The photometric term's reference: the last frame integrated into the
  // model, with its image (empty when frames have no colour).
  PhotometricReference reference;
  KeyframeMap keyframes;
  std::vector<LoopEdge> loops;
  LastFrame last;
  std::optional<ColorRegistrationCheck> photometric_check;  // of --photometric auto
  int frame = 0;
  int consecutive_failures = 0;
  int halvings = 0;  // finest_halvings, resolved for the image size

  State(const Intrinsics& k, const RegistrationConfig& c)
      : intrinsics(k), finest(k), filtered_k(k), config(c), model(c.voxel_m, c.model_window_frames),
        keyframes(c.keyframes) {
    halvings = c.finest_halvings;
    if (halvings < 0) {
      halvings = 0;
      while (halvings < 3 && (k.width >> (halvings + 1)) >= 160) ++halvings;
    }
    for (int i = 0; i < halvings; ++i) finest = HalvedIntrinsics(finest);
    if (halvings > 0) filtered_k = HalvedIntrinsics(k);
    icp.iterations = {c.max_iterations, std::max(1, (c.max_iterations + 1) / 2),
                      std::max(1, (c.max_iterations + 1) / 2 - 1)};
    icp.iterations.resize(static_cast<size_t>(c.pyramid_levels), icp.iterations.back());
    icp.max_correspondence_m = c.max_correspondence_m;
    icp.max_normal_angle_deg = c.max_normal_angle_deg;
    icp.huber_m = c.huber_m;
    icp.noise_exponent = c.noise_exponent;
    icp.min_eigen_ratio = c.degeneracy_aware ? c.min_conditioning : 0.0;
    SetPhotometric(c.photometric == PhotometricMode::kOn);
  }

  void SetPhotometric(bool on) {
    icp.photometric_scale_m = on && config.method == IcpMethod::kProjective ? config.photometric_scale_m : 0.0;
  }

  // --photometric auto: decided on the first frame with depth and colour.
  void ResolvePhotometric(const cv::Mat& depth, const cv::Mat& color) {
    if (config.photometric != PhotometricMode::kAuto || photometric_check || depth.empty() || color.empty()) return;
    const cv::Mat depth_m = DepthToMetres(depth, intrinsics.depth_scale, config.min_depth_m, config.max_depth_m);
    photometric_check = CheckColorRegistration({depth_m}, {color});
    SetPhotometric(photometric_check->registered);
  }

  // Throws Error unless depth and colour are empty or of the intrinsics' size and type.
  void CheckImages(const cv::Mat& depth, const cv::Mat& color) const {
    const std::string size = std::to_string(intrinsics.width) + "x" + std::to_string(intrinsics.height);
    if (!depth.empty() &&
        (depth.type() != CV_16UC1 || depth.cols != intrinsics.width || depth.rows != intrinsics.height)) {
      throw Error("Tracker::Track: depth must be CV_16UC1 of " + size);
    }
    if (!color.empty() && ((color.type() != CV_8UC3 && color.type() != CV_8UC1) || color.cols != intrinsics.width ||
                           color.rows != intrinsics.height)) {
      throw Error("Tracker::Track: color must be CV_8UC3 or CV_8UC1 of " + size);
    }
  }

  // Depth in metres, halved to the finest pyramid level and filtered (at half
  // resolution, or at full if there is no halving: filtered_m); the point
  // pyramid and, with a photometric term, the intensity pyramid.
  PreparedFrame Preprocess(const cv::Mat& depth, const cv::Mat& color) const {
    const RegistrationConfig& c = config;
    PreparedFrame f;
    const cv::Mat depth_m = DepthToMetres(depth, intrinsics.depth_scale, c.min_depth_m, c.max_depth_m);
    f.valid_depth_pixels = CountValidDepth(depth_m);
    // The filter runs at half resolution (at most): on coarser images its
    // window spans so much of a slanted surface that the curvature of z(u, v)
    // biases the mean (1 mm on the synthetic pair at 160x120).
    cv::Mat half = depth_m;
    for (int i = 0; i < halvings; ++i) {
      half = HalveDepth(half, c.depth_filter.sigma_depth_m);
      if (i == 0 && c.filter_depth && !half.empty()) half = FilterDepth(half, c.depth_filter);
      if (i == 0) f.filtered_m = half;
    }
    if (halvings == 0 && c.filter_depth && !half.empty()) half = FilterDepth(half, c.depth_filter);
    if (halvings == 0) f.filtered_m = half;
    if (f.valid_depth_pixels < c.min_valid_pixels) {
      f.failure = Describe("valid depth pixels", f.valid_depth_pixels, "<", c.min_valid_pixels);
      return f;
    }
    f.points_C = BuildPointPyramid(half, finest, c.pyramid_levels);
    if (icp.photometric_scale_m > 0 && !f.points_C.empty()) {
      f.intensity = BuildIntensityPyramid(color, halvings, c.pyramid_levels);
    }
    if (c.features && !color.empty()) {
      if (color.channels() == 3) {
        cv::cvtColor(color, f.grey, cv::COLOR_BGR2GRAY);
      } else {
        f.grey = color.clone();
      }
    }
    return f;
  }

  // The frame's features (extracted on first use; empty without colour).
  const FrameFeatures& FeaturesOf(PreparedFrame& f) const {
    if (!f.features) f.features = ExtractFeatures(f.grey, f.filtered_m, intrinsics, config.feature);
    return *f.features;
  }

  // The best feature estimate of the frame's pose against the given
  // keyframes (most inliers), if any passes.
  std::optional<Guess> MatchKeyframes(PreparedFrame& f, const std::vector<const Keyframe*>& candidates,
                                      const char* source) const {
    std::optional<Guess> best;
    for (const Keyframe* k : candidates) {
      const RigidEstimate e = EstimateMotion(k->features, FeaturesOf(f), config.feature);
      if (e.ok && (!best || e.inliers > best->feature_inliers)) best = Guess{k->T_W_K * e.T_A_B, source, e.inliers};
    }
    return best;
  }

  // The feature front end's guess: the motion from the last frame when that
  // was registered, else from the newest keyframes.
  std::optional<Guess> FeatureGuess(PreparedFrame& f) {
    if (f.grey.empty()) return std::nullopt;
    if (last.registered && !last.grey.empty()) {
      if (!last.features) last.features = ExtractFeatures(last.grey, last.depth_m, intrinsics, config.feature);
      const RigidEstimate e = EstimateMotion(*last.features, FeaturesOf(f), config.feature);
      if (e.ok) return Guess{last.T_W_C * e.T_A_B, "features", e.inliers};
    }
    return MatchKeyframes(f, keyframes.Newest(3), "features");
  }

  // After a failed frame the motion prior is a guess: the frame is matched
  // against the newest keyframes and those near the prior.
  std::optional<Guess> Relocalize(PreparedFrame& f, const Eigen::Isometry3d& T_prior) const {
    if (f.grey.empty()) return std::nullopt;
    std::vector<const Keyframe*> candidates = keyframes.Newest(5);
    for (const Keyframe* k : keyframes.Near(T_prior, config.loop.search_radius_m, 90.0, 5, 5)) candidates.push_back(k);
    return MatchKeyframes(f, candidates, "relocalized");
  }

  // Dense alignment from the motion prior (or, after a failure, from a
  // relocalization); when that fails, is degenerate or moves far from
  // where it started, again from the features' guess, which wins if it
  // passes the checks.
  std::pair<Alignment, Guess> Register(PreparedFrame& f, const Guess& prior, CpuLaps& laps, FrameRegistration& row) {
    Guess init = prior;
    if (config.features && consecutive_failures > 0) {
      if (std::optional<Guess> g = Relocalize(f, prior.T_W_C)) init = *g;
      row.features_ms += laps.Lap();
    }
    Alignment a = Align(f, init.T_W_C, laps);
    row.failure = CheckAlignment(a, init, config);
    const bool doubtful = !row.failure.empty() || a.degenerate_directions > 0 || history.size() < 2 ||
                          MovedFar(a, init, config);
    if (config.features && init.feature_inliers == 0 && doubtful) {
      laps.Lap();
      std::optional<Guess> guess = FeatureGuess(f);
      row.features_ms += laps.Lap();
      if (guess) {
        Alignment b = Align(f, guess->T_W_C, laps);
        const std::string failure = CheckAlignment(b, *guess, config);
        if (failure.empty()) a = b, init = *guess, row.failure.clear();
      }
    }
    return {a, init};
  }

  // Makes a registered frame a keyframe when it is due, after looking for
  // loops against the older keyframes near it.
  void AddKeyframe(PreparedFrame& f, FrameRegistration& row, int index) {
    if (!config.features || f.grey.empty() || !keyframes.IsDue(row.T_W_C)) return;
    const FrameFeatures& features = FeaturesOf(f);
    if (features.empty()) return;
    row.keyframe = true;
    if (config.loop.enabled) {
      const LoopCheck check{config.loop, config.feature, icp, config.min_inlier_ratio, config.max_rmse_m};
      for (const LoopEdge& l : FindLoops(keyframes, index, row.T_W_C, features, f.points_C, check)) {
        loops.push_back(l);
        row.loops.push_back(l.from);
      }
    }
    keyframes.Add(index, row.T_W_C, features, CoarseLevels(f.points_C));
  }

  // Keeps the frame for the next frame's feature guess.
  void Remember(PreparedFrame& f, const FrameRegistration& row) {
    last.grey = f.grey;
    last.depth_m = f.filtered_m;
    last.features = std::move(f.features);
    last.T_W_C = row.T_W_C;
    last.registered = !row.fallback;
  }

  // The motion prior: for the first frame initial_T_W_C, else the external
  // prior, else identity; later the external prior, else constant velocity.
  Eigen::Isometry3d Predict(double timestamp, const std::optional<Eigen::Isometry3d>& prior_T_W_C) const {
    if (history.empty()) return config.initial_T_W_C.value_or(prior_T_W_C.value_or(Eigen::Isometry3d::Identity()));
    return prior_T_W_C.value_or(PredictConstantVelocity(history, timestamp));
  }

  // Registers the frame against the local model from T_prior.
  Alignment Align(const PreparedFrame& f, const Eigen::Isometry3d& T_prior, CpuLaps& laps) const {
    Alignment a;
    if (config.method == IcpMethod::kProjective) {
      const PointPyramid model_W = model.Render(T_prior, finest, config.pyramid_levels, frame);
      a.model_ms = laps.Lap();
      const ProjectiveIcpResult r = AlignProjective(f.points_C, model_W, T_prior, T_prior, icp, &f.intensity,
                                                    reference.intensity.empty() ? nullptr : &reference);
      a.T_W_C = r.T_W_C, a.converged = r.converged, a.iterations = r.iterations;
      a.inlier_ratio = r.inlier_ratio, a.rmse_m = r.rmse_m, a.conditioning = r.conditioning;
      a.degenerate_directions = r.degenerate_directions;
    } else {
      const PclIcpResult r = AlignPcl(config.method, f.points_C[0], model, frame, T_prior, config);
      a.T_W_C = r.T_W_C, a.converged = r.converged, a.iterations = r.iterations;
      a.inlier_ratio = r.inlier_ratio, a.rmse_m = r.rmse_m, a.conditioning = r.conditioning;
    }
    a.align_ms = laps.Lap();
    return a;
  }

  // Integrates a good frame at T_W_C (unless it seeded the model already);
  // after reseed_after_failures failures in a row restarts the model from the
  // current frame so tracking can resume. Then remembers the pose, prunes and
  // moves to the next frame. Returns the model's active voxels.
  int Update(PreparedFrame& f, const Eigen::Isometry3d& T_W_C, double timestamp, bool failed, bool seeded,
             bool& reseeded) {
    reseeded = false;
    if (!failed) {
      if (!seeded) Integrate(f, T_W_C);
      consecutive_failures = 0;
    } else {
      ++consecutive_failures;
      if (!f.points_C.empty() && consecutive_failures >= config.reseed_after_failures) {
        model = LocalModel(config.voxel_m, config.model_window_frames);
        reference = PhotometricReference();
        Integrate(f, T_W_C);
        consecutive_failures = 0;
        reseeded = true;
      }
    }
    history.push_back({timestamp, T_W_C});
    if (history.size() > 2) history.erase(history.begin());
    if (frame % std::max(1, config.model_window_frames / 2) == 0) model.Prune(frame);
    const int voxels = static_cast<int>(model.ActiveSize(frame));
    ++frame;
    return voxels;
  }

  // Inserts the frame into the local model at T_W_C (point-to-point: its
  // filtered depth at filtered_k). The frame becomes the photometric
  // reference when it has an image (which moves there).
  void Integrate(PreparedFrame& f, const Eigen::Isometry3d& T_W_C) {
    if (!f.intensity.empty()) {
      reference.intensity = std::move(f.intensity);
      reference.points_R = f.points_C;
      reference.T_W_R = T_W_C;
    }
    if (config.method == IcpMethod::kPointToPoint) {
      // Point-to-point samples its target from the model's voxel planes, which
      // needs voxels without gaps: at 160x120 a far ceiling is hit every 7 cm,
      // at 320x240 every 2-4 cm (two-frame test: 2.3 mm -> 0.50 mm).
      model.Insert(BuildPointPyramid(f.filtered_m, filtered_k, 1)[0], T_W_C, frame, 1);
      return;
    }
    // About 2 points per voxel and pixel row at 1 m are enough for the mean.
    const int stride = std::clamp(static_cast<int>(config.voxel_m * finest.fx / 2.5), 1, 4);
    model.Insert(f.points_C[0], T_W_C, frame, stride);
  }
};

Tracker::Tracker(const Intrinsics& intrinsics, const RegistrationConfig& config) {
  Validate(intrinsics);
  Validate(config);
  state_ = std::make_unique<State>(intrinsics, config);
}

Tracker::~Tracker() = default;

const RegistrationConfig& Tracker::config() const { return state_->config; }

const std::vector<LoopEdge>& Tracker::loops() const { return state_->loops; }

size_t Tracker::KeyframeCount() const { return state_->keyframes.size(); }

const std::optional<ColorRegistrationCheck>& Tracker::photometric_check() const { return state_->photometric_check; }

bool Tracker::photometric() const { return state_->icp.photometric_scale_m > 0; }

size_t Tracker::ModelSize() const { return state_->model.ActiveSize(state_->frame); }

FrameRegistration Tracker::Track(double timestamp, const cv::Mat& depth,
                                 const std::optional<Eigen::Isometry3d>& prior_T_W_C, const cv::Mat& color) {
  const auto start = std::chrono::steady_clock::now();
  CpuLaps laps;
  State& s = *state_;
  s.CheckImages(depth, color);
  s.ResolvePhotometric(depth, color);
  FrameRegistration row;
  row.timestamp = timestamp;
  const bool first = s.history.empty();
  const int index = s.frame;

  // Depth to metres, finest level, filter; point and intensity pyramids.
  PreparedFrame frame = s.Preprocess(depth, color);
  row.valid_depth_pixels = frame.valid_depth_pixels;
  row.failure = frame.failure;
  // Motion prior: the initial pose, the external prior or constant velocity.
  const Guess prior{s.Predict(timestamp, prior_T_W_C), first ? "first" : prior_T_W_C ? "prior" : "constant velocity"};
  row.T_W_C = prior.T_W_C;
  row.init = prior.source;
  row.preprocess_ms = laps.Lap();

  // No model yet (first frame, or only frames without depth so far): the
  // frame seeds it at the prior. The first frame defines the world frame; a
  // later seed (the model emptied while depth was missing) is a fallback.
  const bool seed = s.model.ActiveSize(s.frame) == 0;
  if (seed && row.failure.empty()) {
    s.Integrate(frame, prior.T_W_C);
    row.converged = first;
    if (!first) row.failure = "no local model to register against: restarted it at the prior pose";
  } else if (row.failure.empty()) {
    // Align against the local model (from the prior, a relocalization or the
    // features' guess), then check the failure thresholds.
    const auto [a, init] = s.Register(frame, prior, laps, row);
    row.converged = a.converged, row.iterations = a.iterations;
    row.inlier_ratio = a.inlier_ratio, row.rmse_m = a.rmse_m, row.conditioning = a.conditioning;
    row.degenerate_directions = a.degenerate_directions;
    row.model_ms = a.model_ms, row.align_ms = a.align_ms;
    row.init = init.source, row.feature_inliers = init.feature_inliers;
    if (row.failure.empty()) row.T_W_C = a.T_W_C;
  }

  // Update the local model, the motion history and the failure count; a
  // registered frame may become a keyframe (and close loops).
  laps.Restart();
  row.fallback = !row.failure.empty();
  row.model_voxels = s.Update(frame, row.T_W_C, timestamp, row.fallback, seed, row.reseeded);
  row.update_ms = laps.Lap();
  if (!row.fallback) s.AddKeyframe(frame, row, index);
  s.Remember(frame, row);
  row.features_ms += laps.Lap();
  row.cpu_ms = laps.Total();
  row.elapsed_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return row;
}

}  // namespace semap
