#include "semap/registration/projective_icp.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "semap/base/error.hpp"

namespace semap {

namespace {

// Points and unit normals as six float arrays (x, y, z, nx, ny, nz): a loop
// over them vectorises, and a pixel index gathers one float from each.
struct PointColumns {
  std::vector<float> px, py, pz, nx, ny, nz;
  void Reserve(size_t n) {
    for (auto* c : {&px, &py, &pz, &nx, &ny, &nz}) c->reserve(n);
  }
  void Push(const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
    px.push_back(p.x()), py.push_back(p.y()), pz.push_back(p.z());
    nx.push_back(n.x()), ny.push_back(n.y()), nz.push_back(n.z());
  }
  void Resize(size_t n) {  // new entries are zero: invalid
    for (auto* c : {&px, &py, &pz, &nx, &ny, &nz}) c->resize(n, 0.0f);
  }
};

// Every pixel of a map (a zero normal still marks an invalid one).
PointColumns Columns(const PointMap& map) {
  PointColumns c;
  c.Reserve(map.points.size());
  for (size_t i = 0; i < map.points.size(); ++i) c.Push(map.points[i], map.normals[i]);
  return c;
}

// The valid pixels of a source level, packed: the Gauss-Newton passes then
// stream through contiguous memory. inv_sigma: 1 / (z / 1 m)^noise_exponent,
// the inverse of the pixel's relative depth noise. Intensities only with a
// photometric term. The geometric arrays are padded with zero points and
// normals to a multiple of kChunk (Linearize takes that many at a time).
constexpr int kChunk = 256;
struct PackedSource {
  int count = 0;  // valid pixels; the rest is padding
  PointColumns points;
  std::vector<float> inv_sigma;
  std::vector<float> intensity;
};

PackedSource Pack(const PointMap& src, double noise_exponent, const IntensityMap* intensity) {
  PackedSource packed;
  packed.points.Reserve(src.points.size());
  packed.inv_sigma.reserve(src.points.size());
  const float exponent = static_cast<float>(noise_exponent);
  for (size_t i = 0; i < src.points.size(); ++i) {
    if (!src.Valid(static_cast<int>(i))) continue;
    packed.points.Push(src.points[i], src.normals[i]);
    const float z = src.points[i].z();
    packed.inv_sigma.push_back(exponent == 0.0f   ? 1.0f
                               : exponent == 2.0f ? 1.0f / (z * z)
                                                  : std::pow(z, -exponent));
    if (intensity) packed.intensity.push_back(intensity->intensity[i]);
  }
  packed.count = static_cast<int>(packed.inv_sigma.size());
  const size_t padded = (packed.inv_sigma.size() + kChunk - 1) / kChunk * kChunk;
  packed.points.Resize(padded);
  packed.inv_sigma.resize(padded, 0.0f);
  return packed;
}

// Normal equations of one linearisation: upper triangle of J^T W J and J^T W r.
struct NormalEquations {
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
  int valid = 0;
  int inliers = 0;
  double sum_r2 = 0;      // unweighted squared residuals of the inliers
  double sum_range = 0;   // |p - camera centre| of the inliers
};

// Sums of w J [J^T r] (6 x 7, padded to 8 columns so each row is two 4-float
// vectors), of r^2 and of the range: in float over chunks of kChunk residuals,
// added to double after each chunk (double sums were a third of the
// registration time). Inline, so each clone of its caller vectorises it.
class Accumulator {
 public:
  void Add(const float (&J)[8], float w, float r, float range) {
    for (int row = 0; row < 6; ++row) {
      const float wj = w * J[row];
      for (int col = 0; col < 8; ++col) chunk_[row][col] += wj * J[col];
    }
    chunk_r2_ += r * r;
    chunk_range_ += range;
    ++count_;
    if (++in_chunk_ == kChunk) Flush();
  }
  NormalEquations Finish() {
    Flush();
    NormalEquations eq;
    for (int row = 0; row < 6; ++row) {
      for (int col = 0; col < 6; ++col) eq.A(row, col) = sum_[std::min(row, col)][std::max(row, col)];
      eq.b(row) = sum_[row][6];
    }
    eq.inliers = count_, eq.sum_r2 = sum_r2_, eq.sum_range = sum_range_;
    return eq;
  }

