#include "sensors/kinect_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace sensors {
namespace {

// xoshiro256** (Blackman and Vigna): one 64-bit draw per pixel, split into four 16-bit fields.
class FastRng {
 public:
  explicit FastRng(uint64_t seed) {
    for (uint64_t& s : s_) {  // splitmix64 expands the seed
      seed += 0x9e3779b97f4a7c15ULL;
      uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      s = z ^ (z >> 31);
    }
  }
  uint64_t operator()() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

// Inverse of the standard normal CDF (Acklam's rational approximation, relative error < 1.2e-9).
double InverseNormalCdf(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00, 2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  constexpr double kLow = 0.02425;
  if (p < kLow) {
    const double q = std::sqrt(-2 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (p > 1 - kLow) return -InverseNormalCdf(1 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

constexpr int kAngleTableSize = 1024;
// 4096 quantiles of N(0, 1) (16 KB, stays in L1): tails cut at 3.5 sigma, standard deviation 0.998.
constexpr int kNormalTableSize = 4096;
constexpr uint64_t kNormalMask = kNormalTableSize - 1;

void Check(bool ok, const std::string& field, double value, const std::string& expected) {
  if (!ok) {
    throw wf::InputError("kinect." + field + " = " + std::to_string(value) + ": must be " +
                         expected);
  }
}

}  // namespace

void KinectModelOptions::Validate() const {
  Check(focal_px > 0 && focal_px <= 5000, "focal_px", focal_px, "in (0, 5000]");
  Check(projector_baseline_m > 0 && projector_baseline_m <= 1, "projector_baseline_m",
        projector_baseline_m, "in (0, 1]");
  Check(disparity_step_px >= 0 && disparity_step_px <= 1, "disparity_step_px", disparity_step_px,
        "in [0, 1]");
  Check(max_range_m > 0 && std::isfinite(max_range_m), "max_range_m", max_range_m, "> 0");
  Check(min_range_m >= 0 && min_range_m < max_range_m, "min_range_m", min_range_m,
        "in [0, max_range_m)");
  Check(sigma_a_m >= 0, "sigma_a_m", sigma_a_m, ">= 0");
  Check(sigma_b_per_m >= 0, "sigma_b_per_m", sigma_b_per_m, ">= 0");
  Check(std::isfinite(sigma_z0_m), "sigma_z0_m", sigma_z0_m, "finite");
  Check(sigma_angle_m >= 0, "sigma_angle_m", sigma_angle_m, ">= 0");
  Check(max_incidence_rad > 0 && max_incidence_rad <= std::numbers::pi / 2, "max_incidence_rad",
        max_incidence_rad, "in (0, pi/2]");
  Check(edge_jump_ratio > 0, "edge_jump_ratio", edge_jump_ratio, "> 0");
  Check(edge_jitter_probability >= 0 && edge_jitter_probability <= 1, "edge_jitter_probability",
        edge_jitter_probability, "in [0, 1]");
  Check(shadow_tolerance_px >= 0, "shadow_tolerance_px", shadow_tolerance_px, ">= 0");
  Check(dropout_probability >= 0 && dropout_probability <= 1, "dropout_probability",
        dropout_probability, "in [0, 1]");
  Check(speck_probability >= 0 && speck_probability <= 1, "speck_probability", speck_probability,
        "in [0, 1]");
  Check(speck_radius_px >= 0 && speck_radius_px <= 8, "speck_radius_px", speck_radius_px,
        "in [0, 8]");
  Check(std::abs(rgb_shift_x_px) <= 16, "rgb_shift_x_px", rgb_shift_x_px, "in [-16, 16]");
  Check(std::abs(rgb_shift_y_px) <= 16, "rgb_shift_y_px", rgb_shift_y_px, "in [-16, 16]");
  Check(rgb_noise_sigma >= 0 && rgb_noise_sigma <= 50, "rgb_noise_sigma", rgb_noise_sigma,
        "in [0, 50]");
  Check(motion_blur_px >= 0 && motion_blur_px <= 64, "motion_blur_px", motion_blur_px, "in [0, 64]");
  Check(timestamp_jitter_s >= 0 && timestamp_jitter_s <= 0.1, "timestamp_jitter_s",
        timestamp_jitter_s, "in [0, 0.1]");
  Check(frame_drop_probability >= 0 && frame_drop_probability <= 0.5, "frame_drop_probability",
        frame_drop_probability, "in [0, 0.5]");
}

double KinectModelOptions::SigmaZ(double z_m, double theta_rad) const {
  const double dz = z_m - sigma_z0_m;
  const double half_pi = std::numbers::pi / 2;
  const double angle =
      theta_rad * theta_rad / std::max(1e-6, (half_pi - theta_rad) * (half_pi - theta_rad));
  return sigma_a_m + sigma_b_per_m * dz * dz + sigma_angle_m / std::sqrt(z_m) * angle;
}

double KinectModelOptions::QuantisationStep(double z_m) const {
  return z_m * z_m * disparity_step_px / (focal_px * projector_baseline_m);
}

KinectModel::KinectModel(const KinectModelOptions& options) : options_(options) {
  options_.Validate();
  normal_table_.resize(kNormalTableSize);
  rgb_noise_.resize(kNormalTableSize);
  for (int i = 0; i < kNormalTableSize; ++i) {
    const double n = InverseNormalCdf((i + 0.5) / kNormalTableSize);
    normal_table_[i] = static_cast<float>(n);
    rgb_noise_[i] = static_cast<int16_t>(std::lround(n * options_.rgb_noise_sigma));
  }
  // Angle term over cos^2(theta) in [0, 1]; index = cos^2 * (size - 1).
  angle_term_.resize(kAngleTableSize);
  const double half_pi = std::numbers::pi / 2;
  for (int i = 0; i < kAngleTableSize; ++i) {
    const double theta = std::acos(std::sqrt(static_cast<double>(i) / (kAngleTableSize - 1)));
    angle_term_[i] = static_cast<float>(
        std::min(1e6, theta * theta / std::max(1e-12, (half_pi - theta) * (half_pi - theta))));
  }
}

void KinectModel::Apply(RgbdFrame& frame, std::mt19937& rng) {
  const uint64_t seed_depth = (static_cast<uint64_t>(rng()) << 32) | rng();
  const uint64_t seed_rgb = (static_cast<uint64_t>(rng()) << 32) | rng();
  if (!frame.depth_m.empty()) {
    WF_DEMAND(frame.depth_m.type() == CV_32FC1);
    ApplyDepth(frame.depth_m, frame.intrinsics, seed_depth);
  }
  if (!frame.rgb.empty()) {
    WF_DEMAND(frame.rgb.type() == CV_8UC3);
    ApplyRgb(frame.rgb, seed_rgb);
  }
  if (options_.timestamp_jitter_s > 0) {
    std::normal_distribution<double> jitter(0.0, options_.timestamp_jitter_s * 1e9);
    Timestamp t = frame.timestamp + Timestamp(static_cast<int64_t>(std::llround(jitter(rng))));
    if (t < Timestamp(0)) t = Timestamp(0);
    if (last_timestamp_ && t < *last_timestamp_) t = *last_timestamp_;
    frame.timestamp = t;
  }
  last_timestamp_ = frame.timestamp;
}

/* Depth: one shadow pass (projector columns, right to left) and one model pass per row. The shadow test:
   with the projector at +x, a point at column u and depth z lands on projector column u_p = u - f b / z.
   Along an unoccluded surface u_p grows with u, so scanning from the right, a pixel whose u_p exceeds
   the smallest u_p seen to its right is hidden from the projector by a nearer surface. */
void KinectModel::ApplyDepth(cv::Mat& depth_m, const CameraIntrinsics& k, uint64_t seed) {
  const KinectModelOptions& o = options_;
  const int rows = depth_m.rows, cols = depth_m.cols;
  depth_out_.create(rows, cols, CV_32FC1);
  shadow_row_.resize(cols);
  inv_z_row_.resize(cols);
  speck_seeds_.clear();
  FastRng rng(seed);

  const double fx = k.fx > 0 ? k.fx : o.focal_px;
  const double fy = k.fy > 0 ? k.fy : o.focal_px;
  const float shift_fb = static_cast<float>(fx * o.projector_baseline_m);
  const float tol = static_cast<float>(o.shadow_tolerance_px);
  const float fb_device = static_cast<float>(o.focal_px * o.projector_baseline_m);
  const float step = static_cast<float>(o.disparity_step_px);
  const float fb_over_step = step > 0 ? fb_device / step : 0.0f;
  // Codes up to the one for 5 cm; code 0 (infinite depth) and beyond read 0.
  const int max_code = step > 0 ? static_cast<int>(fb_over_step / 0.05f) + 1 : 0;
  if (static_cast<int>(depth_of_code_.size()) != max_code + 1) {
    depth_of_code_.assign(max_code + 1, 0.0f);
    for (int c = 1; c < max_code; ++c) depth_of_code_[c] = fb_over_step / static_cast<float>(c);
  }
  const float* depth_of_code = depth_of_code_.data();
  const float zmin = static_cast<float>(o.min_range_m), zmax = static_cast<float>(o.max_range_m);
  const float cos2_max = static_cast<float>(std::cos(o.max_incidence_rad) * std::cos(o.max_incidence_rad));
  const float edge_ratio = static_cast<float>(o.edge_jump_ratio);
  const float sa = static_cast<float>(o.sigma_a_m), sb = static_cast<float>(o.sigma_b_per_m);
  const float z0 = static_cast<float>(o.sigma_z0_m), sc = static_cast<float>(o.sigma_angle_m);
  const uint32_t jitter_threshold = static_cast<uint32_t>(o.edge_jitter_probability * 65536.0);
  const uint64_t drop_threshold = static_cast<uint64_t>(o.dropout_probability * 65536.0 * 65536.0);
  const uint64_t speck_threshold = static_cast<uint64_t>(o.speck_probability * 65536.0 * 65536.0);
  const float inv_fx = static_cast<float>(1.0 / fx), inv_fy = static_cast<float>(1.0 / fy);
  const float cx = static_cast<float>(k.cx), cy = static_cast<float>(k.cy);
  const bool plus_x = o.projector_side == ProjectorSide::kPlusX;
  const float* angle = angle_term_.data();
  const float* normal = normal_table_.data();

  for (int v = 0; v < rows; ++v) {
    const float* z_row = depth_m.ptr<float>(v);
    const float* z_up = depth_m.ptr<float>(std::max(v - 1, 0));
    const float* z_dn = depth_m.ptr<float>(std::min(v + 1, rows - 1));
    float* out = depth_out_.ptr<float>(v);
    uint8_t* shadow = shadow_row_.data();
    float* inv_z_row = inv_z_row_.data();

    if (plus_x) {
      float min_up = std::numeric_limits<float>::infinity();
      for (int u = cols - 1; u >= 0; --u) {
        const float z = z_row[u];
        shadow[u] = 0;
        if (z <= 0) continue;
        const float inv_z = 1.0f / z;
        inv_z_row[u] = inv_z;
        const float up = static_cast<float>(u) - shift_fb * inv_z;
        shadow[u] = up > min_up + tol;
        min_up = std::min(min_up, up);
      }
    } else {
      float max_up = -std::numeric_limits<float>::infinity();
      for (int u = 0; u < cols; ++u) {
        const float z = z_row[u];
        shadow[u] = 0;
        if (z <= 0) continue;
        const float inv_z = 1.0f / z;
        inv_z_row[u] = inv_z;
        const float up = static_cast<float>(u) + shift_fb * inv_z;
        shadow[u] = up < max_up - tol;
        max_up = std::max(max_up, up);
      }
    }

    const float py = (static_cast<float>(v) - cy) * inv_fy;
    for (int u = 0; u < cols; ++u) {
      const uint64_t bits = rng();
      float z = z_row[u];
      float inv_z = inv_z_row[u];
      if (!(z >= zmin && z <= zmax) || shadow[u]) {
        out[u] = 0.0f;
        continue;
      }
      const float zl = z_row[std::max(u - 1, 0)], zr = z_row[std::min(u + 1, cols - 1)];
      const float zu = z_up[u], zd = z_dn[u];
      const float jump = edge_ratio * z;
      const bool edge = std::abs(zl - z) > jump || std::abs(zr - z) > jump ||
                        std::abs(zu - z) > jump || std::abs(zd - z) > jump;
      float angle_term = 0.0f;
      if (edge) {
        // Lateral jitter: take a random 4-neighbour's depth (the edge moves by a pixel).
        if ((bits & 0xffff) < jitter_threshold) {
          const float pick[4] = {zl, zr, zu, zd};
          const float zn = pick[(bits >> 16) & 3];
          if (!(zn >= zmin && zn <= zmax)) {
            out[u] = 0.0f;
            continue;
          }
          z = zn;
          inv_z = 1.0f / zn;
        }
      } else {
        // Normal from central differences of the back-projected neighbours.
        const float px_l = (static_cast<float>(u - 1) - cx) * inv_fx, px_r = px_l + 2 * inv_fx;
        const float px = px_l + inv_fx;
        const float tu_x = px_r * zr - px_l * zl, tu_y = py * (zr - zl), tu_z = zr - zl;
        const float py_u = py - inv_fy, py_d = py + inv_fy;
        const float tv_x = px * (zd - zu), tv_y = py_d * zd - py_u * zu, tv_z = zd - zu;
        const float nx = tu_y * tv_z - tu_z * tv_y;
        const float ny = tu_z * tv_x - tu_x * tv_z;
        const float nz = tu_x * tv_y - tu_y * tv_x;
        const float dot = std::abs(nx * px + ny * py + nz);
        const float n2 = (nx * nx + ny * ny + nz * nz) * (px * px + py * py + 1.0f);
        const float cos2 = n2 > 0 ? dot * dot / n2 : 1.0f;
        if (cos2 < cos2_max) {
          out[u] = 0.0f;
          continue;
        }
        angle_term = angle[static_cast<int>(std::min(cos2, 1.0f) * (kAngleTableSize - 1) + 0.5f)];
      }
      if ((bits >> 32) < drop_threshold) {
        out[u] = 0.0f;
        continue;
      }
      // Speck seeds use the same 32 bits as dropout, on the interval just above it.
      const uint64_t r32 = bits >> 32;
      if (r32 - drop_threshold < speck_threshold) speck_seeds_.push_back(v * cols + u);
      const float dz = z - z0;
      const float sigma = sa + sb * dz * dz + sc * std::sqrt(inv_z) * angle_term;
      const float e = sigma * normal[(bits >> 16) & kNormalMask];
      float zn = z + e;
      if (step > 0) {
        // Disparity code k = round(f b / (z step)); the depth of each code is tabulated. 1 / (z + e)
        // to second order in e / z (< 2 % at 4 m: the error is below 1e-5 of a code).
        const float r = e * inv_z;
        const float inv_zn = inv_z * (1.0f - r + r * r);
        const float code = zn > 0 ? fb_over_step * inv_zn + 0.5f : 0.0f;
        const int kq = code < static_cast<float>(max_code) ? static_cast<int>(code) : max_code;
        zn = depth_of_code[kq];
      }
      out[u] = zn > 0 && zn < 1e4f ? zn : 0.0f;
    }
  }
  const int r = o.speck_radius_px;
  for (int idx : speck_seeds_) {
    const int v = idx / cols, u = idx % cols;
    for (int y = std::max(0, v - r); y <= std::min(rows - 1, v + r); ++y) {
      float* row = depth_out_.ptr<float>(y);
      for (int x = std::max(0, u - r); x <= std::min(cols - 1, u + r); ++x) row[x] = 0.0f;
    }
  }
  std::swap(depth_m, depth_out_);
  // The old input becomes scratch only when nobody else holds it.
  if (depth_out_.u && depth_out_.u->refcount > 1) depth_out_.release();
}

void KinectModel::ApplyRgb(cv::Mat& rgb, uint64_t seed) {
  const KinectModelOptions& o = options_;
  const int rows = rgb.rows, cols = rgb.cols;
  if (o.motion_blur_px > 1) cv::blur(rgb, rgb_blur_, cv::Size(o.motion_blur_px, 1));
  const cv::Mat& src = o.motion_blur_px > 1 ? rgb_blur_ : rgb;
  rgb_out_.create(rows, cols, CV_8UC3);
  FastRng rng(seed);
  const int16_t* noise = rgb_noise_.data();
  const bool noisy = o.rgb_noise_sigma > 0;
  const int sx = o.rgb_shift_x_px;
  for (int v = 0; v < rows; ++v) {
    const int sv = std::clamp(v - o.rgb_shift_y_px, 0, rows - 1);
    const uint8_t* in = src.ptr<uint8_t>(sv);
    uint8_t* out = rgb_out_.ptr<uint8_t>(v);
    for (int u = 0; u < cols; ++u) {
      const int su = u - sx;
      const uint8_t* p = in + 3 * (su < 0 ? 0 : (su >= cols ? cols - 1 : su));
      if (noisy) {
        const uint64_t bits = rng();  // three 16-bit fields, one per channel
        for (int ch = 0; ch < 3; ++ch) {
          const int value = p[ch] + noise[(bits >> (16 * ch)) & kNormalMask];
          out[3 * u + ch] = static_cast<uint8_t>(value < 0 ? 0 : (value > 255 ? 255 : value));
        }
      } else {
        out[3 * u] = p[0];
        out[3 * u + 1] = p[1];
        out[3 * u + 2] = p[2];
      }
    }
  }
  std::swap(rgb, rgb_out_);
  if (rgb_out_.u && rgb_out_.u->refcount > 1) rgb_out_.release();
}

KinectModelSource::KinectModelSource(std::unique_ptr<RgbdSource> inner,
                                     const KinectModelOptions& options, std::mt19937 rng)
    : inner_(std::move(inner)), model_(options), rng_(std::move(rng)) {
  WF_DEMAND(inner_ != nullptr);
}

std::optional<RgbdFrame> KinectModelSource::DoNext() {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (;;) {
    std::optional<RgbdFrame> frame = inner_->Next();
    if (!frame) return frame;
    if (model_.options().frame_drop_probability > 0 &&
        unit(rng_) < model_.options().frame_drop_probability) {
      continue;
    }
    model_.Apply(*frame, rng_);
    return frame;
  }
}

}  // namespace sensors
