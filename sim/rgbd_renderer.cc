#include "sim/rgbd_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>

#include <opencv2/core.hpp>

#include "common/error.h"
#include "common/num.h"
#include "sim/mujoco_model.h"

namespace sim {

void RenderOptions::Validate(const FieldNames& names) const {
  auto fail = [&](const char* field, const std::string& value, const std::string& expected) {
    const std::string option = std::string("render.") + field;
    const auto flag = names.find(field);
    throw wf::InputError((flag != names.end() ? flag->second : option) + " = " + value + ": " + expected +
                         (flag != names.end() ? " (" + option + ")" : ""));
  };
  auto check = [&](const char* field, int value, int lo, int hi, const char* unit) {
    if (value < lo || value > hi) {
      fail(field, std::to_string(value),
           "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]" + unit);
    }
  };
  check("width", width, 1, 4096, " pixels");
  check("height", height, 1, 4096, " pixels");
  check("shadow_map_size", shadow_map_size, 256, 8192, " pixels");
  check("box_quads", box_quads, 1, 16, "");
  check("curve_slices", curve_slices, 4, 64, "");
  if (!(plane_grid_m >= 0.0) || !std::isfinite(plane_grid_m)) {
    fail("plane_grid_m", wf::Num(plane_grid_m), "must be a finite value >= 0 m");
  }
}

double LinearDepthFromBuffer(double buffer_value, double znear_m, double zfar_m) {
  if (buffer_value >= 1.0) return 0.0;
  // Window depth d = (1/n - 1/z) / (1/n - 1/f) for glFrustum with the default depth range.
  return znear_m * zfar_m / (zfar_m - buffer_value * (zfar_m - znear_m));
}

Eigen::Isometry3d CameraPoseFromYawPitch(const Eigen::Vector3d& position_m, double yaw_rad,
                                         double pitch_rad) {
  const Eigen::Vector3d forward(std::cos(pitch_rad) * std::cos(yaw_rad),
                                std::cos(pitch_rad) * std::sin(yaw_rad), std::sin(pitch_rad));
  const Eigen::Vector3d right(std::sin(yaw_rad), -std::cos(yaw_rad), 0.0);
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = right;
  T.linear().col(1) = down;
  T.linear().col(2) = forward;
  T.translation() = position_m;
  return T;
}

std::unique_ptr<RgbdRenderer> RgbdRenderer::Create(const mjModel& model,
                                                   const RenderOptions& options,
                                                   const EglOptions& egl) {
  options.Validate();
  InstallMujocoErrorHandlers();
  std::unique_ptr<RgbdRenderer> r(new RgbdRenderer());
  r->model_ = &model;
  r->options_ = options;
  r->egl_ = EglContext::Create(egl);

  // mjr_makeContext sizes the off-screen buffer and the shadow map from the model's visual settings.
  // It only reads the model, so a shallow copy of the struct with our settings serves without
  // mutating the caller's immutable model (the copy shares the model's arrays and is not kept).
  mjModel settings = model;
  settings.vis.global.offwidth = options.width;
  settings.vis.global.offheight = options.height;
  settings.vis.quality.offsamples = 0;
  settings.vis.quality.shadowsize = options.shadow_map_size;
  settings.vis.quality.numquads = options.box_quads;
  settings.vis.quality.numslices = options.curve_slices;
  settings.vis.quality.numstacks = std::max(4, options.curve_slices / 2);

  mjv_defaultScene(&r->scene_);
  mjv_defaultOption(&r->vis_options_);
  mjv_defaultCamera(&r->free_camera_);
  mjr_defaultContext(&r->context_);
  try {
    mjv_makeScene(&model, &r->scene_, model.ngeom + 64);
    mjr_makeContext(&settings, &r->context_, mjFONTSCALE_100);
  } catch (const MujocoError& e) {
    throw wf::EnvironmentError(std::string("renderer: ") + e.what());
  }
  mjr_setBuffer(mjFB_OFFSCREEN, &r->context_);
  if (r->context_.currentBuffer != mjFB_OFFSCREEN) {
    throw wf::EnvironmentError("renderer: the EGL context has no off-screen framebuffer");
  }
  for (int i = 0; i < mjNGROUP; ++i) {
    r->vis_options_.sitegroup[i] = 0;
    r->vis_options_.geomgroup[i] = i < 3 ? 1 : 0;
  }
  r->scene_.flags[mjRND_SHADOW] = options.shadows;
  r->scene_.flags[mjRND_REFLECTION] = options.reflections;
  r->scene_.flags[mjRND_SKYBOX] = options.skybox;
  r->znear_m_ = model.vis.map.znear * model.stat.extent;
  r->zfar_m_ = model.vis.map.zfar * model.stat.extent;
  r->rgb_buffer_.resize(static_cast<size_t>(3 * options.width * options.height));
  r->depth_buffer_.resize(static_cast<size_t>(options.width * options.height));
  return r;
}

RgbdRenderer::~RgbdRenderer() {
  if (egl_) egl_->MakeCurrent();
  mjr_freeContext(&context_);
  mjv_freeScene(&scene_);
}

sensors::CameraIntrinsics RgbdRenderer::IntrinsicsFor(double fovy_rad) const {
  return sensors::CameraIntrinsics::FromVerticalFov(options_.width, options_.height, fovy_rad);
}

sensors::RgbdFrame RgbdRenderer::RenderCamera(mjData& data, int camera_id) {
  WF_DEMAND(camera_id >= 0 && camera_id < model_->ncam);
  // MuJoCo cameras look along their -z with +y up; the OpenCV frame flips y and z.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const mjtNum* xmat = data.cam_xmat + 9 * camera_id;
  Eigen::Matrix3d R_mj;
  R_mj << xmat[0], xmat[1], xmat[2], xmat[3], xmat[4], xmat[5], xmat[6], xmat[7], xmat[8];
  T.linear() = R_mj * Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  T.translation() = Eigen::Map<const Eigen::Vector3d>(data.cam_xpos + 3 * camera_id);
  return RenderPose(data, T, model_->cam_fovy[camera_id] * std::numbers::pi / 180.0);
}

sensors::RgbdFrame RgbdRenderer::RenderPose(mjData& data, const Eigen::Isometry3d& T_world_camera,
                                            double fovy_rad) {
  const sensors::CameraIntrinsics k = IntrinsicsFor(fovy_rad);
  egl_->MakeCurrent();
  mjv_updateScene(model_, &data, &vis_options_, nullptr, &free_camera_,
                  mjCAT_STATIC | mjCAT_DYNAMIC, &scene_);
  if (options_.plane_grid_m > 0.0) {
    for (int i = 0; i < scene_.ngeom; ++i) {
      mjvGeom& g = scene_.geoms[i];
      if (g.type == mjGEOM_PLANE && g.size[2] < options_.plane_grid_m) {
        g.size[2] = static_cast<float>(options_.plane_grid_m);
      }
    }
  }
  const Eigen::Vector3d pos = T_world_camera.translation();
  const Eigen::Vector3d forward = T_world_camera.linear().col(2);
  const Eigen::Vector3d up = -T_world_camera.linear().col(1);
  const double half_height = znear_m_ * std::tan(0.5 * fovy_rad);
  for (mjvGLCamera& cam : scene_.camera) {
    for (int i = 0; i < 3; ++i) {
      cam.pos[i] = static_cast<float>(pos[i]);
      cam.forward[i] = static_cast<float>(forward[i]);
      cam.up[i] = static_cast<float>(up[i]);
    }
    cam.frustum_center = 0.0f;
    cam.frustum_top = static_cast<float>(half_height);
    cam.frustum_bottom = static_cast<float>(-half_height);
    cam.frustum_near = static_cast<float>(znear_m_);
    cam.frustum_far = static_cast<float>(zfar_m_);
  }
  const mjrRect viewport{0, 0, options_.width, options_.height};
  mjr_render(viewport, &scene_, &context_);
  mjr_readPixels(rgb_buffer_.data(), depth_buffer_.data(), viewport, &context_);

  sensors::RgbdFrame frame;
  frame.timestamp = std::chrono::duration_cast<sensors::Timestamp>(
      std::chrono::duration<double>(data.time));
  frame.intrinsics = k;
  frame.T_world_camera = T_world_camera;
  frame.rgb.create(k.height, k.width, CV_8UC3);
  frame.depth_m.create(k.height, k.width, CV_32FC1);
  // OpenGL rows run bottom-up; images run top-down.
  for (int r = 0; r < k.height; ++r) {
    const int src_row = k.height - 1 - r;
    std::memcpy(frame.rgb.ptr(r), rgb_buffer_.data() + static_cast<size_t>(3 * k.width * src_row),
                static_cast<size_t>(3 * k.width));
    const float* src = depth_buffer_.data() + static_cast<size_t>(k.width * src_row);
    float* dst = frame.depth_m.ptr<float>(r);
    for (int c = 0; c < k.width; ++c) {
      dst[c] = static_cast<float>(LinearDepthFromBuffer(src[c], znear_m_, zfar_m_));
    }
  }
  return frame;
}

}  // namespace sim
