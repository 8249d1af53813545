#include "sensors/kinect_model.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>
#if defined(__SSE__)
#include <xmmintrin.h>
#endif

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

// Four-lane vectors (GCC/Clang vector extensions, one SSE register on x86-64). The depth passes use
// them rather than plain loops because GCC, under its default -ftrapping-math, does not vectorise a
// loop whose selects guard a division or a float-to-int conversion.
constexpr int kLanes = 4;
typedef float VecF __attribute__((vector_size(4 * kLanes)));
typedef int32_t VecI __attribute__((vector_size(4 * kLanes)));
typedef uint32_t VecU __attribute__((vector_size(4 * kLanes)));

template <class V, class T>
V Load(const T* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class T, class V>
void Store(T* p, const V& v) {
  std::memcpy(p, &v, sizeof v);
}
VecF Abs(VecF x) {
  VecI bits;
  std::memcpy(&bits, &x, sizeof x);
  bits &= 0x7fffffff;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}
VecF Splat(float x) { return VecF{} + x; }
VecI Splat(int32_t x) { return VecI{} + x; }
// a < b ? a : b and a > b ? a : b per lane (b where either is NaN), which are exactly SSE's minps
// and maxps; GCC does not emit those for the selects by itself.
#if defined(__SSE__)
VecF Min(VecF a, VecF b) { return _mm_min_ps(a, b); }
VecF Max(VecF a, VecF b) { return _mm_max_ps(a, b); }
#else
VecF Min(VecF a, VecF b) { return a < b ? a : b; }
VecF Max(VecF a, VecF b) { return a > b ? a : b; }
#endif
VecF Min(VecF a, float b) { return Min(a, Splat(b)); }
VecF Max(VecF a, float b) { return Max(a, Splat(b)); }
VecF Sqrt(VecF x) {
  for (int l = 0; l < kLanes; ++l) x[l] = std::sqrt(x[l]);
  return x;
}

// An AVX2 build of a function beside the baseline one, chosen at load time (x86-64 only; elsewhere,
// e.g. an ARM board on the rig, just the one build).
#if defined(__x86_64__)
#define WF_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define WF_AVX2_CLONES
#endif

// kLanes xoshiro128** streams (Blackman and Vigna) side by side in one vector, seeded from a
// FastRng: filling a buffer costs a few vector instructions per kLanes words. Word i comes from
// lane i % kLanes.
class LaneRng {
 public:
  explicit LaneRng(FastRng& seeder) {
    uint32_t init[4][kLanes];
    for (int l = 0; l < kLanes; ++l) {
      const uint64_t a = seeder() | 1;  // never an all-zero state
      const uint64_t b = seeder();
      init[0][l] = static_cast<uint32_t>(a);
      init[1][l] = static_cast<uint32_t>(a >> 32);
      init[2][l] = static_cast<uint32_t>(b);
      init[3][l] = static_cast<uint32_t>(b >> 32);
    }
    std::memcpy(&s0_, init[0], sizeof(Vec));
    std::memcpy(&s1_, init[1], sizeof(Vec));
    std::memcpy(&s2_, init[2], sizeof(Vec));
    std::memcpy(&s3_, init[3], sizeof(Vec));
  }
  // Writes n words (n a multiple of kLanes), each and-ed with mask, as 4 n bytes at out.
  void Fill(void* out, int n, uint32_t mask = ~0u) {
    Vec s0 = s0_, s1 = s1_, s2 = s2_, s3 = s3_;
    unsigned char* bytes = static_cast<unsigned char*>(out);
    for (int i = 0; i < n; i += kLanes) {
      const Vec x = s1 * 5u;
      const Vec y = ((x << 7) | (x >> 25)) * 9u;
      const Vec t = s1 << 9;
      s2 ^= s0;
      s3 ^= s1;
      s1 ^= s2;
      s0 ^= s3;
      s2 ^= t;
      s3 = (s3 << 11) | (s3 >> 21);
      const Vec masked = y & mask;
      std::memcpy(bytes + 4 * static_cast<size_t>(i), &masked, sizeof(Vec));
    }
    s0_ = s0;
    s1_ = s1;
    s2_ = s2;
    s3_ = s3;
  }

 private:
  using Vec = VecU;
  Vec s0_, s1_, s2_, s3_;
};

// m[i] = the minimum of x over the indices after i (from_after) or before i, +inf where there is
// none; x and m hold a whole number of vectors, n <= their size, x past n is ignored. Vector by
// vector: a scan inside the vector that does not wait for the running minimum, then one min with
// it, so the dependency chain from vector to vector is a single min.
void ExclusiveRunningMin(const float* x, float* m, int n, bool from_after) {
  const VecF inf = Splat(std::numeric_limits<float>::infinity());
  const VecI iota = {0, 1, 2, 3};
  VecF running = inf;
  const int last = (n - 1) / kLanes * kLanes;
  if (from_after) {
    for (int i = last; i >= 0; i -= kLanes) {
      VecF v = Load<VecF>(x + i);
      v = iota + i < n ? v : inf;
      // Inclusive minimum over lanes >= l, then shifted by one lane for the exclusive one.
      VecF s = Min(v, __builtin_shuffle(v, inf, VecI{1, 2, 3, 4}));
      s = Min(s, __builtin_shuffle(s, inf, VecI{2, 3, 4, 4}));
      Store(m + i, Min(__builtin_shuffle(s, inf, VecI{1, 2, 3, 4}), running));
      running = Min(running, __builtin_shuffle(s, VecI{0, 0, 0, 0}));
    }
  } else {
    for (int i = 0; i <= last; i += kLanes) {
      VecF v = Load<VecF>(x + i);
      v = iota + i < n ? v : inf;
      VecF s = Min(v, __builtin_shuffle(inf, v, VecI{0, 4, 5, 6}));  // inclusive, lanes <= l
      s = Min(s, __builtin_shuffle(inf, s, VecI{0, 0, 4, 5}));
      Store(m + i, Min(__builtin_shuffle(inf, s, VecI{0, 4, 5, 6}), running));
      running = Min(running, __builtin_shuffle(s, VecI{3, 3, 3, 3}));
    }
  }
}

// Calls f(i) for the indices i in [0, n) of a Bernoulli(p) process, drawing the geometric gaps
// between them, in increasing order.
template <class F>
void ForEachBernoulli(FastRng& rng, double p, int64_t n, F&& f) {
  if (!(p > 0)) return;
  if (p >= 1) {
    for (int64_t i = 0; i < n; ++i) f(i);
    return;
  }
  const double inv_log_q = 1.0 / std::log1p(-p);
  double i = -1;
  for (;;) {
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1)
    i += std::floor(std::log1p(-u) * inv_log_q) + 1;                // P(gap = k) = (1-p)^k p
    if (i >= static_cast<double>(n)) return;
    f(static_cast<int64_t>(i));
  }
}

