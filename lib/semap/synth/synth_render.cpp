#include "semap/synth/synth_render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "semap/base/error.hpp"

namespace semap {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kMinT = 1e-5f;

/// A shape prepared for one frame: everything in its own frame, relative to
/// the camera centre, and its bounding rectangle on the image.
struct PreparedShape {
  int index = 0;
  ShapeKind kind = ShapeKind::kBox;
  float cos_yaw = 1.0f, sin_yaw = 0.0f;
  Eigen::Vector3f origin_S;  ///< camera centre in the shape frame [m]
  Eigen::Vector3f half;      ///< half extents [m]
  int u_min = 0, u_max = 0, v_min = 0, v_max = 0;  ///< inclusive pixel bounds
};

struct Hit {
  float t = kInf;
  int shape = -1;       ///< index into FrameSetup::shapes, -1 = room shell
  int shell_axis = -1;  ///< for shell hits: the axis of the wall, floor or ceiling
  Eigen::Vector3f normal_S = Eigen::Vector3f::Zero();  ///< unit normal in the shape frame (W for the shell)
};

uint32_t HashCell(int a, int b, int c) {
  uint32_t h = static_cast<uint32_t>(a) * 73856093u ^ static_cast<uint32_t>(b) * 19349663u ^
               static_cast<uint32_t>(c) * 83492791u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return h;
}

float Hash01(int a, int b, int c) { return (HashCell(a, b, c) & 0xffffu) / 65535.0f; }

/// Brightness factor of `pattern` at the point q_S (shape frame) of a face
/// whose normal is n_S: the pattern is laid out in the face's tangent axes.
float PatternFactor(Pattern pattern, float period_m, const Eigen::Vector3f& q_S,
                    const Eigen::Vector3f& n_S) {
  if (pattern == Pattern::kPlain) return 1.0f;
  int normal_axis = 0;
  n_S.cwiseAbs().maxCoeff(&normal_axis);
  // a: horizontal tangent coordinate, b: the other tangent (vertical on walls).
  float a, b;
  if (normal_axis == 2) {
    a = q_S.x(), b = q_S.y();
  } else {
    a = normal_axis == 0 ? q_S.y() : q_S.x();
    b = q_S.z();
  }
  const float p = period_m;
  switch (pattern) {
    case Pattern::kChecker: {
      const int parity = (static_cast<int>(std::floor(a / p)) + static_cast<int>(std::floor(b / p))) & 1;
      return parity ? 0.78f : 1.0f;
    }
    case Pattern::kStripes:
      return 0.6f + 0.4f * Hash01(static_cast<int>(std::floor(a / p)), normal_axis, 7);
    case Pattern::kPanels: {
      const float fa = a / p - std::floor(a / p), fb = b / p - std::floor(b / p);
      return (fa < 0.04f || fb < 0.04f) ? 0.55f : 1.0f;
    }
    case Pattern::kGrain:
      return 0.82f + 0.18f * Hash01(static_cast<int>(std::floor(a / p)),
                                    static_cast<int>(std::floor(b / (4.0f * p))), normal_axis);
    case Pattern::kPlain:
      break;
  }
  return 1.0f;
}

/// Ray (origin o, direction d, both in the shape frame) against a box
/// centred at 0 with half extents h (slab method).
void IntersectBox(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& h, int index,
                  Hit& hit) {
  float t_near = -kInf, t_far = kInf;
  int axis = 0;
  for (int i = 0; i < 3; ++i) {
    const float inv = 1.0f / d[i];
    float t1 = (-h[i] - o[i]) * inv, t2 = (h[i] - o[i]) * inv;
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_near) t_near = t1, axis = i;
    t_far = std::min(t_far, t2);
  }
  if (t_near > t_far || t_near < kMinT || t_near >= hit.t) return;
  hit.t = t_near;
  hit.shape = index;
  hit.normal_S = Eigen::Vector3f::Zero();
  hit.normal_S[axis] = d[axis] > 0 ? -1.0f : 1.0f;
}

