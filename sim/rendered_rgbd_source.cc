#include "sim/rendered_rgbd_source.h"

#include <numbers>

#include "common/error.h"

namespace sim {

void RenderedSourceOptions::Validate() const {
  render.Validate();
  if (!(rate_hz > 0.0 && rate_hz <= 1000.0)) {
    throw wf::InputError("source.rate_hz = " + std::to_string(rate_hz) + ": must be in (0, 1000]");
  }
  if (max_frames < 0) {
    throw wf::InputError("source.max_frames = " + std::to_string(max_frames) + ": must be >= 0");
  }
}

RenderedRgbdSource::RenderedRgbdSource(const mjModel& model, const std::string& camera_name,
                                       const RenderedSourceOptions& options,
                                       const EglOptions& egl)
    : model_(model), camera_name_(camera_name), options_(options) {
  options_.Validate();
  camera_id_ = RequireId(model_, mjOBJ_CAMERA, camera_name_);
  data_ = MakeData(model_);
  mj_forward(&model_, data_.get());
  renderer_ = RgbdRenderer::Create(model_, options_.render, egl);
  intrinsics_ = renderer_->IntrinsicsFor(model_.cam_fovy[camera_id_] * std::numbers::pi / 180.0);
}

std::optional<sensors::RgbdFrame> RenderedRgbdSource::DoNext() {
  if (options_.max_frames > 0 && frames_ >= options_.max_frames) return std::nullopt;
  if (frames_ > 0) {
    const double t_next = static_cast<double>(frames_) / options_.rate_hz;
    while (data_->time < t_next - 0.5 * model_.opt.timestep) mj_step(&model_, data_.get());
    mj_forward(&model_, data_.get());
  }
  ++frames_;
  return renderer_->RenderCamera(*data_, camera_id_);
}

}  // namespace sim
