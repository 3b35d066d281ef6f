#include "semap/registration/depth_filter.hpp"

#include <cmath>
#include <vector>

#include "semap/base/error.hpp"
#include "semap/registration/registration_settings.hpp"

namespace semap {

void Validate(const DepthFilterConfig& c) {
  DepthFilterConfig copy = c;  // the table binds to fields
  CheckSettings(Settings(copy));
}

cv::Mat DepthToMetres(const cv::Mat& raw, double depth_scale, double min_depth_m, double max_depth_m) {
  if (raw.empty()) return cv::Mat();
  if (raw.type() != CV_16UC1) throw Error("depth image is not 16-bit single channel");
  cv::Mat out(raw.size(), CV_32FC1);
  const float inv_scale = static_cast<float>(1.0 / depth_scale);
  const float lo = static_cast<float>(min_depth_m), hi = static_cast<float>(max_depth_m);
  for (int v = 0; v < raw.rows; ++v) {
    const uint16_t* in = raw.ptr<uint16_t>(v);
    float* o = out.ptr<float>(v);
    for (int u = 0; u < raw.cols; ++u) {
      const float z = in[u] * inv_scale;
      o[u] = (in[u] != 0 && z >= lo && z <= hi) ? z : 0.0f;
    }
  }
  return out;
}

// The window loop is compute-bound: an AVX2 clone (chosen at load time where
// the CPU has it) runs it 8 floats wide; each pixel's arithmetic is the same,
// so the result does not depend on the clone.
__attribute__((target_clones("avx2", "default")))
cv::Mat FilterDepth(const cv::Mat& depth_m, const DepthFilterConfig& config) {
  Validate(config);
  if (depth_m.empty()) return cv::Mat();
  CV_Assert(depth_m.type() == CV_32FC1);
  const int r = config.radius_px;
  const int rows = depth_m.rows, cols = depth_m.cols;
  const float inv_2s2 = static_cast<float>(0.5 / (config.sigma_space_px * config.sigma_space_px));
  const float sigma_1m = static_cast<float>(config.sigma_depth_m);
  // Per centre pixel 1 / (9 sigma_r^2), so x = dz^2 / (9 sigma_r^2) is 1 at 3 sigma.
  cv::Mat inv_9s2(depth_m.size(), CV_32FC1);
  // The weighted mean is taken of inverse depth: 1/z is linear in (u, v) on
  // a plane, z is not, so a mean of z over a slanted plane would be biased
  // away from the camera (0.3-1 mm on the synthetic pair).
  cv::Mat inverse(depth_m.size(), CV_32FC1);
  for (int v = 0; v < rows; ++v) {
    const float* d = depth_m.ptr<float>(v);
    float* o = inv_9s2.ptr<float>(v);
    float* id = inverse.ptr<float>(v);
    for (int u = 0; u < cols; ++u) {
      const float s = sigma_1m * d[u] * d[u];
      o[u] = d[u] > 0 ? 1.0f / (9.0f * s * s) : 0.0f;
      id[u] = d[u] > 0 ? 1.0f / d[u] : 0.0f;
    }
  }
  cv::Mat out(depth_m.size(), CV_32FC1, cv::Scalar(0));
  std::vector<float> sum(cols), weight(cols);
  for (int v = 0; v < rows; ++v) {
    std::fill(sum.begin(), sum.end(), 0.0f);
    std::fill(weight.begin(), weight.end(), 0.0f);
    const float* centre = depth_m.ptr<float>(v);
    const float* inv = inv_9s2.ptr<float>(v);
    // One pass per window offset over the whole row: long, branch-free loops
    // the compiler vectorises. Range kernel (1 - x)^4 on x < 1 (3 sigma): a
    // compact stand-in for exp(-dz^2 / 2 sigma^2) (within 0.03 of it).
    for (int dv = -r; dv <= r; ++dv) {
      if (v + dv < 0 || v + dv >= rows) continue;
      const float* row = depth_m.ptr<float>(v + dv);
      const float* inv_row = inverse.ptr<float>(v + dv);
      for (int du = -r; du <= r; ++du) {
        const float ws = std::exp(-(du * du + dv * dv) * inv_2s2);
        const int u0 = std::max(0, -du), u1 = std::min(cols, cols - du);
        const float* __restrict nb = row + du;
        const float* __restrict nb_inv = inv_row + du;
        const float* __restrict c = centre;
        const float* __restrict iv = inv;
        float* __restrict s_out = sum.data();
        float* __restrict w_out = weight.data();
        for (int u = u0; u < u1; ++u) {
          const float d = nb[u];
          const float dz = d - c[u];
          // min(1, y) written without a compare so the loop vectorises
          // under the default -ftrapping-math.
          const float y = dz * dz * iv[u];
          const float x = 0.5f * (1.0f + y - std::abs(1.0f - y));
          const float k2 = (1.0f - x) * (1.0f - x);
          // A neighbour without reading (d = 0) has dz = -z, so x >= 1 and no
          // weight for any z < 1 / (3 sigma_depth_m) (33 m at 1 cm).
          const float wt = ws * k2 * k2;
          s_out[u] += wt * nb_inv[u];
          w_out[u] += wt;
        }
      }
    }
    float* o = out.ptr<float>(v);
    for (int u = 0; u < cols; ++u) o[u] = centre[u] > 0 ? weight[u] / sum[u] : 0.0f;
  }
  return out;
}

cv::Mat HalveDepth(const cv::Mat& depth_m, double sigma_depth_m) {
  if (depth_m.empty()) return cv::Mat();
  CV_Assert(depth_m.type() == CV_32FC1);
  cv::Mat out(depth_m.rows / 2, depth_m.cols / 2, CV_32FC1);
  const float s = static_cast<float>(sigma_depth_m);
  for (int v = 0; v < out.rows; ++v) {
    const float* a = depth_m.ptr<float>(2 * v);
    const float* b = depth_m.ptr<float>(2 * v + 1);
    float* o = out.ptr<float>(v);
    for (int u = 0; u < out.cols; ++u) {
      const float block[4] = {a[2 * u], a[2 * u + 1], b[2 * u], b[2 * u + 1]};
      float ref = 0;
      for (float d : block) {
        if (d > 0) {
          ref = d;
          break;
        }
      }
      if (ref == 0) {
        o[u] = 0;
        continue;
      }
      const float limit = 3 * s * ref * ref;
      float sum = 0;
      int n = 0;
      for (float d : block) {
        if (d > 0 && std::abs(d - ref) < limit) sum += 1.0f / d, ++n;
      }
      o[u] = n / sum;  // harmonic mean: the mean of 1/z, see FilterDepth
    }
  }
  return out;
}

int CountValidDepth(const cv::Mat& depth_m) {
  if (depth_m.empty()) return 0;
  return cv::countNonZero(depth_m);
}

}  // namespace semap