/// Ray against a vertical cylinder centred at 0 (radius h.x, half height h.z).
void IntersectCylinder(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& h,
                       int index, Hit& hit) {
  const float r = h.x();
  const float a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-12f) {
    const float b = o.x() * d.x() + o.y() * d.y();
    const float c = o.x() * o.x() + o.y() * o.y() - r * r;
    const float disc = b * b - a * c;
    if (disc >= 0.0f) {
      const float t = (-b - std::sqrt(disc)) / a;
      const float z = o.z() + t * d.z();
      if (t > kMinT && t < hit.t && std::abs(z) <= h.z()) {
        hit.t = t;
        hit.shape = index;
        hit.normal_S = Eigen::Vector3f((o.x() + t * d.x()) / r, (o.y() + t * d.y()) / r, 0.0f);
      }
    }
  }
  if (std::abs(o.z()) > h.z() && std::abs(d.z()) > 1e-12f) {
    const float cap = o.z() > 0 ? h.z() : -h.z();
    const float t = (cap - o.z()) / d.z();
    const float x = o.x() + t * d.x(), y = o.y() + t * d.y();
    if (t > kMinT && t < hit.t && x * x + y * y <= r * r) {
      hit.t = t;
      hit.shape = index;
      hit.normal_S = Eigen::Vector3f(0.0f, 0.0f, cap > 0 ? 1.0f : -1.0f);
    }
  }
}

/// Pixel rectangle that contains the projection of the shape, or false when
/// the shape lies entirely behind the camera or outside the image.
bool ScreenBounds(const Shape& s, const Intrinsics& k, const Eigen::Isometry3d& T_C_W, PreparedShape& p) {
  const Eigen::AngleAxisd R_W_S(s.yaw_rad, Eigen::Vector3d::UnitZ());
  double u_lo = 1e30, u_hi = -1e30, v_lo = 1e30, v_hi = -1e30;
  int behind = 0;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d local((corner & 1) ? s.half_m.x() : -s.half_m.x(),
                                (corner & 2) ? s.half_m.y() : -s.half_m.y(),
                                (corner & 4) ? s.half_m.z() : -s.half_m.z());
    const Eigen::Vector3d p_C = T_C_W * (s.center_W + R_W_S * local);
    if (p_C.z() < 0.01) {
      ++behind;
      continue;
    }
    const double u = k.fx * p_C.x() / p_C.z() + k.cx, v = k.fy * p_C.y() / p_C.z() + k.cy;
    u_lo = std::min(u_lo, u), u_hi = std::max(u_hi, u);
    v_lo = std::min(v_lo, v), v_hi = std::max(v_hi, v);
  }
  if (behind == 8) return false;
  if (behind > 0) {
    p.u_min = 0, p.v_min = 0, p.u_max = k.width - 1, p.v_max = k.height - 1;
    return true;
  }
  p.u_min = std::max(0, static_cast<int>(std::floor(u_lo)) - 1);
  p.v_min = std::max(0, static_cast<int>(std::floor(v_lo)) - 1);
  p.u_max = std::min(k.width - 1, static_cast<int>(std::ceil(u_hi)) + 1);
  p.v_max = std::min(k.height - 1, static_cast<int>(std::ceil(v_hi)) + 1);
  return p.u_min <= p.u_max && p.v_min <= p.v_max;
}

struct FrameSetup {
  const SynthScene* scene = nullptr;
  const Intrinsics* k = nullptr;
  Eigen::Matrix3f R_W_C;
  Eigen::Vector3f o_W;
  Eigen::Vector3f light_W;
  Eigen::Vector3f room_min, room_max;
  std::vector<PreparedShape> shapes;
};

