// `sensors::RgbdSource` over a MuJoCo world seen from one fixed MJCF camera.
//
// Each Next() advances the simulation by one frame period (physics steps of the model's timestep) and
// renders. The stream is endless unless `max_frames` is set. Frames carry the camera's true pose.
#pragma once

#include <memory>
#include <string>

#include "sensors/rgbd_source.h"
#include "sim/mujoco_model.h"
#include "sim/rgbd_renderer.h"

namespace sim {

struct RenderedSourceOptions {
  RenderOptions render;
  double rate_hz = 30.0;  // (0, 1000]
  long max_frames = 0;    // 0 = endless
  void Validate() const;
};

class RenderedRgbdSource : public sensors::RgbdSource {
 public:
  // Shares ownership of nothing: `model` must outlive the source. Throws wf::InputError for an
  // unknown camera (listing the cameras) or bad options.
  RenderedRgbdSource(const mjModel& model, const std::string& camera_name,
                     const RenderedSourceOptions& options, const EglOptions& egl = {});

  std::string name() const override { return "sim:" + camera_name_; }
  sensors::CameraIntrinsics intrinsics() const override { return intrinsics_; }

 private:
  std::optional<sensors::RgbdFrame> DoNext() override;

  const mjModel& model_;
  std::string camera_name_;
  int camera_id_ = -1;
  RenderedSourceOptions options_;
  MjDataPtr data_;
  std::unique_ptr<RgbdRenderer> renderer_;
  sensors::CameraIntrinsics intrinsics_;
  long frames_ = 0;
};

}  // namespace sim
