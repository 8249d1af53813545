#include "sensors/freenect_source.h"

#include <libfreenect.h>

#include <chrono>
#include <cstring>
#include <vector>

#include "common/error.h"
#include "sensors/fakenect.h"

namespace sensors {

struct FreenectSource::Impl {
  FreenectSourceOptions options;
  CameraIntrinsics intrinsics;
  bool register_depth = true;
  freenect_context* ctx = nullptr;
  freenect_device* dev = nullptr;
  bool running = false;
  std::vector<uint16_t> depth_raw;
  std::vector<uint8_t> rgb_raw;
  bool have_rgb = false, new_depth = false;
  uint32_t depth_ticks = 0;
  std::optional<uint32_t> last_ticks;
  int64_t unwrapped_ticks = 0;
  long frames = 0;
  cv::Mat depth_ir, registered;
  std::optional<Eigen::Vector3d> gravity;
  std::optional<double> tilt;

  static void DepthCallback(freenect_device* dev, void* data, uint32_t timestamp) {
    auto* self = static_cast<Impl*>(freenect_get_user(dev));
    std::memcpy(self->depth_raw.data(), data, self->depth_raw.size() * sizeof(uint16_t));
    self->depth_ticks = timestamp;
    self->new_depth = true;
  }
  static void VideoCallback(freenect_device* dev, void* data, uint32_t) {
    auto* self = static_cast<Impl*>(freenect_get_user(dev));
    std::memcpy(self->rgb_raw.data(), data, self->rgb_raw.size());
    self->have_rgb = true;
  }
};

void FreenectSourceOptions::Validate() const {
  if (device_index < 0) {
    throw wf::InputError("kinect.device_index = " + std::to_string(device_index) + ": must be >= 0");
  }
  if (max_frames < 0) {
    throw wf::InputError("kinect.max_frames = " + std::to_string(max_frames) + ": must be >= 0");
  }
  if (!(frame_timeout_s > 0 && frame_timeout_s <= 60)) {
    throw wf::InputError("kinect.frame_timeout_s = " + std::to_string(frame_timeout_s) +
                         ": must be in (0, 60]");
  }
  if (intrinsics) {
    intrinsics->Validate("kinect.intrinsics");
    if (intrinsics->width != 640 || intrinsics->height != 480) {
      throw wf::InputError("kinect.intrinsics: must be 640x480 (the Kinect's medium resolution)");
    }
  }
}

FreenectSource::FreenectSource(const FreenectSourceOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.Validate();
  Impl& m = *impl_;
  m.options = options;
  m.register_depth = !options.intrinsics;
  m.intrinsics = options.intrinsics ? *options.intrinsics : KinectRgbIntrinsics();
  m.depth_raw.resize(640 * 480);
  m.rgb_raw.resize(640 * 480 * 3);
  if (freenect_init(&m.ctx, nullptr) < 0) {
    throw wf::EnvironmentError("kinect: libfreenect could not initialise USB");
  }
  freenect_set_log_level(m.ctx, FREENECT_LOG_ERROR);
  freenect_select_subdevices(m.ctx,
                             static_cast<freenect_device_flags>(FREENECT_DEVICE_MOTOR |
                                                                FREENECT_DEVICE_CAMERA));
  const int count = freenect_num_devices(m.ctx);
  if (count <= options.device_index) {
    freenect_shutdown(m.ctx);
    m.ctx = nullptr;
    throw wf::EnvironmentError("kinect: no Kinect v1 found at index " +
                               std::to_string(options.device_index) + " (libfreenect sees " +
                               std::to_string(count) +
                               " devices): is it plugged in and powered, and may this user open it "
                               "(udev rules, plugdev group)?");
  }
  if (freenect_open_device(m.ctx, &m.dev, options.device_index) < 0) {
    freenect_shutdown(m.ctx);
    m.ctx = nullptr;
    throw wf::EnvironmentError("kinect: could not open device " +
                               std::to_string(options.device_index) + " (in use or no permission?)");
  }
  freenect_set_user(m.dev, &m);
  freenect_set_depth_callback(m.dev, &Impl::DepthCallback);
  freenect_set_video_callback(m.dev, &Impl::VideoCallback);
  if (freenect_set_video_mode(m.dev, freenect_find_video_mode(FREENECT_RESOLUTION_MEDIUM,
                                                              FREENECT_VIDEO_RGB)) < 0 ||
      freenect_set_depth_mode(m.dev, freenect_find_depth_mode(FREENECT_RESOLUTION_MEDIUM,
                                                              FREENECT_DEPTH_11BIT)) < 0 ||
      freenect_start_depth(m.dev) < 0 || freenect_start_video(m.dev) < 0) {
    Stop();
    throw wf::EnvironmentError("kinect: could not start the RGB and depth streams");
  }
  m.running = true;
}

FreenectSource::~FreenectSource() { Stop(); }

std::string FreenectSource::name() const {
  return "kinect:" + std::to_string(impl_->options.device_index);
}

CameraIntrinsics FreenectSource::intrinsics() const { return impl_->intrinsics; }

void FreenectSource::Stop() {
  Impl& m = *impl_;
  if (m.dev) {
    if (m.running) {
      freenect_stop_depth(m.dev);
      freenect_stop_video(m.dev);
    }
    freenect_close_device(m.dev);
    m.dev = nullptr;
  }
  m.running = false;
  if (m.ctx) {
    freenect_shutdown(m.ctx);
    m.ctx = nullptr;
  }
}

std::optional<Eigen::Vector3d> FreenectSource::gravity_camera() const { return impl_->gravity; }
std::optional<double> FreenectSource::tilt_deg() const { return impl_->tilt; }

std::optional<RgbdFrame> FreenectSource::DoNext() {
  Impl& m = *impl_;
  if (!m.running) return std::nullopt;
  if (m.options.max_frames > 0 && m.frames >= m.options.max_frames) return std::nullopt;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration<double>(m.options.frame_timeout_s);
  m.new_depth = false;
  while (!(m.new_depth && m.have_rgb)) {
    timeval tv{0, 200000};
    if (freenect_process_events_timeout(m.ctx, &tv) < 0) {
      Stop();
      if (m.options.event_error_ends_stream) return std::nullopt;
      throw wf::EnvironmentError("kinect: libfreenect stopped delivering events (device unplugged?)");
    }
    if (std::chrono::steady_clock::now() > deadline) {
      Stop();
      throw wf::EnvironmentError("kinect: no frame for " + std::to_string(m.options.frame_timeout_s) +
                                 " s (device unplugged?)");
    }
    if (m.new_depth && !m.have_rgb) m.new_depth = false;  // depth before the first RGB: skipped
  }
  // Unwrap the 32-bit device clock.
  if (m.last_ticks) m.unwrapped_ticks += static_cast<uint32_t>(m.depth_ticks - *m.last_ticks);
  m.last_ticks = m.depth_ticks;

  RgbdFrame f;
  f.timestamp = Timestamp(static_cast<int64_t>(m.unwrapped_ticks * (1e9 / kKinectTicksPerSecond)));
  f.intrinsics = m.intrinsics;
  f.rgb = cv::Mat(480, 640, CV_8UC3);
  std::memcpy(f.rgb.data, m.rgb_raw.data(), m.rgb_raw.size());
  m.depth_ir.create(480, 640, CV_32FC1);
  for (int v = 0; v < 480; ++v) {
    float* row = m.depth_ir.ptr<float>(v);
    const uint16_t* raw = m.depth_raw.data() + v * 640;
    for (int u = 0; u < 640; ++u) row[u] = KinectRawToMetres(raw[u]);
  }
  if (m.register_depth) {
    RegisterKinectDepthToRgb(m.depth_ir, m.registered);
    f.depth_m = m.registered.clone();
  } else {
    f.depth_m = m.depth_ir.clone();
  }
  freenect_update_tilt_state(m.dev);
  freenect_raw_tilt_state* state = freenect_get_tilt_state(m.dev);
  if (state) {
    const Eigen::Vector3d a(state->accelerometer_x, state->accelerometer_y, state->accelerometer_z);
    if (a.norm() > 0) m.gravity = a.normalized();
    m.tilt = freenect_get_tilt_degs(state);
  }
  ++m.frames;
  return f;
}

}  // namespace sensors