/// Nearest hit of the ray o_W + t d_W among the row's shapes and the room
/// shell (whose hits have shape -1 and shell_axis set).
Hit CastRay(const FrameSetup& f, const std::vector<const PreparedShape*>& row_shapes, int u,
            const Eigen::Vector3f& d_W) {
  Hit hit;
  for (const PreparedShape* p : row_shapes) {
    if (u < p->u_min || u > p->u_max) continue;
    const Eigen::Vector3f d_S(p->cos_yaw * d_W.x() + p->sin_yaw * d_W.y(),
                              -p->sin_yaw * d_W.x() + p->cos_yaw * d_W.y(), d_W.z());
    const int prepared = static_cast<int>(p - f.shapes.data());
    if (p->kind == ShapeKind::kBox) {
      IntersectBox(p->origin_S, d_S, p->half, prepared, hit);
    } else {
      IntersectCylinder(p->origin_S, d_S, p->half, prepared, hit);
    }
  }
  // The room shell: where the ray leaves the interior box.
  for (int i = 0; i < 3; ++i) {
    if (d_W[i] == 0.0f) continue;
    const float bound = d_W[i] > 0 ? f.room_max[i] : f.room_min[i];
    const float t = (bound - f.o_W[i]) / d_W[i];
    if (t > kMinT && t < hit.t) {
      hit.t = t;
      hit.shape = -1;
      hit.shell_axis = i;
      hit.normal_S = Eigen::Vector3f::Zero();
      hit.normal_S[i] = d_W[i] > 0 ? -1.0f : 1.0f;
    }
  }
  return hit;
}

struct Surface {
  Eigen::Vector3f normal_W;
  Eigen::Vector3f rgb;  ///< albedo times pattern
};

Surface SurfaceAt(const FrameSetup& f, const Hit& hit, const Eigen::Vector3f& d_W) {
  Surface surface;
  if (hit.shape < 0) {
    const SynthScene& scene = *f.scene;
    const Eigen::Vector3f& n_W = hit.normal_S;  // the shell's frame is W
    const Eigen::Vector3f q_W = f.o_W + hit.t * d_W;
    surface.normal_W = n_W;
    if (hit.shell_axis == 2 && n_W.z() > 0) {  // floor tiles
      surface.rgb = scene.floor_rgb * PatternFactor(Pattern::kChecker, 0.5f, q_W, n_W) *
                    PatternFactor(Pattern::kGrain, 0.05f, q_W, n_W);
    } else if (hit.shell_axis == 2) {  // ceiling panels
      surface.rgb = scene.ceiling_rgb * PatternFactor(Pattern::kPanels, 0.6f, q_W, n_W);
    } else {  // wall panels
      surface.rgb = scene.wall_rgb * PatternFactor(Pattern::kPanels, 1.2f, q_W, n_W) *
                    (0.93f + 0.07f * PatternFactor(Pattern::kGrain, 0.3f, q_W, n_W));
    }
    return surface;
  }
  const PreparedShape& p = f.shapes[hit.shape];
  const Shape& shape = f.scene->shapes[p.index];
  const float c = p.cos_yaw, s = p.sin_yaw;
  const Eigen::Vector3f& m = hit.normal_S;
  surface.normal_W = Eigen::Vector3f(c * m.x() - s * m.y(), s * m.x() + c * m.y(), m.z());
  const Eigen::Vector3f d_S(c * d_W.x() + s * d_W.y(), -s * d_W.x() + c * d_W.y(), d_W.z());
  const Eigen::Vector3f q_S = p.origin_S + hit.t * d_S;
  surface.rgb = shape.albedo_rgb * PatternFactor(shape.pattern, static_cast<float>(shape.pattern_m), q_S, m);
  return surface;
}