// out[i] = clamp(out[i] + noise[i], 0, 255), in 16-bit arithmetic so that GCC vectorises it with
// SSE2's 16-bit min/max and a saturating pack (16 samples per step).
void AddSaturated(uint8_t* __restrict out, const int16_t* __restrict noise, int n) {
  for (int i = 0; i < n; ++i) {
    int16_t s = static_cast<int16_t>(out[i] + noise[i]);
    s = s < 0 ? int16_t{0} : s;
    s = s > 255 ? int16_t{255} : s;
    out[i] = static_cast<uint8_t>(s);
  }
}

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
                                 4.374664141464968e+00,  2.938163982698783e+00};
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
  Check(motion_blur_px >= 0 && motion_blur_px <= 64, "motion_blur_px", motion_blur_px,
        "in [0, 64]");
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

/* Depth, row by row, in passes over padded row buffers written with the vectors above; only the
   two table look-ups (noise quantile, angle term) are scalar. Each row's 1 / z is computed once.
   Shadow: with the projector at +x, a point at column u and depth z lands on projector column
   u_p = u - f b / z. Along an unoccluded surface u_p grows with u, so a pixel whose u_p exceeds the
   smallest u_p to its right is hidden from the projector by a nearer surface. With the projector at
   -x the same holds for -(u + f b / z) scanned from the left.
   Dropout and speck seeds are Bernoulli processes over the frame, drawn as geometric gaps (a few
   hundred draws per frame instead of one per pixel).
   WF_AVX2_CLONES adds an AVX2 build of the function, picked at load time where the CPU has it (VEX
   three-operand forms, blend selects, ~10 % faster). AVX2 does not bring FMA, so both builds do the
   same IEEE operations and give byte-identical output. */
