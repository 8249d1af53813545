// The Kinect v1 model against its own configured statistics on synthetic scenes.
#include "sensors/kinect_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "common/error.h"

namespace sensors {
namespace {

// The model with no random dropouts or specks: the missing readings a test sees are the geometric ones.
KinectModelOptions WithoutRandomHoles() {
  KinectModelOptions o;
  o.dropout_probability = 0;
  o.speck_probability = 0;
  return o;
}

RgbdFrame Wall(double z_m) {
  RgbdFrame f;
  f.intrinsics = CameraIntrinsics::FromVerticalFov(640, 480, 0.8);
  f.rgb = cv::Mat(480, 640, CV_8UC3, cv::Scalar(100, 120, 140));
  f.depth_m = cv::Mat(480, 640, CV_32FC1, cv::Scalar(static_cast<float>(z_m)));
  return f;
}

// Expected standard deviation of the quantised reading of N(z, sigma) (exact, by summing over the
// disparity bins the model rounds to).
double QuantisedStd(const KinectModelOptions& o, double z, double sigma) {
  const double fb = o.focal_px * o.projector_baseline_m, s = o.disparity_step_px;
  const int k0 = static_cast<int>(std::round(fb / z / s));
  double w_sum = 0, m1 = 0, m2 = 0;
  for (int k = k0 - 200; k <= k0 + 200; ++k) {
    if (k <= 0) continue;
    // Depths that round to disparity k*s: fb/((k+0.5)s) .. fb/((k-0.5)s).
    const double lo = fb / ((k + 0.5) * s), hi = k > 0.5 ? fb / ((k - 0.5) * s) : 1e9;
    const double p = 0.5 * (std::erf((hi - z) / (sigma * std::sqrt(2))) -
                            std::erf((lo - z) / (sigma * std::sqrt(2))));
    const double zq = fb / (k * s);
    w_sum += p;
    m1 += p * zq;
    m2 += p * zq * zq;
  }
  m1 /= w_sum;
  return std::sqrt(m2 / w_sum - m1 * m1);
}

struct PatchStats {
  double mean = 0, std = 0;
  std::vector<float> distinct;
};

PatchStats Centre(const cv::Mat& depth, double truth) {
  PatchStats s;
  double sum = 0, sum2 = 0;
  long n = 0;
  std::map<float, int> values;
  for (int v = 140; v < 340; ++v) {
    for (int u = 220; u < 420; ++u) {
      const float z = depth.at<float>(v, u);
      if (z <= 0) continue;
      sum += z - truth;
      sum2 += (z - truth) * (z - truth);
      ++n;
      ++values[z];
    }
  }
  s.mean = sum / n;
  s.std = std::sqrt(sum2 / n - s.mean * s.mean);
  for (const auto& [z, c] : values) {
    if (c > 50) s.distinct.push_back(z);  // well-populated levels only
  }
  return s;
}

class WallNoise : public ::testing::TestWithParam<double> {};

TEST_P(WallNoise, AxialNoiseMatchesTheConfiguredModel) {
  const double z = GetParam();
  KinectModelOptions o = WithoutRandomHoles();
  o.max_range_m = 4.5;  // so the 4 m wall is inside the range
  o.disparity_step_px = 0;  // noise alone
  KinectModel model(o);
  std::mt19937 rng(11);
  RgbdFrame f = Wall(z);
  model.Apply(f, rng);
  const PatchStats s = Centre(f.depth_m, z);
  // Centre patch: incidence within ~17 degrees, where the angle term adds < 0.1 %.
  const double expected = o.SigmaZ(z, 0.0);
  EXPECT_NEAR(s.std, expected, 0.15 * expected) << "z = " << z;
  EXPECT_NEAR(s.mean, 0.0, 0.1 * expected);
}

TEST_P(WallNoise, QuantisedNoiseAndStepsMatchTheConfiguredModel) {
  const double z = GetParam();
  KinectModelOptions o;
  o.max_range_m = 4.5;
  KinectModel model(o);
  std::mt19937 rng(12);
  RgbdFrame f = Wall(z);
  model.Apply(f, rng);
  const PatchStats s = Centre(f.depth_m, z);
  const double expected = QuantisedStd(o, z, o.SigmaZ(z, 0.0));
  EXPECT_NEAR(s.std, expected, 0.15 * expected) << "z = " << z;
  // Steps between adjacent populated depth levels.
  ASSERT_GE(s.distinct.size(), 2u);
  std::vector<double> steps;
  for (size_t i = 1; i < s.distinct.size(); ++i) steps.push_back(s.distinct[i] - s.distinct[i - 1]);
  std::sort(steps.begin(), steps.end());
  const double step = steps[steps.size() / 2];
  EXPECT_NEAR(step, o.QuantisationStep(z), 0.10 * o.QuantisationStep(z)) << "z = " << z;
}

INSTANTIATE_TEST_SUITE_P(Ranges, WallNoise, ::testing::Values(1.0, 2.0, 3.0, 4.0));

TEST(KinectModel, StepsGrowWithTheSquareOfRange) {
  KinectModelOptions o;
  EXPECT_NEAR(o.QuantisationStep(1.0) * 1000, 2.87, 0.01);
  EXPECT_NEAR(o.QuantisationStep(3.0) / o.QuantisationStep(1.0), 9.0, 1e-9);
}

// A box at 1 m in front of a wall at 3 m, columns [300, 400).
RgbdFrame BoxInFrontOfWall() {
  RgbdFrame f = Wall(3.0);
  f.depth_m(cv::Rect(300, 100, 100, 280)).setTo(cv::Scalar(1.0f));
  return f;
}

int MissingRun(const cv::Mat& depth, int row, int from, int step) {
  int n = 0;
  for (int u = from; u >= 0 && u < depth.cols && depth.at<float>(row, u) == 0.0f; u += step) ++n;
  return n;
}

TEST(KinectModel, ProjectorShadowFallsLeftOfForegroundWithProjectorAtPlusX) {
  KinectModelOptions o = WithoutRandomHoles();
  o.edge_jitter_probability = 0;
  KinectModel model(o);
  std::mt19937 rng(3);
  RgbdFrame f = BoxInFrontOfWall();
  const double fx = f.intrinsics.fx;
  model.Apply(f, rng);
  const double expected = fx * o.projector_baseline_m * (1.0 / 1.0 - 1.0 / 3.0);
  for (int row : {150, 240, 330}) {
    // Left of the box's left edge (u = 299 going left): a band of the expected width.
    EXPECT_NEAR(MissingRun(f.depth_m, row, 299, -1), expected, 1.5) << "row " << row;
    // Right of the box's right edge: no shadow.
    EXPECT_EQ(MissingRun(f.depth_m, row, 400, +1), 0) << "row " << row;
    EXPECT_GT(f.depth_m.at<float>(row, 350), 0.9f);
  }
}

TEST(KinectModel, ProjectorAtMinusXMirrorsTheShadow) {
  KinectModelOptions o;
  o.projector_side = ProjectorSide::kMinusX;
  o.dropout_probability = 0;
  o.speck_probability = 0;
  o.edge_jitter_probability = 0;
  KinectModel model(o);
  std::mt19937 rng(3);
  RgbdFrame f = BoxInFrontOfWall();
  const double expected = f.intrinsics.fx * o.projector_baseline_m * (2.0 / 3.0);
  model.Apply(f, rng);
  EXPECT_NEAR(MissingRun(f.depth_m, 240, 400, +1), expected, 1.5);
  EXPECT_EQ(MissingRun(f.depth_m, 240, 299, -1), 0);
}

TEST(KinectModel, RangeGlancingIncidenceAndDropouts) {
  KinectModelOptions o;
  o.dropout_probability = 0.01;
  o.speck_probability = 0;
  KinectModel model(o);
  std::mt19937 rng(5);
  RgbdFrame near = Wall(0.6), far = Wall(4.2), mid = Wall(2.0);
  model.Apply(near, rng);
  model.Apply(far, rng);
  model.Apply(mid, rng);
  EXPECT_EQ(cv::countNonZero(near.depth_m), 0);
  EXPECT_EQ(cv::countNonZero(far.depth_m), 0);
  const double missing = 1.0 - cv::countNonZero(mid.depth_m) / (640.0 * 480.0);
  EXPECT_NEAR(missing, 0.01, 0.002);
  // Near mode reads 0.6 m.
  KinectModelOptions nm = o;
  nm.min_range_m = 0.5;
  KinectModel near_mode(nm);
  RgbdFrame near2 = Wall(0.6);
  near_mode.Apply(near2, rng);
  EXPECT_GT(cv::countNonZero(near2.depth_m), 0.95 * 640 * 480);
  // A floor seen at a glancing angle: depth grows steeply with rows above the horizon.
  RgbdFrame floor = Wall(1.0);
  const CameraIntrinsics& k = floor.intrinsics;
  for (int v = 0; v < 480; ++v) {
    // Plane y = 0.5 m below the camera: z = 0.5 fy / (v - cy) for v > cy.
    const double dv = v - k.cy;
    floor.depth_m.row(v).setTo(cv::Scalar(dv > 0 ? static_cast<float>(0.5 * k.fy / dv) : 0.0f));
  }
  KinectModelOptions wide = o;
  wide.max_range_m = 100;
  wide.dropout_probability = 0;
  KinectModel glancing(wide);
  glancing.Apply(floor, rng);
  // Incidence = atan(z / 0.5): beyond 75 degrees where z > 1.87 m, i.e. rows with v - cy < ~0.27 fy.
  const int v_far = static_cast<int>(k.cy + 0.5 * k.fy / 3.0);  // z = 3 m, 80 degrees
  const int v_near = static_cast<int>(k.cy + 0.5 * k.fy / 1.5);  // z = 1.5 m, 72 degrees
  EXPECT_EQ(cv::countNonZero(floor.depth_m.row(v_far)), 0);
  EXPECT_GT(cv::countNonZero(floor.depth_m.row(v_near)), 600);
}

TEST(KinectModel, SameSeedSameOutputAndInputUntouched) {
  KinectModel a(KinectModelOptions{}), b(KinectModelOptions{});
  std::mt19937 ra(9), rb(9);
  RgbdFrame fa = BoxInFrontOfWall(), fb = BoxInFrontOfWall();
  const cv::Mat clean = fa.depth_m;  // shares pixels with fa before Apply
  const cv::Mat clean_copy = clean.clone();
  a.Apply(fa, ra);
  b.Apply(fb, rb);
  EXPECT_EQ(cv::norm(fa.depth_m, fb.depth_m, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(fa.rgb, fb.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(fa.timestamp, fb.timestamp);
  EXPECT_EQ(cv::norm(clean, clean_copy, cv::NORM_INF), 0.0);
  // A second frame must not write into the first frame's buffers either.
  const cv::Mat first = fa.depth_m.clone();
  RgbdFrame fc = BoxInFrontOfWall();
  a.Apply(fc, ra);
  EXPECT_EQ(cv::norm(fa.depth_m, first, cv::NORM_INF), 0.0);
}

// Widths and heights that are not a multiple of the model's vector width, a foreground box reaching the
// last column: the same statistics as a 640x480 frame, and the right-most columns still read.
TEST(KinectModel, OddSizedFramesKeepTheModel) {
  KinectModelOptions o = WithoutRandomHoles();
  o.edge_jitter_probability = 0;
  o.disparity_step_px = 0;
  KinectModel model(o);
  std::mt19937 rng(21);
  RgbdFrame f;
  f.intrinsics = CameraIntrinsics::FromVerticalFov(637, 479, 0.8);
  f.rgb = cv::Mat(479, 637, CV_8UC3, cv::Scalar(100, 120, 140));
  f.depth_m = cv::Mat(479, 637, CV_32FC1, cv::Scalar(3.0f));
  f.depth_m(cv::Rect(500, 100, 137, 280)).setTo(cv::Scalar(1.0f));  // box up to the last column
  model.Apply(f, rng);
  ASSERT_EQ(f.depth_m.size(), cv::Size(637, 479));
  ASSERT_EQ(f.rgb.size(), cv::Size(637, 479));
  const double expected = f.intrinsics.fx * o.projector_baseline_m * (2.0 / 3.0);
  for (int row : {150, 240, 330}) {
    EXPECT_NEAR(MissingRun(f.depth_m, row, 499, -1), expected, 1.5) << "row " << row;
    for (int u = 630; u < 637; ++u) EXPECT_NEAR(f.depth_m.at<float>(row, u), 1.0f, 0.02f) << u;
  }
  // Noise on the wall part of the last rows and columns.
  double sum = 0, sum2 = 0;
  long n = 0;
  for (int v = 400; v < 479; ++v) {
    for (int u = 560; u < 637; ++u) {
      const float z = f.depth_m.at<float>(v, u);
      ASSERT_GT(z, 0.0f) << v << ", " << u;
      sum += z - 3.0;
      sum2 += (z - 3.0) * (z - 3.0);
      ++n;
    }
  }
  const double mean = sum / n, sigma = o.SigmaZ(3.0, 0.0);
  EXPECT_NEAR(std::sqrt(sum2 / n - mean * mean), sigma, 0.15 * sigma);
}

// Beside a vertical step (2 m left, 3 m right, no shadow on that side), an edge pixel takes each of its
// four neighbours with probability edge_jitter_probability / 4, so one across the step 1/8 of the time.
TEST(KinectModel, LateralJitterTakesARandomNeighbour) {
  KinectModelOptions o = WithoutRandomHoles();
  o.edge_jitter_probability = 0.5;
  KinectModel model(o);
  std::mt19937 rng(8);
  int left_far = 0, right_near = 0, inner_changed = 0, rows = 0;
  for (int frame = 0; frame < 4; ++frame) {
    RgbdFrame f = Wall(2.0);
    f.depth_m(cv::Rect(320, 0, 320, 480)).setTo(cv::Scalar(3.0f));
    model.Apply(f, rng);
    for (int v = 1; v < 479; ++v, ++rows) {
      left_far += f.depth_m.at<float>(v, 319) > 2.5f;
      right_near += f.depth_m.at<float>(v, 320) > 0 && f.depth_m.at<float>(v, 320) < 2.5f;
      inner_changed += f.depth_m.at<float>(v, 318) > 2.5f || f.depth_m.at<float>(v, 321) < 2.5f;
    }
  }
  EXPECT_NEAR(static_cast<double>(left_far) / rows, 0.125, 0.03);
  EXPECT_NEAR(static_cast<double>(right_near) / rows, 0.125, 0.03);
  EXPECT_EQ(inner_changed, 0);  // one pixel from the step is no edge
}

// Specks: seeds at rate speck_probability grow to (2r+1)^2 squares of missing readings.
TEST(KinectModel, SpecksCoverTheExpectedFraction) {
  KinectModelOptions o;
  o.dropout_probability = 0;
  o.speck_probability = 0.002;
  o.speck_radius_px = 1;
  KinectModel model(o);
  std::mt19937 rng(4);
  RgbdFrame f = Wall(2.0);
  model.Apply(f, rng);
  const double missing = 1.0 - cv::countNonZero(f.depth_m) / (640.0 * 480.0);
  const double expected = 1.0 - std::pow(1.0 - o.speck_probability, 9);  // 0.0178
  EXPECT_NEAR(missing, expected, 0.15 * expected);
}

TEST(KinectModel, RgbShiftNoiseAndBlur) {
  KinectModelOptions o;
  o.rgb_noise_sigma = 5.0;
  o.rgb_shift_x_px = 2;
  KinectModel model(o);
  std::mt19937 rng(1);
  RgbdFrame f = Wall(2.0);
  for (int u = 0; u < 640; ++u) f.rgb.col(u).setTo(cv::Scalar(u % 200, 50, 50));
  const cv::Mat before = f.rgb.clone();
  model.Apply(f, rng);
  cv::Mat diff;
  cv::Mat shifted = before.clone();
  before(cv::Rect(0, 0, 638, 480)).copyTo(shifted(cv::Rect(2, 0, 638, 480)));
  cv::Mat a, b;
  f.rgb.convertTo(a, CV_32F);
  shifted.convertTo(b, CV_32F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(a(cv::Rect(10, 0, 600, 480)) - b(cv::Rect(10, 0, 600, 480)), mean, stddev);
  EXPECT_NEAR(stddev[1], 5.0, 0.5);  // green channel: noise only if the shift is right
  EXPECT_NEAR(mean[1], 0.0, 0.2);
}

TEST(KinectModel, OptionsNameTheBadField) {
  KinectModelOptions o;
  o.min_range_m = 5.0;
  try {
    o.Validate();
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("kinect.min_range_m"), std::string::npos);
  }
}

}  // namespace
}  // namespace sensors
