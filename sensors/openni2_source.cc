#include "sensors/openni2_source.h"

#include <OpenNI.h>

#include <cmath>
#include <cstring>

#include "common/error.h"

namespace sensors {

struct OpenNi2Source::Impl {
  OpenNi2SourceOptions options;
  openni::Device device;
  openni::VideoStream depth, color;
  CameraIntrinsics intrinsics;
  bool playback = false;
  long frames = 0;
  cv::Mat last_rgb;
  std::optional<Timestamp> first;
};

namespace {

[[noreturn]] void Fail(const std::string& what) {
  throw wf::EnvironmentError("openni2: " + what + ": " + openni::OpenNI::getExtendedError());
}

}  // namespace

OpenNi2Source::OpenNi2Source(const OpenNi2SourceOptions& options) : impl_(std::make_unique<Impl>()) {
  if (options.max_frames < 0) throw wf::InputError("openni2.max_frames: must be >= 0");
  Impl& m = *impl_;
  m.options = options;
  m.playback = options.uri.size() > 4 && options.uri.substr(options.uri.size() - 4) == ".oni";
  if (openni::OpenNI::initialize() != openni::STATUS_OK) Fail("initialise");
  if (m.device.open(options.uri.empty() ? openni::ANY_DEVICE : options.uri.c_str()) !=
      openni::STATUS_OK) {
    Fail("cannot open " + (options.uri.empty() ? std::string("any device") : options.uri));
  }
  if (m.playback && m.device.getPlaybackControl()) {
    m.device.getPlaybackControl()->setRepeatEnabled(false);
    m.device.getPlaybackControl()->setSpeed(-1.0f);  // as fast as read
  }
  if (m.depth.create(m.device, openni::SENSOR_DEPTH) != openni::STATUS_OK ||
      m.color.create(m.device, openni::SENSOR_COLOR) != openni::STATUS_OK) {
    Fail("the device has no depth or colour stream");
  }
  if (!m.playback) {
    openni::VideoMode dm = m.depth.getVideoMode(), cm = m.color.getVideoMode();
    dm.setResolution(640, 480);
    dm.setPixelFormat(openni::PIXEL_FORMAT_DEPTH_1_MM);
    cm.setResolution(640, 480);
    cm.setPixelFormat(openni::PIXEL_FORMAT_RGB888);
    m.depth.setVideoMode(dm);
    m.color.setVideoMode(cm);
    if (m.device.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR)) {
      m.device.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR);
    }
  }
  if (m.depth.start() != openni::STATUS_OK || m.color.start() != openni::STATUS_OK) {
    Fail("cannot start the streams");
  }
  const openni::VideoMode cm = m.color.getVideoMode();
  m.intrinsics.width = cm.getResolutionX();
  m.intrinsics.height = cm.getResolutionY();
  m.intrinsics.fx = 0.5 * m.intrinsics.width / std::tan(0.5 * m.color.getHorizontalFieldOfView());
  m.intrinsics.fy = 0.5 * m.intrinsics.height / std::tan(0.5 * m.color.getVerticalFieldOfView());
  m.intrinsics.cx = 0.5 * (m.intrinsics.width - 1);
  m.intrinsics.cy = 0.5 * (m.intrinsics.height - 1);
}

OpenNi2Source::~OpenNi2Source() {
  impl_->depth.stop();
  impl_->color.stop();
  impl_->depth.destroy();
  impl_->color.destroy();
  impl_->device.close();
}

std::string OpenNi2Source::name() const {
  return "openni2:" + (impl_->options.uri.empty() ? std::string("any") : impl_->options.uri);
}

CameraIntrinsics OpenNi2Source::intrinsics() const { return impl_->intrinsics; }

std::optional<RgbdFrame> OpenNi2Source::DoNext() {
  Impl& m = *impl_;
  if (m.options.max_frames > 0 && m.frames >= m.options.max_frames) return std::nullopt;
  openni::VideoStream* streams[] = {&m.depth, &m.color};
  for (;;) {
    int ready = -1;
    const openni::Status s = openni::OpenNI::waitForAnyStream(streams, 2, &ready, 2000);
    if (s != openni::STATUS_OK) {
      if (m.playback) return std::nullopt;  // end of the recording
      Fail("no frame for 2 s");
    }
    openni::VideoFrameRef frame;
    if (streams[ready]->readFrame(&frame) != openni::STATUS_OK) Fail("readFrame");
    const int w = frame.getWidth(), h = frame.getHeight();
    if (w != m.intrinsics.width || h != m.intrinsics.height) {
      Fail("frame size " + std::to_string(w) + "x" + std::to_string(h) + " differs from the colour mode");
    }
    if (ready == 1) {
      m.last_rgb = cv::Mat(h, w, CV_8UC3);
      for (int v = 0; v < h; ++v) {
        std::memcpy(m.last_rgb.ptr(v), static_cast<const uint8_t*>(frame.getData()) + v * frame.getStrideInBytes(),
                    3 * w);
      }
      continue;
    }
    if (m.last_rgb.empty()) continue;
    RgbdFrame f;
    const Timestamp t = std::chrono::microseconds(frame.getTimestamp());
    if (!m.first) m.first = t;
    f.timestamp = t - *m.first;
    f.intrinsics = m.intrinsics;
    f.rgb = m.last_rgb.clone();
    f.depth_m = cv::Mat(h, w, CV_32FC1);
    for (int v = 0; v < h; ++v) {
      const auto* row = reinterpret_cast<const uint16_t*>(static_cast<const uint8_t*>(frame.getData()) +
                                                         v * frame.getStrideInBytes());
      float* out = f.depth_m.ptr<float>(v);
      for (int u = 0; u < w; ++u) out[u] = row[u] * 0.001f;
    }
    ++m.frames;
    return f;
  }
}

}  // namespace sensors