/// Ambient + diffuse light from a lamp under the ceiling, plus a little
/// view-dependent light; gamma 2 to 8-bit BGR.
cv::Vec3b Shade(const FrameSetup& f, const Surface& surface, const Eigen::Vector3f& p_W, float cos_view) {
  Eigen::Vector3f to_light = f.light_W - p_W;
  const float light_dist2 = to_light.squaredNorm();
  to_light /= std::sqrt(light_dist2);
  const float diffuse = std::max(0.0f, surface.normal_W.dot(to_light));
  const float intensity = 0.35f + 0.65f * diffuse / (1.0f + 0.08f * light_dist2) + 0.15f * cos_view;
  const Eigen::Vector3f rgb = (surface.rgb * intensity).cwiseMin(1.0f);
  return cv::Vec3b(static_cast<uint8_t>(255.0f * std::sqrt(rgb.z())), static_cast<uint8_t>(255.0f * std::sqrt(rgb.y())),
                   static_cast<uint8_t>(255.0f * std::sqrt(rgb.x())));
}

void RenderRows(const FrameSetup& f, int v_begin, int v_end, RenderedView& view) {
  const Intrinsics& k = *f.k;
  std::vector<const PreparedShape*> row_shapes;
  row_shapes.reserve(f.shapes.size());
  for (int v = v_begin; v < v_end; ++v) {
    row_shapes.clear();
    for (const PreparedShape& p : f.shapes) {
      if (v >= p.v_min && v <= p.v_max) row_shapes.push_back(&p);
    }
    const float yn = static_cast<float>((v - k.cy) / k.fy);
    float* depth_row = view.depth_m.ptr<float>(v);
    float* incidence_row = view.incidence.ptr<float>(v);
    uint16_t* shape_row = view.shape.ptr<uint16_t>(v);
    cv::Vec3b* color_row = view.color.ptr<cv::Vec3b>(v);
    for (int u = 0; u < k.width; ++u) {
      const float xn = static_cast<float>((u - k.cx) / k.fx);
      // Unit z in the camera frame, so the ray parameter t is the depth.
      const Eigen::Vector3f d_W = f.R_W_C.col(0) * xn + f.R_W_C.col(1) * yn + f.R_W_C.col(2);
      const Hit hit = CastRay(f, row_shapes, u, d_W);
      if (hit.t == kInf) {  // only when the camera is outside the room
        depth_row[u] = 0.0f, incidence_row[u] = 0.0f, shape_row[u] = 0;
        color_row[u] = cv::Vec3b(0, 0, 0);
        continue;
      }
      const Surface surface = SurfaceAt(f, hit, d_W);
      const float cos_view = std::abs(surface.normal_W.dot(d_W)) / d_W.norm();
      depth_row[u] = hit.t;
      incidence_row[u] = cos_view;
      shape_row[u] = static_cast<uint16_t>(hit.shape < 0 ? 0 : f.shapes[hit.shape].index + 1);
      color_row[u] = Shade(f, surface, f.o_W + hit.t * d_W, cos_view);
    }
  }
}

}  // namespace

cv::Mat ObjectImage(const SynthScene& scene, const RenderedView& view) {
  cv::Mat objects(view.shape.size(), CV_32SC1);
  for (int v = 0; v < view.shape.rows; ++v) {
    const uint16_t* in = view.shape.ptr<uint16_t>(v);
    int* out = objects.ptr<int>(v);
    for (int u = 0; u < view.shape.cols; ++u) out[u] = in[u] == 0 ? -1 : scene.shapes[in[u] - 1].object;
  }
  return objects;
}

cv::Mat LabelImage(const SynthScene& scene, const RenderedView& view) {
  cv::Mat labels = ObjectImage(scene, view);
  for (int v = 0; v < labels.rows; ++v) {
    int* row = labels.ptr<int>(v);
    for (int u = 0; u < labels.cols; ++u) row[u] = row[u] < 0 ? 0 : scene.objects[row[u]].label;
  }
  return labels;
}

