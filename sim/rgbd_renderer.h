// Off-screen RGB-D rendering of a MuJoCo world through EGL.
//
// Output frames are metric: depth is linear z depth in metres (MuJoCo's nonlinear depth buffer is
// converted with the model's near/far planes, which MuJoCo scales by `<statistic extent>`; worlds pin
// the extent so that the planes do not move with the scene), 0 where nothing was drawn, in image row
// order (top row first). Intrinsics follow from the vertical field of view and the resolution (square
// pixels, centred principal point).
//
// What is drawn: geoms of groups 0-2 (groups 3-5 are invisible to cameras: the avatar's own body lives
// there), no sites, no decorations. Settings favour throughput: no multisampling, 1024^2 shadow map,
// coarse tessellation (see RenderOptions).
//
// One renderer owns one EGL context and must be used from the thread that created it.
#pragma once

#include <map>
#include <memory>
#include <string>

#include <Eigen/Geometry>
#include <mujoco/mujoco.h>

#include "sensors/rgbd_frame.h"
#include "sim/egl_context.h"

namespace sim {

struct RenderOptions {
  int width = 640;   // pixels, [1, 4096]
  int height = 480;  // pixels, [1, 4096]
  bool shadows = true;
  bool reflections = false;
  bool skybox = false;
  int shadow_map_size = 1024;  // pixels, [256, 8192]
  // MuJoCo tessellates each box face into box_quads^2 quads (its default is 4) and planes into a grid
  // of the plane's third size. llvmpipe's vertex stage is single-threaded, so tessellation dominates
  // frame time on CPU: 1 quad per face and a grid of at least plane_grid_m metres are 2-4x faster at
  // the cost of coarser per-vertex spot-light falloff.
  int box_quads = 1;           // [1, 16]
  double plane_grid_m = 1.0;   // >= 0; 0 keeps each plane's own grid
  int curve_slices = 16;       // slices/stacks of spheres, cylinders, capsules: [4, 64] (MuJoCo: 28)
  // Throws wf::InputError naming the field, e.g. `render.width = 0: must be in [1, 4096] pixels`. A
  // field that `names` maps (e.g. "width" -> "--width") is named so instead, the field after it: a
  // command that sets the field from a flag reports `--width = 0: must be in [1, 4096] pixels
  // (render.width)`.
  using FieldNames = std::map<std::string, std::string>;
  void Validate(const FieldNames& names = {}) const;
};

class RgbdRenderer {
 public:
  // `model` must outlive the renderer and keep its visual assets unchanged.
  static std::unique_ptr<RgbdRenderer> Create(const mjModel& model, const RenderOptions& options,
                                              const EglOptions& egl = {});
  ~RgbdRenderer();
  RgbdRenderer(const RgbdRenderer&) = delete;
  RgbdRenderer& operator=(const RgbdRenderer&) = delete;

  // Renders from MJCF camera `camera_id` at its pose in `data` (positions must be current: call
  // mj_forward or mj_step first). Intrinsics come from the camera's fovy.
  sensors::RgbdFrame RenderCamera(mjData& data, int camera_id);
  // Renders from an arbitrary pose (OpenCV camera frame in the world: x right, y down, z forward).
  sensors::RgbdFrame RenderPose(mjData& data, const Eigen::Isometry3d& T_world_camera,
                                double fovy_rad);

  sensors::CameraIntrinsics IntrinsicsFor(double fovy_rad) const;
  double znear_m() const { return znear_m_; }
  double zfar_m() const { return zfar_m_; }
  const EglContext& egl() const { return *egl_; }
  const RenderOptions& options() const { return options_; }

 private:
  RgbdRenderer() = default;

  const mjModel* model_ = nullptr;
  RenderOptions options_;
  std::unique_ptr<EglContext> egl_;
  mjvScene scene_{};
  mjvOption vis_options_{};
  mjvCamera free_camera_{};
  mjrContext context_{};
  double znear_m_ = 0.0;
  double zfar_m_ = 0.0;
  std::vector<unsigned char> rgb_buffer_;
  std::vector<float> depth_buffer_;
};

// Linear z depth (metres) of a depth-buffer value in [0, 1] under a standard OpenGL perspective with
// near/far planes `znear_m`/`zfar_m`; 0 for the cleared value 1 (nothing drawn).
double LinearDepthFromBuffer(double buffer_value, double znear_m, double zfar_m);

// Camera pose in the world from a position and yaw/pitch (radians): yaw about world +z from +x,
// pitch up from horizontal. The camera's image x axis stays horizontal.
Eigen::Isometry3d CameraPoseFromYawPitch(const Eigen::Vector3d& position_m, double yaw_rad,
                                         double pitch_rad);

}  // namespace sim