WF_AVX2_CLONES void KinectModel::ApplyDepth(cv::Mat& depth_m, const CameraIntrinsics& k,
                                            uint64_t seed) {
  const KinectModelOptions& o = options_;
  const int rows = depth_m.rows, cols = depth_m.cols;
  const int cols_padded = (cols + kLanes - 1) / kLanes * kLanes;
  const int padded_size = cols_padded + 2 * kLanes;
  depth_out_.create(rows, cols, CV_32FC1);
  // Row copies with one column before and kLanes after (zeros past the repeated end pixel).
  for (std::vector<float>* b : {&z_pad_, &z_up_pad_, &z_dn_pad_, &ray_x_, &ray_x2_}) {
    b->assign(padded_size, 0.0f);
  }
  inv_z_rows_.assign(3 * padded_size, 0.0f);
  for (std::vector<float>* b :
       {&proj_, &proj_min_, &z_sel_, &inv_z_sel_, &angle_of_pixel_, &normal_of_pixel_, &out_row_}) {
    b->resize(cols_padded);
  }
  angle_index_.resize(cols_padded);
  words_.resize(cols_padded);
  speck_seeds_.clear();
  FastRng rng(seed);
  LaneRng lanes(rng);

  const double fx = k.fx > 0 ? k.fx : o.focal_px;
  const double fy = k.fy > 0 ? k.fy : o.focal_px;
  const float shift_fb = static_cast<float>(fx * o.projector_baseline_m);
  const float tol = static_cast<float>(o.shadow_tolerance_px);
  const float fb_device = static_cast<float>(o.focal_px * o.projector_baseline_m);
  const float step = static_cast<float>(o.disparity_step_px);
  const float fb_over_step = step > 0 ? fb_device / step : 0.0f;
  // Codes from 1 up to the one for 5 cm read fb / (code step); code 0 (infinite depth) and beyond
  // read 0.
  const int max_code = step > 0 ? static_cast<int>(fb_over_step / 0.05f) + 1 : 0;
  const float max_code_f = static_cast<float>(max_code);
  const float zmin = static_cast<float>(o.min_range_m), zmax = static_cast<float>(o.max_range_m);
  const float cos2_max =
      static_cast<float>(std::cos(o.max_incidence_rad) * std::cos(o.max_incidence_rad));
  const float edge_ratio = static_cast<float>(o.edge_jump_ratio);
  const float sa = static_cast<float>(o.sigma_a_m), sb = static_cast<float>(o.sigma_b_per_m);
  const float z0 = static_cast<float>(o.sigma_z0_m), sc = static_cast<float>(o.sigma_angle_m);
  const int32_t jitter_threshold = static_cast<int32_t>(o.edge_jitter_probability * 65536.0);
  const float fx_f = static_cast<float>(fx), fy_f = static_cast<float>(fy);
  const float inv_fx = static_cast<float>(1.0 / fx), inv_fy = static_cast<float>(1.0 / fy);
  const float cx = static_cast<float>(k.cx), cy = static_cast<float>(k.cy);
  const bool plus_x = o.projector_side == ProjectorSide::kPlusX;
  const float sign = plus_x ? 1.0f : -1.0f;
  const float* angle = angle_term_.data();
  const float* normal = normal_table_.data();
  const float inf = std::numeric_limits<float>::infinity();
  const VecF lane_index = {0, 1, 2, 3};

  // Ray x / z of each column and its square.
  float* ray_x = ray_x_.data();
  float* ray_x2 = ray_x2_.data();
  for (int u = 0; u < cols_padded; ++u) {
    ray_x[u] = (static_cast<float>(u) - cx) * inv_fx;
    ray_x2[u] = ray_x[u] * ray_x[u];
  }

  // 1 / z of rows v - 1, v, v + 1 (0 where z <= 0), padded like z_pad_; row r lives in slot r % 3
  // and is computed once, when it first becomes the row below.
  auto inv_z_row = [&](int r) { return inv_z_rows_.data() + (r % 3) * padded_size + 1; };
  auto compute_inv_z = [&](int r) {
    const float* z = depth_m.ptr<float>(r);
    float* inv = inv_z_row(r);
    std::copy(z, z + cols, inv);
    for (int u = 0; u < cols_padded; u += kLanes) {
      const VecF zz = Load<VecF>(inv + u);
      const VecI has = zz > 0.0f;
      Store(inv + u, has ? 1.0f / (has ? zz : Splat(1.0f)) : Splat(0.0f));
    }
    inv[-1] = inv[0];
    inv[cols] = inv[cols - 1];
    for (int u = cols + 1; u < cols_padded + kLanes; ++u) inv[u] = 0.0f;
  };
  compute_inv_z(0);

  float* zc = z_pad_.data() + 1;
  float* proj = proj_.data();
  float* proj_min = proj_min_.data();
  float* z_sel = z_sel_.data();
  float* inv_z_sel = inv_z_sel_.data();
  int32_t* angle_index = angle_index_.data();
  float* angle_px = angle_of_pixel_.data();
  float* normal_px = normal_of_pixel_.data();
  uint32_t* words = words_.data();

  for (int v = 0; v < rows; ++v) {
    const float* z_row = depth_m.ptr<float>(v);
    std::copy(z_row, z_row + cols, zc);
    zc[-1] = z_row[0];
    zc[cols] = z_row[cols - 1];
    // The rows above and below are read in place unless the last vector would run past them.
    const int v_up = std::max(v - 1, 0), v_dn = std::min(v + 1, rows - 1);
    const float* zu_row = depth_m.ptr<float>(v_up);
    const float* zd_row = depth_m.ptr<float>(v_dn);
    if (cols != cols_padded) {
      zu_row = std::copy(zu_row, zu_row + cols, z_up_pad_.data()) - cols;
      zd_row = std::copy(zd_row, zd_row + cols, z_dn_pad_.data()) - cols;
    }
    if (v_dn != v) compute_inv_z(v_dn);
    const float* inv_c = inv_z_row(v);
    float* out_row = cols == cols_padded ? depth_out_.ptr<float>(v) : out_row_.data();
    // One word per pixel: bits 0-11 noise quantile, 12-27 jitter draw, 28-29 jitter neighbour.
    lanes.Fill(words, cols_padded);

    // Projector columns, signed so that a shadowed pixel's value exceeds the running minimum of the
    // values on the projector's side of it; pixels without depth take no part (+inf).
    for (int u = 0; u < cols_padded; u += kLanes) {
      const VecF column = lane_index + static_cast<float>(u);
      const VecF p = sign * column - shift_fb * Load<VecF>(inv_c + u);
      Store(proj + u, Load<VecF>(zc + u) > 0.0f ? p : Splat(inf));
    }
    ExclusiveRunningMin(proj, proj_min, cols, plus_x);

    // Shadow, edges, lateral jitter, incidence, range: the depth the pixel reads before noise (0 =
    // none), its inverse and the index of its angle term.
    const float py = (static_cast<float>(v) - cy) * inv_fy;
    const float ray_norm2_y = py * py + 1.0f;
    for (int u = 0; u < cols_padded; u += kLanes) {
      const VecF z = Load<VecF>(zc + u), zl = Load<VecF>(zc + u - 1), zr = Load<VecF>(zc + u + 1);
      const VecF zu = Load<VecF>(zu_row + u), zd = Load<VecF>(zd_row + u);
      const VecU bits = Load<VecU>(words + u);
      const VecF jump = edge_ratio * z;
      const VecI edge =
          (Abs(zl - z) > jump) | (Abs(zr - z) > jump) | (Abs(zu - z) > jump) | (Abs(zd - z) > jump);
      const VecI shadow = Load<VecF>(proj + u) > Load<VecF>(proj_min + u) + tol;
      /* Incidence from the normal of the back-projected neighbours, t_u x t_v with
         t_u = P(u+1) - P(u-1) = (zr - zl) r + (zr + zl) / fx e_x (r the pixel's ray (x, y, 1)), t_v
         likewise: times fx fy it is n = (-A, -B, A x + B y + C) with A = fx (zr - zl)(zd + zu),
         B = fy (zd - zu)(zr + zl), C = (zr + zl)(zd + zu), and n . r = C. A degenerate normal
         (n = 0 needs zero depth, never in range) reads as glancing. */
      const VecF x = Load<VecF>(ray_x + u);
      const VecF sum_u = zr + zl, sum_v = zd + zu;
      const VecF a = fx_f * (zr - zl) * sum_v, b = fy_f * (zd - zu) * sum_u, c = sum_u * sum_v;
      const VecF t = a * x + b * py + c;
      const VecF n2 = (a * a + b * b + t * t) * (Load<VecF>(ray_x2 + u) + ray_norm2_y);
      const VecF cos2 = c * c / Max(n2, std::numeric_limits<float>::min());
      // Lateral jitter: an edge pixel takes a random 4-neighbour's depth (the edge moves by a
      // pixel).
      const VecI jittered =
          edge & (__builtin_convertvector((bits >> 12) & 0xffffu, VecI) < jitter_threshold);
      const VecI pick_lr = (bits << 3) >= (1u << 31), pick_ud = (bits << 2) >= (1u << 31);
      const VecF z_nb = pick_ud ? (pick_lr ? zd : zu) : (pick_lr ? zr : zl);
      const VecF zs = jittered ? z_nb : z;
      const VecI glancing = ~edge & (cos2 < cos2_max);
      const VecI reads =
          (z >= zmin) & (z <= zmax) & (zs >= zmin) & (zs <= zmax) & ~glancing & ~shadow;
      Store(z_sel + u, reads ? zs : Splat(0.0f));
      // 1 / z of the pixel itself: it only scales the angle term, which is 0 where jitter applies.
      Store(inv_z_sel + u, reads ? Load<VecF>(inv_c + u) : Splat(0.0f));
      // Edge pixels have no usable normal: angle term 0 (the table's last entry, theta = 0).
      VecF c2 = Max(Min(cos2, 1.0f), 0.0f);
      c2 = edge ? Splat(1.0f) : c2;
      Store(angle_index + u, __builtin_convertvector(c2 * (kAngleTableSize - 1) + 0.5f, VecI));
    }

    for (int u = 0; u < cols_padded; ++u) {
      angle_px[u] = angle[angle_index[u]];
      normal_px[u] = normal[words[u] & kNormalMask];
    }

    // Axial noise and disparity quantisation.
    for (int u = 0; u < cols_padded; u += kLanes) {
      const VecF zs = Load<VecF>(z_sel + u), inv_z = Load<VecF>(inv_z_sel + u);
      const VecF dz = zs - z0;
      const VecF sigma = sa + sb * dz * dz + sc * Sqrt(inv_z) * Load<VecF>(angle_px + u);
      const VecF e = sigma * Load<VecF>(normal_px + u);
      VecF zn = zs + e;
      if (step > 0) {
        // Disparity code round(f b / (z step)); below 1 mm the code is past max_code either way.
        const VecF raw_code = fb_over_step / Max(zn, 0.001f) + 0.5f;
        const VecF code = zn > 0.0f ? Min(raw_code, max_code_f) : Splat(0.0f);
        const VecI kq = __builtin_convertvector(code, VecI);
        const VecI coded = (kq >= 1) & (kq < max_code);
        const VecF zq = fb_over_step / __builtin_convertvector(coded ? kq : Splat(1), VecF);
        zn = coded ? zq : Splat(0.0f);
      }
      Store(out_row + u, (zs > 0.0f) & (zn > 0.0f) & (zn < 1e4f) ? zn : Splat(0.0f));
    }
    if (cols != cols_padded) std::copy(out_row, out_row + cols, depth_out_.ptr<float>(v));
  }

  // Speck seeds (only where a reading survived), then random dropout, then the specks grow.
  const int64_t pixels = static_cast<int64_t>(rows) * cols;
  float* all = depth_out_.ptr<float>(0);  // created continuous
  ForEachBernoulli(rng, o.speck_probability, pixels, [&](int64_t i) {
    if (all[i] != 0.0f) speck_seeds_.push_back(i);
  });
  ForEachBernoulli(rng, o.dropout_probability, pixels, [&](int64_t i) { all[i] = 0.0f; });
  const int r = o.speck_radius_px;
  for (int64_t idx : speck_seeds_) {
    const int v = static_cast<int>(idx / cols), u = static_cast<int>(idx % cols);
    for (int y = std::max(0, v - r); y <= std::min(rows - 1, v + r); ++y) {
      float* row = depth_out_.ptr<float>(y);
      for (int x = std::max(0, u - r); x <= std::min(cols - 1, u + r); ++x) row[x] = 0.0f;
    }
  }
  std::swap(depth_m, depth_out_);
  // The old input becomes scratch only when nobody else holds it.
  if (depth_out_.u && depth_out_.u->refcount > 1) depth_out_.release();
}