RenderedView RenderView(const SynthScene& scene, const Intrinsics& k, const Eigen::Isometry3d& T_W_C,
                        int threads) {
  FrameSetup f;
  f.scene = &scene;
  f.k = &k;
  f.R_W_C = T_W_C.linear().cast<float>();
  f.o_W = T_W_C.translation().cast<float>();
  f.room_min = scene.room_W.min().cast<float>();
  f.room_max = scene.room_W.max().cast<float>();
  f.light_W = Eigen::Vector3f(scene.room_W.center().x(), scene.room_W.center().y(),
                              scene.room_W.max().z() - 0.1);
  const Eigen::Isometry3d T_C_W = T_W_C.inverse();
  for (size_t i = 0; i < scene.shapes.size(); ++i) {
    const Shape& s = scene.shapes[i];
    PreparedShape p;
    if (!ScreenBounds(s, k, T_C_W, p)) continue;
    p.index = static_cast<int>(i);
    p.kind = s.kind;
    p.cos_yaw = static_cast<float>(std::cos(s.yaw_rad));
    p.sin_yaw = static_cast<float>(std::sin(s.yaw_rad));
    const Eigen::Vector3d r = T_W_C.translation() - s.center_W;
    p.origin_S = Eigen::Vector3f(static_cast<float>(p.cos_yaw * r.x() + p.sin_yaw * r.y()),
                                 static_cast<float>(-p.sin_yaw * r.x() + p.cos_yaw * r.y()),
                                 static_cast<float>(r.z()));
    p.half = s.half_m.cast<float>();
    f.shapes.push_back(p);
  }
  RenderedView view;
  view.depth_m.create(k.height, k.width, CV_32FC1);
  view.incidence.create(k.height, k.width, CV_32FC1);
  view.shape.create(k.height, k.width, CV_16UC1);
  view.color.create(k.height, k.width, CV_8UC3);
  threads = std::max(1, std::min(threads, k.height));
  std::vector<std::thread> workers;
  for (int i = 1; i < threads; ++i) {
    workers.emplace_back(RenderRows, std::cref(f), k.height * i / threads, k.height * (i + 1) / threads,
                         std::ref(view));
  }
  RenderRows(f, 0, k.height / threads, view);
  for (std::thread& w : workers) w.join();
  return view;
}

void Validate(const DepthSensorModel& m) {
  if (!(m.min_range_m >= 0.0)) throw UsageError("min_range_m", "must be >= 0");
  if (!(m.max_range_m > m.min_range_m)) throw UsageError("max_range_m", "must exceed min_range_m");
  if (!(m.sigma_base_m >= 0.0) || !(m.sigma_quad_per_m >= 0.0)) {
    throw UsageError("sigma_base_m", "noise terms must be >= 0");
  }
  if (!(m.noise_correlation_px > 0.0)) throw UsageError("noise_correlation_px", "must be positive");
  if (!(m.baseline_focal_m_px > 0.0)) throw UsageError("baseline_focal_m_px", "must be positive");
  if (!(m.disparity_step_px >= 0.0)) throw UsageError("disparity_step_px", "must be >= 0");
  for (double p : {m.dropout, m.edge_dropout}) {
    if (!(p >= 0.0 && p <= 1.0)) throw UsageError("dropout", "probabilities must be in [0, 1]");
  }
  if (!(m.grazing_cos >= 0.0 && m.weak_cos >= m.grazing_cos && m.weak_cos <= 1.0)) {
    throw UsageError("grazing_cos", "need 0 <= grazing_cos <= weak_cos <= 1");
  }
}

namespace {

/// SplitMix64: a fast stream for the per-pixel draws, seeded from `rng`.
class FastRandom {
 public:
  explicit FastRandom(std::mt19937_64& rng) : state_(rng()) {}
  uint64_t Next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  float Uniform() { return (Next() >> 40) * (1.0f / 16777216.0f); }
  /// Approximately standard normal (sum of four uniforms, Irwin-Hall).
  float Normal() {
    const uint64_t r = Next();
    const float sum = ((r & 0xffff) + ((r >> 16) & 0xffff) + ((r >> 32) & 0xffff) + (r >> 48)) / 65535.0f;
    return (sum - 2.0f) * 1.7320508f;
  }

 private:
  uint64_t state_;
};

}  // namespace

