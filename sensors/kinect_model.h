// A Kinect v1 (PrimeSense structured light) model that turns clean simulated frames into frames that fail
// the way the device fails.
//
// Geometry. The IR camera is the frame's camera. The projector sits `projector_baseline_m` (7.5 cm) beside
// it along the camera's +x axis (image right; on the real device, seen from behind, the projector is to
// the right of the IR camera, i.e. on the left when you face the Kinect). The projector's shadow therefore
// falls on the background to the LEFT (smaller u) of a foreground edge, a band
// fx * b * (1/z_fg - 1/z_bg) pixels wide. `ProjectorSide::kMinusX` mirrors this.
//
// Depth, per pixel, in this order (z = the clean depth):
//  1. missing (0) when z is 0, outside [min_range_m, max_range_m] (true depth, so noise does not bias the
//     range cut), in the projector's shadow, or at an incidence angle above max_incidence_rad;
//  2. lateral jitter: beside a depth edge (a neighbour differs by more than edge_jump_ratio * z) the pixel
//     takes a random 4-neighbour's depth with probability edge_jitter_probability;
//  3. axial noise: z += N(0, sigma_z), sigma_z = a + b (z - z0)^2 + c / sqrt(z) * theta^2 / (pi/2 - theta)^2
//     (Nguyen, Izadi, Lovell 2012; theta = angle between the surface normal and the viewing ray);
//  4. quantisation: disparity d = f b / z in pixels of the DEVICE's IR camera (focal_px, 580), rounded to
//     1/8 pixel, z = f b / d. The step is z^2 / (8 f b): 2.9 mm at 1 m, 11.5 mm at 2 m, 26 mm at 3 m;
//  5. random dropout and small square specks of missing readings (seeded only where a reading survived).
// RGB: a constant residual misregistration (integer pixel shift), Gaussian noise per channel, an optional
// horizontal motion blur. Timestamps: Gaussian jitter, never earlier than the previous frame's; the
// decorator also drops frames with probability frame_drop_probability.
//
// Randomness: each Apply() draws two 64-bit seeds (depth, RGB) and one timestamp jitter from the generator
// passed in; the pixels' draws come from local generators started from those seeds (xoshiro128** streams,
// one 32-bit word per depth pixel, two RGB samples per word; dropouts and specks as geometric gaps), so
// the same generator state gives byte-identical output. Noise is drawn from 4096 quantiles of N(0, 1),
// tails cut at 3.5 sigma. Cost: a few vectorised passes over each depth row and one over each RGB row,
// one thread, no allocation after the first frame of a given size.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "sensors/rgbd_source.h"

namespace sensors {

enum class ProjectorSide { kPlusX, kMinusX };

struct KinectModelOptions {
  // Structured-light geometry.
  double focal_px = 580.0;              // device IR focal length used for quantisation, (0, 5000]
  double projector_baseline_m = 0.075;  // IR camera to projector, (0, 1]
  ProjectorSide projector_side = ProjectorSide::kPlusX;
  double disparity_step_px = 0.125;     // 1/8 pixel; 0 turns quantisation off; [0, 1]
  // Range (true depth). Near mode: min_range_m = 0.5.
  double min_range_m = 0.8;  // [0, max_range_m)
  double max_range_m = 4.0;
  // Axial noise sigma_z = sigma_a_m + sigma_b_per_m * (z - sigma_z0_m)^2 + angle term.
  double sigma_a_m = 0.0012;  // >= 0
  double sigma_b_per_m = 0.0019;
  double sigma_z0_m = 0.4;
  double sigma_angle_m = 0.0001;  // coefficient c of the incidence term, >= 0
  double max_incidence_rad = 1.309;  // 75 degrees; beyond it, no reading; (0, pi/2]
  // Edges and dropouts.
  double edge_jump_ratio = 0.05;         // relative depth jump that marks an edge, > 0
  double edge_jitter_probability = 0.5;  // [0, 1]
  double shadow_tolerance_px = 0.25;     // >= 0
  double dropout_probability = 0.002;    // per pixel, [0, 1]
  double speck_probability = 0.0002;     // per pixel seed of a speck, [0, 1]
  int speck_radius_px = 1;               // speck is (2r+1)^2 pixels, [0, 8]
  // RGB.
  int rgb_shift_x_px = 1;  // residual registration error, [-16, 16]
  int rgb_shift_y_px = 0;
  double rgb_noise_sigma = 2.0;  // grey levels, [0, 50]
  int motion_blur_px = 0;        // horizontal box blur length, 0 = off, [0, 64]
  // Time.
  double timestamp_jitter_s = 0.001;     // [0, 0.1]
  double frame_drop_probability = 0.0;   // decorator only, [0, 0.5]

  // Throws wf::InputError naming the field, e.g. `kinect.min_range_m = 5: must be in [0, max_range_m)`.
  void Validate() const;

  // The model's axial standard deviation (metres) at depth z_m and incidence theta_rad, before
  // quantisation.
  double SigmaZ(double z_m, double theta_rad) const;
  // The depth quantisation step at z_m (metres): z^2 * step / (f b).
  double QuantisationStep(double z_m) const;
};

// Applies the model to frames in place. Holds scratch buffers: not thread-safe; one per thread.
class KinectModel {
 public:
  explicit KinectModel(const KinectModelOptions& options);  // validates
  // Requires depth CV_32FC1 and rgb CV_8UC3 of the same size (either may be empty to skip it).
  void Apply(RgbdFrame& frame, std::mt19937& rng);
  const KinectModelOptions& options() const { return options_; }

 private:
  void ApplyDepth(cv::Mat& depth_m, const CameraIntrinsics& k, uint64_t seed);
  void ApplyRgb(cv::Mat& rgb, uint64_t seed);

  KinectModelOptions options_;
  std::vector<float> normal_table_;   // 4096 quantiles of N(0, 1)
  std::vector<int16_t> rgb_noise_;    // the same quantiles times rgb_noise_sigma, grey levels
  std::vector<float> angle_term_;     // theta^2 / (pi/2 - theta)^2 tabulated over cos^2(theta)
  // Row buffers of the depth passes, the random words of a row and the RGB noise of a row.
  std::vector<float> z_pad_, z_up_pad_, z_dn_pad_, ray_x_, ray_x2_, inv_z_rows_;
  std::vector<float> proj_, proj_min_, z_sel_, inv_z_sel_, angle_of_pixel_, normal_of_pixel_, out_row_;
  std::vector<int32_t> angle_index_;
  std::vector<uint32_t> words_;
  std::vector<uint16_t> rgb_index_;
  std::vector<int16_t> rgb_noise_row_;
  std::vector<int64_t> speck_seeds_;
  cv::Mat depth_out_;
  cv::Mat rgb_out_;
  cv::Mat rgb_blur_;
  std::optional<Timestamp> last_timestamp_;
};

// Decorator: every frame of `inner` passes through a KinectModel; frames are dropped with
// options.frame_drop_probability. name() is "kinect-model(<inner>)".
class KinectModelSource : public RgbdSource {
 public:
  KinectModelSource(std::unique_ptr<RgbdSource> inner, const KinectModelOptions& options,
                    std::mt19937 rng);
  std::string name() const override { return "kinect-model(" + inner_->name() + ")"; }
  CameraIntrinsics intrinsics() const override { return inner_->intrinsics(); }

 private:
  std::optional<RgbdFrame> DoNext() override;

  std::unique_ptr<RgbdSource> inner_;
  KinectModel model_;
  std::mt19937 rng_;
};

}  // namespace sensors
