#include "semap/registration/local_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "semap/base/error.hpp"

namespace semap {

namespace {

constexpr uint64_t kEmpty = std::numeric_limits<uint64_t>::max();
constexpr int kKeyBits = 21;
constexpr int64_t kKeyOffset = int64_t{1} << (kKeyBits - 1);
constexpr uint64_t kKeyMask = (uint64_t{1} << kKeyBits) - 1;

uint64_t Pack(int64_t i, int64_t j, int64_t k) {
  return (static_cast<uint64_t>(i + kKeyOffset) & kKeyMask) |
         ((static_cast<uint64_t>(j + kKeyOffset) & kKeyMask) << kKeyBits) |
         ((static_cast<uint64_t>(k + kKeyOffset) & kKeyMask) << (2 * kKeyBits));
}

Eigen::Vector3i Unpack(uint64_t key) {
  return {static_cast<int>(static_cast<int64_t>(key & kKeyMask) - kKeyOffset),
          static_cast<int>(static_cast<int64_t>((key >> kKeyBits) & kKeyMask) - kKeyOffset),
          static_cast<int>(static_cast<int64_t>((key >> (2 * kKeyBits)) & kKeyMask) - kKeyOffset)};
}

size_t Hash(uint64_t key) {
  key ^= key >> 33;
  key *= 0xff51afd7ed558ccdULL;
  key ^= key >> 33;
  return static_cast<size_t>(key);
}

}  // namespace

bool LocalModel::Planar(uint32_t i) const {
  // The mean of the unit normals is long only when they agree; a voxel on an
  // edge or corner mixes two surfaces and its plane would bias the fit.
  return sum_normal_[i].squaredNorm() >= kMinNormalAgreement * kMinNormalAgreement * count_[i] * count_[i];
}

LocalModel::LocalModel(double voxel_m, int window_frames, int max_weight)
    : voxel_m_(voxel_m),
      inv_voxel_(static_cast<float>(1.0 / voxel_m)),
      window_(window_frames),
      max_weight_(static_cast<float>(max_weight)) {
  if (!(voxel_m > 0) || !std::isfinite(voxel_m)) throw UsageError("--voxel", "must be > 0 m");
  if (window_frames < 1) throw UsageError("--model-window", "must be at least 1 frame");
  if (max_weight < 1) throw UsageError("--model-max-weight", "must be at least 1");
  Rehash(1 << 16);
}

size_t LocalModel::ActiveSize(int frame) const {
  size_t n = 0;
  for (uint32_t i = 0; i < count_.size(); ++i) n += Active(i, frame);
  return n;
}

void LocalModel::Rehash(size_t slots) {
  slot_key_.assign(slots, kEmpty);
  slot_index_.assign(slots, 0);
  const size_t mask = slots - 1;
  for (uint32_t index = 0; index < key_.size(); ++index) {
    size_t s = Hash(key_[index]) & mask;
    while (slot_key_[s] != kEmpty) s = (s + 1) & mask;
    slot_key_[s] = key_[index];
    slot_index_[s] = index;
  }
}

uint32_t LocalModel::FindOrAdd(uint64_t key) {
  const size_t mask = slot_key_.size() - 1;
  size_t s = Hash(key) & mask;
  while (slot_key_[s] != kEmpty) {
    if (slot_key_[s] == key) return slot_index_[s];
    s = (s + 1) & mask;
  }
  const uint32_t index = static_cast<uint32_t>(key_.size());
  key_.push_back(key);
  sum_point_.push_back(Eigen::Vector3f::Zero());
  sum_normal_.push_back(Eigen::Vector3f::Zero());
  count_.push_back(0.0f);
  last_seen_.push_back(0);
  slot_key_[s] = key;
  slot_index_[s] = index;
  if (2 * key_.size() > slot_key_.size()) Rehash(2 * slot_key_.size());
  return index;
}

void LocalModel::Insert(const PointMap& map_M, const Eigen::Isometry3d& T_W_M, int frame, int stride) {
  stride = std::max(1, stride);
  const Eigen::Isometry3f T = T_W_M.cast<float>();
  const Eigen::Matrix3f R = T.linear();
  for (int v = 0; v < map_M.height; v += stride) {
    for (int u = 0; u < map_M.width; u += stride) {
      const int i = v * map_M.width + u;
      if (!map_M.Valid(i)) continue;
      const Eigen::Vector3f p = T * map_M.points[i];
      const uint64_t key = Pack(static_cast<int64_t>(std::floor(p.x() * inv_voxel_)),
                                static_cast<int64_t>(std::floor(p.y() * inv_voxel_)),
                                static_cast<int64_t>(std::floor(p.z() * inv_voxel_)));
      const uint32_t index = FindOrAdd(key);
      if (count_[index] >= max_weight_) {
        // Capped weight: keep the mean, halve its weight, so new views count.
        const float half = 0.5f;
        sum_point_[index] *= half;
        sum_normal_[index] *= half;
        count_[index] *= half;
      }
      sum_point_[index] += p;
      sum_normal_[index] += R * map_M.normals[i];
      count_[index] += 1.0f;
      last_seen_[index] = frame;
    }
  }
}

void LocalModel::Prune(int frame) {
  size_t out = 0;
  for (size_t i = 0; i < key_.size(); ++i) {
    if (!Active(static_cast<uint32_t>(i), frame)) continue;
    key_[out] = key_[i];
    sum_point_[out] = sum_point_[i];
    sum_normal_[out] = sum_normal_[i];
    count_[out] = count_[i];
    last_seen_[out] = last_seen_[i];
    ++out;
  }
  key_.resize(out), sum_point_.resize(out), sum_normal_.resize(out), count_.resize(out),
      last_seen_.resize(out);
  size_t slots = 1 << 16;
  while (slots < 2 * out + 2) slots *= 2;
  Rehash(slots);
}

bool LocalModel::Surface(uint32_t i, int frame, Eigen::Vector3f& mean_W, Eigen::Vector3f& normal_W) const {
  if (!Active(i, frame) || !Planar(i)) return false;
  const float norm = sum_normal_[i].norm();
  if (!(norm > 0)) return false;
  mean_W = sum_point_[i] / count_[i];
  normal_W = sum_normal_[i] / norm;
  return true;
}

void LocalModel::Export(int frame, std::vector<Eigen::Vector3f>& points_W,
                        std::vector<Eigen::Vector3f>& normals_W) const {
  points_W.clear();
  normals_W.clear();
  Eigen::Vector3f mean, n;
  for (uint32_t i = 0; i < count_.size(); ++i) {
    if (!Surface(i, frame, mean, n)) continue;
    points_W.push_back(mean);
    normals_W.push_back(n);
  }
}

void LocalModel::SampleSurfaces(int frame, double spacing_m, uint32_t seed,
                                std::vector<Eigen::Vector3f>& points_W) const {
  points_W.clear();
  if (!(spacing_m > 0)) return;
  // A plane through a cube lies within sqrt(3)/2 voxels of the cube's centre.
  // That square on the plane is cut into g x g cells with one random point
  // in each (stratified: less clumping than g^2 uniform points, which matters
  // because every gap in the target pulls point-to-point ICP); points inside
  // the cube are kept, so every voxel's piece of plane gets the same density.
  const float voxel = static_cast<float>(voxel_m_);
  const float half_square = 0.5f * std::sqrt(3.0f) * voxel;
  const int g = std::max(1, static_cast<int>(std::lround(2 * half_square / spacing_m)));
  const float cell = 2 * half_square / static_cast<float>(g);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  Eigen::Vector3f mean, n;
  for (uint32_t i = 0; i < count_.size(); ++i) {
    if (!Surface(i, frame, mean, n)) continue;
    const Eigen::Vector3f centre = (Unpack(key_[i]).cast<float>() + Eigen::Vector3f::Constant(0.5f)) * voxel;
    const Eigen::Vector3f origin = centre - n * n.dot(centre - mean);  // centre projected onto the plane
    const Eigen::Vector3f t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    for (int a = 0; a < g; ++a) {
      for (int b = 0; b < g; ++b) {
        const float x = (static_cast<float>(a) + unit(rng)) * cell - half_square;
        const float y = (static_cast<float>(b) + unit(rng)) * cell - half_square;
        const Eigen::Vector3f p = origin + x * t1 + y * t2;
        if (((p - centre).array().abs() <= 0.5f * voxel).all()) points_W.push_back(p);
      }
    }
  }
}

PointPyramid LocalModel::Render(const Eigen::Isometry3d& T_W_V, const Intrinsics& k, int levels,
                                int frame) const {
  PointPyramid pyramid;
  if (levels < 1) return pyramid;
  PointMap level;
  level.width = k.width, level.height = k.height;
  level.fx = static_cast<float>(k.fx), level.fy = static_cast<float>(k.fy);
  level.cx = static_cast<float>(k.cx), level.cy = static_cast<float>(k.cy);
  const int w = k.width, h = k.height;
  const Eigen::Isometry3f T_VW = T_W_V.inverse().cast<float>();
  const Eigen::Vector3f c_W = T_W_V.translation().cast<float>();
  const float splat_scale = 0.5f * level.fx * static_cast<float>(voxel_m_);
  constexpr int kMaxHalf = 3;
  // Project every active, front-facing voxel once.
  struct Splat {
    uint32_t voxel;
    int u0, v0, half;
    float z;
  };
  std::vector<Splat> splats;
  splats.reserve(count_.size());
  for (uint32_t i = 0; i < count_.size(); ++i) {
    if (!Active(i, frame) || !Planar(i)) continue;
    const Eigen::Vector3f p_W = sum_point_[i] / count_[i];
    if (sum_normal_[i].dot(p_W - c_W) >= 0) continue;  // back-facing
    const Eigen::Vector3f p_V = T_VW * p_W;
    const float z = p_V.z();
    if (z < 0.05f) continue;
    const float inv_z = 1.0f / z;
    const int u0 = static_cast<int>(level.fx * p_V.x() * inv_z + level.cx + 0.5f + 1024.0f) - 1024;
    const int v0 = static_cast<int>(level.fy * p_V.y() * inv_z + level.cy + 0.5f + 1024.0f) - 1024;
    const int half = std::min(kMaxHalf, static_cast<int>(splat_scale * inv_z + 0.5f));
    if (u0 + half < 0 || v0 + half < 0 || u0 - half >= w || v0 - half >= h) continue;
    splats.push_back({i, u0, v0, half, z});
  }
  // Calls f(pixel, splat) for each pixel of each square splat (side ~ the
  // voxel's image size).
  const auto for_each_pixel = [&](auto&& f) {
    for (const Splat& sp : splats) {
      const int u_lo = std::max(0, sp.u0 - sp.half), u_hi = std::min(w - 1, sp.u0 + sp.half);
      const int v_lo = std::max(0, sp.v0 - sp.half), v_hi = std::min(h - 1, sp.v0 + sp.half);
      for (int v = v_lo; v <= v_hi; ++v) {
        for (int u = u_lo; u <= u_hi; ++u) f(v * w + u, sp);
      }
    }
  };
  // Pass 1: nearest voxel per pixel (z-buffer).
  std::vector<float> zbuf(static_cast<size_t>(w) * h, std::numeric_limits<float>::infinity());
  std::vector<uint32_t> nearest(zbuf.size(), 0);
  for_each_pixel([&](int j, const Splat& sp) {
    if (sp.z < zbuf[j]) zbuf[j] = sp.z, nearest[j] = sp.voxel;
  });
  // Pass 2: count-weighted mean of the voxels of the same surface: within a
  // depth band behind the nearest one and with a similar normal. The nearest
  // voxel alone would bias the surface toward the camera by about the depth
  // noise (noisy points spread over several voxel layers).
  std::vector<Eigen::Vector3f> sum_p(zbuf.size(), Eigen::Vector3f::Zero());
  std::vector<Eigen::Vector3f> sum_n(zbuf.size(), Eigen::Vector3f::Zero());
  std::vector<float> sum_w(zbuf.size(), 0.0f);
  const float band_voxel = 2.0f * static_cast<float>(voxel_m_);
  for_each_pixel([&](int j, const Splat& sp) {
    const float z0 = zbuf[j];
    if (sp.z > z0 + band_voxel + 0.003f * z0 * z0) return;
    const Eigen::Vector3f& n = sum_normal_[sp.voxel];
    const Eigen::Vector3f& n0 = sum_normal_[nearest[j]];
    // cos(angle) >= 0.8 without normalising: (n.n0)^2 >= 0.64 |n|^2 |n0|^2.
    const float dot = n.dot(n0);
    if (dot <= 0 || dot * dot < 0.64f * n.squaredNorm() * n0.squaredNorm()) return;
    sum_p[j] += sum_point_[sp.voxel];
    sum_n[j] += n;
    sum_w[j] += count_[sp.voxel];
  });
  level.points = std::move(sum_p);
  level.normals = std::move(sum_n);
  for (size_t j = 0; j < zbuf.size(); ++j) {
    const float norm = level.normals[j].norm();
    if (!(sum_w[j] > 0) || !(norm > 0)) {
      level.normals[j].setZero();
      continue;
    }
    level.points[j] /= sum_w[j];
    level.normals[j] /= norm;
  }
  pyramid.push_back(std::move(level));
  // Coarser levels: the first valid pixel of each 2x2 block.
  Intrinsics kl = k;
  for (int l = 1; l < levels; ++l) {
    const PointMap& fine = pyramid.back();
    kl = HalvedIntrinsics(kl);
    PointMap coarse;
    coarse.width = fine.width / 2, coarse.height = fine.height / 2;
    coarse.fx = static_cast<float>(kl.fx), coarse.fy = static_cast<float>(kl.fy);
    coarse.cx = static_cast<float>(kl.cx), coarse.cy = static_cast<float>(kl.cy);
    coarse.points.assign(static_cast<size_t>(coarse.width) * coarse.height, Eigen::Vector3f::Zero());
    coarse.normals.assign(coarse.points.size(), Eigen::Vector3f::Zero());
    for (int v = 0; v < coarse.height; ++v) {
      for (int u = 0; u < coarse.width; ++u) {
        for (int b = 0; b < 4; ++b) {
          const int j = (2 * v + b / 2) * fine.width + 2 * u + b % 2;
          if (!fine.Valid(j)) continue;
          coarse.points[v * coarse.width + u] = fine.points[j];
          coarse.normals[v * coarse.width + u] = fine.normals[j];
          break;
        }
      }
    }
    pyramid.push_back(std::move(coarse));
  }
  return pyramid;
}

}  // namespace semap