cv::Mat SimulateDepth(const RenderedView& view, const DepthSensorModel& m, double depth_scale,
                      std::mt19937_64& rng) {
  const cv::Mat& z_true = view.depth_m;
  cv::Mat out(z_true.size(), CV_16UC1, cv::Scalar(0));
  const int rows = z_true.rows, cols = z_true.cols;
  // The Kinect matches 9x9 windows of its speckle pattern, so neighbouring
  // pixels share their error: a coarse noise grid, bilinearly interpolated,
  // plus a small independent part.
  const double cell_px = std::max(1.0, m.noise_correlation_px * cols / 640.0);
  const int grid_w = static_cast<int>(cols / cell_px) + 2, grid_h = static_cast<int>(rows / cell_px) + 2;
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  std::vector<float> grid(static_cast<size_t>(grid_w) * grid_h);
  for (float& g : grid) g = gauss(rng);
  FastRandom random(rng);
  // Bilinear interpolation of unit-variance nodes has variance 0.25..1;
  // this scale brings the mean back to about 1.
  constexpr float kCorrelated = 1.35f, kIndependent = 0.25f;
  for (int v = 0; v < rows; ++v) {
    const float* z_row = z_true.ptr<float>(v);
    const float* inc_row = view.incidence.ptr<float>(v);
    uint16_t* out_row = out.ptr<uint16_t>(v);
    const double gv = v / cell_px;
    const int gy = static_cast<int>(gv);
    const float fy = static_cast<float>(gv - gy);
    for (int u = 0; u < cols; ++u) {
      const double z = z_row[u];
      if (!(z > m.min_range_m && z < m.max_range_m)) continue;
      // Grazing angles return no speckle pattern.
      const float inc = inc_row[u];
      if (inc < m.grazing_cos) continue;
      if (inc < m.weak_cos && random.Uniform() < (m.weak_cos - inc) / (m.weak_cos - m.grazing_cos)) continue;
      // Behind an occlusion edge the projector's pattern is shadowed.
      bool behind_edge = false;
      for (int dv = -1; dv <= 1 && !behind_edge; ++dv) {
        const int vv = v + dv;
        if (vv < 0 || vv >= rows) continue;
        const float* zn_row = z_true.ptr<float>(vv);
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du;
          if (uu < 0 || uu >= cols) continue;
          const float zn = zn_row[uu];
          if (zn > 0.0f && zn < z - m.edge_jump_m * z) {
            behind_edge = true;
            break;
          }
        }
      }
      if (behind_edge && random.Uniform() < m.edge_dropout) continue;
      if (random.Uniform() < m.dropout) continue;
      const double gu = u / cell_px;
      const int gx = static_cast<int>(gu);
      const float fx = static_cast<float>(gu - gx);
      const float* g0 = &grid[static_cast<size_t>(gy) * grid_w + gx];
      const float* g1 = g0 + grid_w;
      const float correlated =
          (1 - fy) * ((1 - fx) * g0[0] + fx * g0[1]) + fy * ((1 - fx) * g1[0] + fx * g1[1]);
      const double noise = kCorrelated * correlated + kIndependent * random.Normal();
      const double sigma = m.sigma_base_m + m.sigma_quad_per_m * (z - m.sigma_offset_m) * (z - m.sigma_offset_m);
      double z_noisy = z + sigma * noise;
      if (m.disparity_step_px > 0.0 && z_noisy > 0.0) {
        const double disparity = m.baseline_focal_m_px / z_noisy;
        const double quantized = std::max(m.disparity_step_px,
                                          std::round(disparity / m.disparity_step_px) * m.disparity_step_px);
        z_noisy = m.baseline_focal_m_px / quantized;
      }
      const double units = std::round(z_noisy * depth_scale);
      if (units < 1.0 || z_noisy >= m.max_range_m) continue;
      out_row[u] = static_cast<uint16_t>(std::min(units, 65535.0));
    }
  }
  return out;
}

}  // namespace semap