/* RGB: the registration shift is a row copy with the end pixels repeated; the noise is one quantile
   look-up per channel sample (two per random word), added with saturation in 16-bit vectors. */
WF_AVX2_CLONES void KinectModel::ApplyRgb(cv::Mat& rgb, uint64_t seed) {
  const KinectModelOptions& o = options_;
  const int rows = rgb.rows, cols = rgb.cols;
  if (o.motion_blur_px > 1) cv::blur(rgb, rgb_blur_, cv::Size(o.motion_blur_px, 1));
  const cv::Mat& src = o.motion_blur_px > 1 ? rgb_blur_ : rgb;
  rgb_out_.create(rows, cols, CV_8UC3);
  FastRng rng(seed);
  LaneRng lanes(rng);
  const int samples = 3 * cols;
  // Two 12-bit quantile indices per random word.
  const int words_per_row = ((samples + 1) / 2 + kLanes - 1) / kLanes * kLanes;
  rgb_index_.resize(2 * words_per_row);
  rgb_noise_row_.resize(2 * words_per_row);
  uint16_t* index = rgb_index_.data();
  int16_t* noise_row = rgb_noise_row_.data();
  const int16_t* noise = rgb_noise_.data();
  const bool noisy = o.rgb_noise_sigma > 0;
  const int sx = o.rgb_shift_x_px;
  // Output columns [u0, u1) copy input columns [u0 - sx, u1 - sx); the others repeat an end pixel.
  const int u0 = std::clamp(sx, 0, cols), u1 = std::clamp(cols + sx, 0, cols);
  for (int v = 0; v < rows; ++v) {
    const int sv = std::clamp(v - o.rgb_shift_y_px, 0, rows - 1);
    const uint8_t* in = src.ptr<uint8_t>(sv);
    uint8_t* out = rgb_out_.ptr<uint8_t>(v);
    for (int u = 0; u < cols; ++u) {
      if (u == u0 && u1 > u0) {
        std::memcpy(out + 3 * u0, in + 3 * (u0 - sx), 3 * static_cast<size_t>(u1 - u0));
        u = u1 - 1;
        continue;
      }
      const uint8_t* p = in + 3 * std::clamp(u - sx, 0, cols - 1);
      out[3 * u] = p[0];
      out[3 * u + 1] = p[1];
      out[3 * u + 2] = p[2];
    }
    if (!noisy) continue;
    lanes.Fill(index, words_per_row, (kNormalMask << 16) | kNormalMask);
    for (int i = 0; i < samples; ++i) noise_row[i] = noise[index[i]];  // scalar look-ups
    AddSaturated(out, noise_row, samples);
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