 private:
  void Flush() {
    for (int row = 0; row < 6; ++row)
      for (int col = 0; col < 8; ++col) sum_[row][col] += chunk_[row][col], chunk_[row][col] = 0.0f;
    sum_r2_ += chunk_r2_, sum_range_ += chunk_range_;
    chunk_r2_ = chunk_range_ = 0.0f;
    in_chunk_ = 0;
  }
  alignas(32) float chunk_[6][8] = {};
  float chunk_r2_ = 0.0f, chunk_range_ = 0.0f;
  double sum_[6][8] = {};
  double sum_r2_ = 0, sum_range_ = 0;
  int in_chunk_ = 0, count_ = 0;
};

// One pass of projective association + point-to-plane linearisation at the
// pose T_W_C. The increment is parameterised about the camera centre c:
// p' = c + (I + [w]x)(p - c) + t, so J = [ (p - c) x n, n ].
//
// Written for the vectoriser, in chunks of kChunk source points: one
// branch-free loop computes each point's Jacobian row, residual and weight (a
// rejected point gets weight 0), then 8 lanes of float sums (J^T W J upper
// triangle, J^T W r, r^2, range, inliers) take the chunk 8 points at a time and
// are added to double after it. The AVX2 clone (picked at load time where the
// CPU has it) gathers 8 target pixels at once; both clones add in the same
// order, so the sums are the same. The library is built with -fno-math-errno
// and -fno-trapping-math (lib/CMakeLists.txt): without them sqrt and the
// divisions keep the first loop scalar.
constexpr int kTerms = 21 + 6 + 3;  // J^T W J (upper), J^T W r, r^2, range, inliers

__attribute__((target_clones("avx2", "default")))
NormalEquations Linearize(const PackedSource& src, const PointMap& tgt, const PointColumns& tgt_columns,
                          const Eigen::Isometry3d& T_W_V, const Eigen::Isometry3d& T_W_C,
                          const ProjectiveIcpConfig& config) {
  const Eigen::Isometry3f T_WC = T_W_C.cast<float>();
  const Eigen::Isometry3f T_VC = (T_W_V.inverse() * T_W_C).cast<float>();
  const Eigen::Matrix3f R = T_WC.linear(), Rv = T_VC.linear();
  const Eigen::Vector3f t = T_WC.translation(), tv = T_VC.translation();
  const float max_d2 = static_cast<float>(config.max_correspondence_m * config.max_correspondence_m);
  const float min_cos = static_cast<float>(std::cos(config.max_normal_angle_deg * M_PI / 180.0));
  const float huber = static_cast<float>(config.huber_m);
  const float tw = static_cast<float>(tgt.width), th = static_cast<float>(tgt.height);
  const float fx = tgt.fx, fy = tgt.fy, cx = tgt.cx + 0.5f, cy = tgt.cy + 0.5f;
  const int width = tgt.width;
  const int n_src = src.count;
  NormalEquations eq;
  eq.valid = n_src;
  if (n_src == 0 || tgt.points.empty()) return eq;
  const float* __restrict qpx = tgt_columns.px.data();
  const float* __restrict qpy = tgt_columns.py.data();
  const float* __restrict qpz = tgt_columns.pz.data();
  const float* __restrict qnx = tgt_columns.nx.data();
  const float* __restrict qny = tgt_columns.ny.data();
  const float* __restrict qnz = tgt_columns.nz.data();
  double sum[kTerms] = {};
  alignas(32) float J[7][kChunk], w[kChunk], r2[kChunk], range[kChunk], inlier[kChunk];
  for (int c0 = 0; c0 < n_src; c0 += kChunk) {
    // Points past the end of the source are padding (Pack): masked out.
    const int end = std::min(kChunk, n_src - c0);
    const float* __restrict px = src.points.px.data() + c0;
    const float* __restrict py = src.points.py.data() + c0;
    const float* __restrict pz = src.points.pz.data() + c0;
    const float* __restrict mx = src.points.nx.data() + c0;
    const float* __restrict my = src.points.ny.data() + c0;
    const float* __restrict mz = src.points.nz.data() + c0;
    const float* __restrict inv_sigma = src.inv_sigma.data() + c0;
    for (int k = 0; k < kChunk; ++k) {
      const float x = px[k], y = py[k], z = pz[k];
      // Project into the view the target was rendered from.
      const float vx = Rv(0, 0) * x + Rv(0, 1) * y + Rv(0, 2) * z + tv.x();
      const float vy = Rv(1, 0) * x + Rv(1, 1) * y + Rv(1, 2) * z + tv.y();
      const float vz = Rv(2, 0) * x + Rv(2, 1) * y + Rv(2, 2) * z + tv.z();
      // Divisions and conversions run for every lane (a conditional one
      // could trap, which keeps the loop scalar); their operands are
      // clamped or selected instead.
      const float inv_z = 1.0f / std::max(vz, 1e-6f);
      const float uf = fx * vx * inv_z + cx, vf = fy * vy * inv_z + cy;
      bool ok = (k < end) & (vz > 0) & (uf >= 0) & (vf >= 0) & (uf < tw) & (vf < th);
      // A rejected point reads a pixel inside the image (the clamp's argument
      // order maps NaN to 0).
      const int j = static_cast<int>(std::min(th - 1.0f, std::max(0.0f, vf))) * width +
                    static_cast<int>(std::min(tw - 1.0f, std::max(0.0f, uf)));
      const float qx = qpx[j], qy = qpy[j], qz = qpz[j];
      const float nx = qnx[j], ny = qny[j], nz = qnz[j];
      ok &= nx * nx + ny * ny + nz * nz > 0;  // a valid target pixel
      // pc = p_W - c (c the camera centre), p_W = pc + t.
      const float pcx = R(0, 0) * x + R(0, 1) * y + R(0, 2) * z;
      const float pcy = R(1, 0) * x + R(1, 1) * y + R(1, 2) * z;
      const float pcz = R(2, 0) * x + R(2, 1) * y + R(2, 2) * z;
      const float dx = pcx + t.x() - qx, dy = pcy + t.y() - qy, dz = pcz + t.z() - qz;
      ok &= dx * dx + dy * dy + dz * dz <= max_d2;
      const float cos_angle = (R(0, 0) * mx[k] + R(0, 1) * my[k] + R(0, 2) * mz[k]) * nx +
                              (R(1, 0) * mx[k] + R(1, 1) * my[k] + R(1, 2) * mz[k]) * ny +
                              (R(2, 0) * mx[k] + R(2, 1) * my[k] + R(2, 2) * mz[k]) * nz;
      ok &= cos_angle >= min_cos;
      const float r = nx * dx + ny * dy + nz * dz;
      // Huber on the residual in units of the depth noise at 1 m, weighted by
      // its inverse variance (noise_exponent 0: plain Huber).
      const float s = inv_sigma[k];
      const float abs_r = std::abs(r) * s;
      const float huber_w = huber / std::max(abs_r, huber);  // 1 inside the threshold
      w[k] = ok ? huber_w * s * s : 0.0f;
      J[0][k] = pcy * nz - pcz * ny;
      J[1][k] = pcz * nx - pcx * nz;
      J[2][k] = pcx * ny - pcy * nx;
      J[3][k] = nx, J[4][k] = ny, J[5][k] = nz;
      J[6][k] = r;
      r2[k] = ok ? r * r : 0.0f;
      range[k] = ok ? std::sqrt(pcx * pcx + pcy * pcy + pcz * pcz) : 0.0f;
      inlier[k] = ok ? 1.0f : 0.0f;
    }
    alignas(32) float acc[kTerms][8] = {};
    for (int k0 = 0; k0 < kChunk; k0 += 8) {
      int term = 0;
      for (int a = 0; a < 6; ++a) {
        for (int b = a; b < 7; ++b, ++term) {
          for (int l = 0; l < 8; ++l) acc[term][l] += w[k0 + l] * J[a][k0 + l] * J[b][k0 + l];
        }
      }
      for (int l = 0; l < 8; ++l) {
        acc[kTerms - 3][l] += r2[k0 + l], acc[kTerms - 2][l] += range[k0 + l], acc[kTerms - 1][l] += inlier[k0 + l];
      }
    }
    for (int term = 0; term < kTerms; ++term) {
      for (int l = 0; l < 8; ++l) sum[term] += acc[term][l];
    }
  }
  int term = 0;
  for (int a = 0; a < 6; ++a) {
    for (int b = a; b < 7; ++b, ++term) {
      if (b < 6) {
        eq.A(a, b) = eq.A(b, a) = sum[term];
      } else {
        eq.b(a) = sum[term];
      }
    }
  }
  eq.sum_r2 = sum[kTerms - 3], eq.sum_range = sum[kTerms - 2];
  eq.inliers = static_cast<int>(sum[kTerms - 1]);
  return eq;
}

// Bilinear sample of a row-major float image at (u, v), 0 <= u < w - 1 and
// 0 <= v < h - 1 (pixel centres at integers).
inline float Bilinear(const std::vector<float>& image, int width, int u0, int v0, float au, float av) {
  const float* r0 = image.data() + static_cast<size_t>(v0) * width + u0;
  const float* r1 = r0 + width;
  return (1 - av) * ((1 - au) * r0[0] + au * r0[1]) + av * ((1 - au) * r1[0] + au * r1[1]);
}

// A reference pixel sees another surface when its depth differs from the
// point's by more than this fraction of the point's depth plus 2 cm.
constexpr float kOcclusionDepthFraction = 0.04f;
constexpr float kOcclusionDepthMargin = 0.02f;

// One pass of the photometric term at the pose T_W_C: r = s (I_R(pi(p_R)) -
// I_C) with s = photometric_scale_m, p_R the source point in the reference
// camera. With g = dI_R/dp_R (image gradient times the projection's
// Jacobian) and a = R_W_R g, the same increment as Linearize gives J = s [
// (p - c) x a, a ] (Kerl et al. 2013, Sec. III; Steinbruecker et al. 2011).
__attribute__((target_clones("avx2", "default")))
NormalEquations LinearizePhotometric(const PackedSource& src, const IntensityMap& ref,
                                     const PointMap& ref_points_R, const Eigen::Isometry3d& T_W_R,
                                     const Eigen::Isometry3d& T_W_C, const ProjectiveIcpConfig& config) {
  const Eigen::Isometry3f T_WC = T_W_C.cast<float>();
  const Eigen::Isometry3f T_RC = (T_W_R.inverse() * T_W_C).cast<float>();
  const Eigen::Matrix3f R_WR = T_W_R.linear().cast<float>();
  const Eigen::Matrix3f R_WC = T_WC.linear(), R_RC = T_RC.linear();
  const Eigen::Vector3f t_RC = T_RC.translation();
  const float fx = ref_points_R.fx, fy = ref_points_R.fy, cx = ref_points_R.cx, cy = ref_points_R.cy;
  const float scale = static_cast<float>(config.photometric_scale_m);
  const float huber = static_cast<float>(config.huber_m);
  const int w = ref.width, h = ref.height;
  Accumulator sums;
  const int n_src = src.count;
  for (int i = 0; i < n_src; ++i) {
    const Eigen::Vector3f p_C(src.points.px[i], src.points.py[i], src.points.pz[i]);
    const Eigen::Vector3f p_R = R_RC * p_C + t_RC;
    if (p_R.z() <= 0) continue;
    const float inv_z = 1.0f / p_R.z();
    const float uf = fx * p_R.x() * inv_z + cx, vf = fy * p_R.y() * inv_z + cy;
    if (!(uf >= 0 && vf >= 0 && uf < w - 1 && vf < h - 1)) continue;
    const int u0 = static_cast<int>(uf), v0 = static_cast<int>(vf);
    const float au = uf - u0, av = vf - v0;
    const float z_ref = ref_points_R.points[(v0 + (av >= 0.5f)) * w + u0 + (au >= 0.5f)].z();
    if (!(z_ref > 0) || std::abs(z_ref - p_R.z()) > kOcclusionDepthFraction * p_R.z() + kOcclusionDepthMargin) {
      continue;
    }
    const float gu = Bilinear(ref.grad_u, w, u0, v0, au, av) * fx * inv_z;
    const float gv = Bilinear(ref.grad_v, w, u0, v0, au, av) * fy * inv_z;
    const Eigen::Vector3f g_R(gu, gv, -(gu * p_R.x() + gv * p_R.y()) * inv_z);
    const float r = scale * (Bilinear(ref.intensity, w, u0, v0, au, av) - src.intensity[i]);
    const Eigen::Vector3f a = scale * (R_WR * g_R);
    const Eigen::Vector3f pc = R_WC * p_C;  // p_W - c
    const Eigen::Vector3f jr = pc.cross(a);
    const float abs_r = std::abs(r);
    const float weight = abs_r <= huber ? 1.0f : huber / abs_r;
    const float J[8] = {jr.x(), jr.y(), jr.z(), a.x(), a.y(), a.z(), r, 0.0f};
    sums.Add(J, weight, r, 0.0f);
  }
  NormalEquations eq = sums.Finish();
  eq.valid = n_src;
  return eq;
}

// Left increment about the camera centre c: T <- Tr(c) [R(w), t] Tr(-c) T.
Eigen::Isometry3d ApplyIncrement(const Eigen::Matrix<double, 6, 1>& xi, const Eigen::Isometry3d& T) {
  const Eigen::Vector3d w = xi.head<3>(), t = xi.tail<3>();
  const double angle = w.norm();
  const Eigen::Matrix3d R = angle > 0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                                      : Eigen::Matrix3d::Identity();
  const Eigen::Vector3d c = T.translation();
  Eigen::Isometry3d out = T;
  out.linear() = R * T.linear();
  out.translation() = c + t;
  // Re-orthonormalise so rounding never accumulates.
  out.linear() = Eigen::Quaterniond(out.linear()).normalized().toRotationMatrix();
  return out;
}

double Conditioning(const NormalEquations& eq) {
  if (eq.inliers < 6) return 0.0;
  const double L = std::max(eq.sum_range / eq.inliers, 1e-3);
  Eigen::Matrix<double, 6, 1> s;
  s << 1 / L, 1 / L, 1 / L, 1, 1, 1;
  const Eigen::Matrix<double, 6, 6> A = s.asDiagonal() * eq.A * s.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> solver(A, Eigen::EigenvaluesOnly);
  const auto& ev = solver.eigenvalues();  // ascending
  return ev(5) > 0 ? std::max(0.0, ev(0)) / ev(5) : 0.0;
}

// The Gauss-Newton step of one linearisation, degeneracy-aware (Zhang, Kaess
// & Singh, ICRA 2016, Sec. IV): in the geometric system scaled as in
// Conditioning, eigen-directions with lambda < min_eigen_ratio * lambda_max are
// not constrained by geometry (a wall leaves its in-plane translations and
// the turn about its normal free). They get no update from geometry: the
// step keeps the initial guess there (from features or the motion prior), or
// takes them from the summed system when a photometric term is present.
// Well-conditioned systems take the plain damped step. *degenerate: the
// number of such directions.
Eigen::Matrix<double, 6, 1> SolveStep(const NormalEquations& geometric, const Eigen::Matrix<double, 6, 6>& A_total,
                                      const Eigen::Matrix<double, 6, 1>& b_total, bool photometric,
                                      const ProjectiveIcpConfig& config, int* degenerate) {
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  const auto damped_solve = [&](Matrix6 A, const Vector6& b) -> Vector6 {
    A.diagonal().array() += config.damping * A.trace() / 6.0;
    return A.ldlt().solve(-b);
  };
  *degenerate = 0;
  if (config.min_eigen_ratio <= 0 || geometric.inliers < 6) return damped_solve(A_total, b_total);
  const double L = std::max(geometric.sum_range / geometric.inliers, 1e-3);
  Vector6 s;
  s << 1 / L, 1 / L, 1 / L, 1, 1, 1;
  const Matrix6 As = s.asDiagonal() * geometric.A * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Matrix6> eig(As);
  const Vector6& lambda = eig.eigenvalues();  // ascending
  const double limit = config.min_eigen_ratio * lambda(5);
  for (int i = 0; i < 6; ++i) *degenerate += lambda(i) < limit;
  if (*degenerate == 0 || !(lambda(5) > 0)) return damped_solve(A_total, b_total);
  // In scaled variables y = S^-1 xi: (S A S) y = -S b.
  const Vector6 bs = s.cwiseProduct(geometric.b);
  const double damping = config.damping * As.trace() / 6.0;
  Vector6 y = Vector6::Zero();
  Matrix6 P_free = Matrix6::Identity();  // projector onto the degenerate directions
  for (int i = *degenerate; i < 6; ++i) {
    const Vector6 v = eig.eigenvectors().col(i);
    y -= v * (v.dot(bs) / (lambda(i) + damping));
    P_free -= v * v.transpose();
  }
  if (photometric) {
    const Vector6 y_total = damped_solve(s.asDiagonal() * A_total * s.asDiagonal(), s.cwiseProduct(b_total));
    y += P_free * y_total;
  }
  return s.cwiseProduct(y);
}

// Level l exists in `levels` and has the size of `like`.
template <class Levels>
bool HasLevelLike(const Levels& levels, int l, const PointMap& like) {
  return l < static_cast<int>(levels.size()) && levels[l].width == like.width && levels[l].height == like.height;
}

}  // namespace

void Validate(const ProjectiveIcpConfig& c) {
  if (c.iterations.empty()) throw UsageError("--icp-iterations", "needs at least one level");
  for (int it : c.iterations) {
    if (it < 0 || it > 1000) throw UsageError("--icp-iterations", "must be in [0, 1000] per level");
  }
  if (!(c.max_correspondence_m > 0)) throw UsageError("--max-correspondence", "must be > 0 m");
  if (!(c.max_normal_angle_deg > 0 && c.max_normal_angle_deg <= 180)) {
    throw UsageError("--max-normal-angle", "must be in (0, 180] deg");
  }
  if (!(c.huber_m > 0)) throw UsageError("--huber", "must be > 0 m");
  if (!(c.noise_exponent >= 0 && c.noise_exponent <= 4)) throw UsageError("--noise-exponent", "must be in [0, 4]");
  if (!(c.min_update_m >= 0) || !(c.min_update_rad >= 0)) throw UsageError("--min-update", "must be >= 0");
  if (!(c.damping >= 0)) throw UsageError("--damping", "must be >= 0");
  if (!(c.min_eigen_ratio >= 0 && c.min_eigen_ratio < 1)) throw UsageError("--min-conditioning", "must be in [0, 1)");
  if (!(c.photometric_scale_m >= 0) || !std::isfinite(c.photometric_scale_m)) {
    throw UsageError("--photometric-scale", "must be >= 0 m");
  }
}

ProjectiveIcpResult AlignProjective(const PointPyramid& source_C, const PointPyramid& target_W,
                                    const Eigen::Isometry3d& T_W_V, const Eigen::Isometry3d& init_T_W_C,
                                    const ProjectiveIcpConfig& config, const IntensityPyramid* source_intensity,
                                    const PhotometricReference* reference) {
  ProjectiveIcpResult result;
  result.T_W_C = init_T_W_C;
  const int levels = static_cast<int>(
      std::min({source_C.size(), target_W.size(), config.iterations.size()}));
  if (levels == 0) return result;
  constexpr int kMinInliers = 30;
  // Levels with a photometric term: where the source image, the reference
  // image and the reference points all match the source level's size.
  std::vector<bool> photometric(levels, false);
  for (int l = 0; l < levels && config.photometric_scale_m > 0 && source_intensity && reference; ++l) {
    photometric[l] = HasLevelLike(*source_intensity, l, source_C[l]) &&
                     HasLevelLike(reference->intensity, l, source_C[l]) &&
                     HasLevelLike(reference->points_R, l, source_C[l]);
  }
  std::vector<PackedSource> packed;
  std::vector<PointColumns> target_columns;
  for (int level = 0; level < levels; ++level) {
    packed.push_back(Pack(source_C[level], config.noise_exponent,
                          photometric[level] ? &(*source_intensity)[level] : nullptr));
    target_columns.push_back(Columns(target_W[level]));
  }
  // Both terms at one pose: the geometric figures and the summed system.
  struct Linearization {
    NormalEquations geometric;
    Eigen::Matrix<double, 6, 6> A;
    Eigen::Matrix<double, 6, 1> b;
  };
  const auto linearize = [&](int level, const Eigen::Isometry3d& T) {
    Linearization lin{Linearize(packed[level], target_W[level], target_columns[level], T_W_V, T, config), {}, {}};
    lin.A = lin.geometric.A, lin.b = lin.geometric.b;
    if (photometric[level]) {
      const NormalEquations p = LinearizePhotometric(packed[level], reference->intensity[level],
                                                     reference->points_R[level], reference->T_W_R, T, config);
      lin.A += p.A, lin.b += p.b;
    }
    return lin;
  };
  Eigen::Isometry3d T = init_T_W_C;
  bool finest_converged = false;
  // Coarse to fine (Newcombe et al. 2011, Sec. 3.5).
  // The figures come from the finest level's last linearisation: the pose
  // before its last update, which is below min_update when converged and
  // otherwise the last of a contracting series. Linearising the final pose
  // again would cost a sixth of the registration.
  Linearization finest;
  bool have_finest = false;
  for (int level = levels - 1; level >= 0; --level) {
    for (int it = 0; it < config.iterations[level]; ++it) {
      const Linearization lin = linearize(level, T);
      if (level == 0) finest = lin, have_finest = true;
      if (lin.geometric.inliers < kMinInliers) break;
      int degenerate = 0;
      const Eigen::Matrix<double, 6, 1> xi = SolveStep(lin.geometric, lin.A, lin.b, photometric[level], config,
                                                       &degenerate);
      if (level == 0) result.degenerate_directions = degenerate;
      if (!xi.allFinite()) break;
      T = ApplyIncrement(xi, T);
      ++result.iterations;
      if (xi.head<3>().norm() < config.min_update_rad && xi.tail<3>().norm() < config.min_update_m) {
        if (level == 0) finest_converged = true;
        break;
      }
    }
  }
  // No iteration at the finest level (or it broke before solving): evaluate the final pose.
  if (!have_finest) finest = linearize(0, T);
  const NormalEquations& eq = finest.geometric;
  NormalEquations both = eq;
  both.A = finest.A;
  result.T_W_C = T;
  result.valid_source = eq.valid;
  result.inliers = eq.inliers;
  result.inlier_ratio = eq.valid > 0 ? static_cast<double>(eq.inliers) / eq.valid : 0.0;
  result.rmse_m = eq.inliers > 0 ? std::sqrt(eq.sum_r2 / eq.inliers) : 0.0;
  // Texture only adds information (lambda_min of the sum is at least the
  // geometric one), but it can raise lambda_max more than lambda_min: the
  // ratio of the sum alone would call a well-shaped room degenerate.
  result.conditioning = std::max(Conditioning(eq), Conditioning(both));
  result.converged = finest_converged && eq.inliers >= kMinInliers;
  return result;
}

}  // namespace semap
