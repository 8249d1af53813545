#include "sensors/openni2_source.h"

#include <OpenNI.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <tuple>

#include "common/error.h"
#include "sensors/oni_writer.h"

namespace sensors {
namespace {

// OpenNI opens a URI once per process and shares that one player among everyone who opens it, so two
// sources on one recording would steal each other's frames. Each source on a recording gets its own
// spelling of the path instead ("/dir/rec.oni", "/dir/./rec.oni", ...): its own player.
class RecordingAliases {
 public:
  static std::pair<std::string, int> Acquire(const std::string& path) {
    const std::filesystem::path p = std::filesystem::absolute(path).lexically_normal();
    std::lock_guard<std::mutex> lock(mu_);
    std::set<int>& used = used_[p.string()];
    int slot = 0;
    while (used.count(slot)) ++slot;
    used.insert(slot);
    std::string dir = p.parent_path().string();
    for (int i = 0; i < slot; ++i) dir += "/.";
    return {dir + "/" + p.filename().string(), slot};
  }
  static void Release(const std::string& path, int slot) {
    const std::filesystem::path p = std::filesystem::absolute(path).lexically_normal();
    std::lock_guard<std::mutex> lock(mu_);
    used_[p.string()].erase(slot);
  }

 private:
  static inline std::mutex mu_;
  static inline std::map<std::string, std::set<int>> used_;
};

}  // namespace

struct OpenNi2Source::Impl {
  OpenNi2SourceOptions options;
  bool initialized = false, open = false, playback = false, ended = false;
  openni::Device device;
  openni::VideoStream depth, color;
  CameraIntrinsics intrinsics;
  float depth_scale_m = 0.001f;  // DEPTH_1_MM; DEPTH_100_UM: 1e-4
  long recorded = 0;             // depth frames in the recording
  long frames = 0;               // frames handed out
  long depth_read = 0;           // depth frames read from OpenNI
  cv::Mat last_rgb;
  std::string open_uri;  // what OpenNI was given (a recording: a per-source alias of its path)
  int alias_slot = -1;

  std::string Where() const { return options.uri.empty() ? std::string("any device") : options.uri; }
  [[noreturn]] void FailDevice(const std::string& what) const {
    const std::string detail = openni::OpenNI::getExtendedError();
    if (playback) {
      throw wf::InputError("openni2: " + Where() + ": " + what + (detail.empty() ? "" : ": " + detail));
    }
    throw wf::EnvironmentError("openni2: " + Where() + ": " + what +
                               (detail.empty() ? "" : ": " + detail));
  }
  // Stops the player early (its thread spins once the file has ended) and frees the device.
  void Close() {
    if (!open) return;
    depth.stop();
    color.stop();
    depth.destroy();
    color.destroy();
    device.close();
    open = false;
  }
  void ReleaseAlias() {
    if (alias_slot >= 0) RecordingAliases::Release(options.uri, alias_slot);
    alias_slot = -1;
  }
};

OpenNi2Source::OpenNi2Source(const OpenNi2SourceOptions& options) : impl_(std::make_unique<Impl>()) {
  if (options.max_frames < 0) throw wf::InputError("openni2.max_frames: must be >= 0");
  if (options.frame_timeout.count() <= 0) throw wf::InputError("openni2.frame_timeout: must be > 0");
  Impl& m = *impl_;
  m.options = options;
  // A URI that names a file is a recording: check it ourselves first, so a broken file gives a precise
  // error instead of whatever libOniFile does with it.
  if (!options.uri.empty() && std::filesystem::exists(options.uri)) {
    m.playback = true;
    InspectOniFile(options.uri);
    std::tie(m.open_uri, m.alias_slot) = RecordingAliases::Acquire(options.uri);
  } else {
    m.open_uri = options.uri;
  }
  if (!m.playback && options.uri.size() > 4 && options.uri.substr(options.uri.size() - 4) == ".oni") {
    throw wf::InputError("openni2: " + options.uri + ": no such recording");
  }
  if (openni::OpenNI::initialize() != openni::STATUS_OK) {
    m.ReleaseAlias();
    throw wf::EnvironmentError(std::string("openni2: cannot initialise OpenNI: ") +
                               openni::OpenNI::getExtendedError());
  }
  m.initialized = true;
  try {
    if (m.device.open(m.open_uri.empty() ? openni::ANY_DEVICE : m.open_uri.c_str()) !=
        openni::STATUS_OK) {
      m.FailDevice(m.playback ? "OpenNI cannot play this file" : "cannot open");
    }
    m.open = true;
    m.playback = m.device.isFile();
    if (m.playback) {
      openni::PlaybackControl* pc = m.device.getPlaybackControl();
      // Repeat stays on although the stream ends after the recorded frame count: without repeat,
      // libOniFile's player thread spins over the closed file after its End record, walking its
      // stream list unlocked, and destroying the streams then races with it (a crash seen here about
      // once in six runs). With repeat it rewinds and waits for the next manual trigger, which never
      // comes.
      if (!pc || pc->setRepeatEnabled(true) != openni::STATUS_OK ||
          pc->setSpeed(-1.0f) != openni::STATUS_OK) {
        m.FailDevice("cannot set manual playback");
      }
    }
    if (!m.device.hasSensor(openni::SENSOR_DEPTH) || !m.device.hasSensor(openni::SENSOR_COLOR)) {
      m.FailDevice(std::string("has no ") + (m.device.hasSensor(openni::SENSOR_DEPTH) ? "colour" : "depth") +
                   " stream");
    }
    if (m.depth.create(m.device, openni::SENSOR_DEPTH) != openni::STATUS_OK ||
        m.color.create(m.device, openni::SENSOR_COLOR) != openni::STATUS_OK) {
      m.FailDevice("cannot create the depth and colour streams");
    }
    if (!m.playback) {
      openni::VideoMode dm = m.depth.getVideoMode(), cm = m.color.getVideoMode();
      dm.setResolution(640, 480);
      dm.setPixelFormat(openni::PIXEL_FORMAT_DEPTH_1_MM);
      cm.setResolution(640, 480);
      cm.setPixelFormat(openni::PIXEL_FORMAT_RGB888);
      if (m.depth.setVideoMode(dm) != openni::STATUS_OK || m.color.setVideoMode(cm) != openni::STATUS_OK) {
        m.FailDevice("does not offer 640x480 DEPTH_1_MM and RGB888");
      }
      if (m.device.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR)) {
        m.device.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR);
      }
    }
    const openni::VideoMode dm = m.depth.getVideoMode(), cm = m.color.getVideoMode();
    if (dm.getPixelFormat() == openni::PIXEL_FORMAT_DEPTH_100_UM) {
      m.depth_scale_m = 1e-4f;
    } else if (dm.getPixelFormat() != openni::PIXEL_FORMAT_DEPTH_1_MM) {
      m.FailDevice("depth pixel format " + std::to_string(dm.getPixelFormat()) +
                   " (expected DEPTH_1_MM or DEPTH_100_UM)");
    }
    if (cm.getPixelFormat() != openni::PIXEL_FORMAT_RGB888) {
      m.FailDevice("colour pixel format " + std::to_string(cm.getPixelFormat()) + " (expected RGB888)");
    }
    if (dm.getResolutionX() != cm.getResolutionX() || dm.getResolutionY() != cm.getResolutionY()) {
      m.FailDevice("depth " + std::to_string(dm.getResolutionX()) + "x" +
                   std::to_string(dm.getResolutionY()) + " and colour " +
                   std::to_string(cm.getResolutionX()) + "x" + std::to_string(cm.getResolutionY()) +
                   " differ (depth must be registered to colour)");
    }
    m.intrinsics.width = cm.getResolutionX();
    m.intrinsics.height = cm.getResolutionY();
    const double hfov = m.color.getHorizontalFieldOfView(), vfov = m.color.getVerticalFieldOfView();
    if (!(hfov > 0 && hfov < M_PI && vfov > 0 && vfov < M_PI)) {
      m.FailDevice("colour field of view " + std::to_string(hfov) + " x " + std::to_string(vfov) +
                   " rad is not usable");
    }
    m.intrinsics.fx = 0.5 * m.intrinsics.width / std::tan(0.5 * hfov);
    m.intrinsics.fy = 0.5 * m.intrinsics.height / std::tan(0.5 * vfov);
    m.intrinsics.cx = 0.5 * (m.intrinsics.width - 1);
    m.intrinsics.cy = 0.5 * (m.intrinsics.height - 1);
    if (m.playback) m.recorded = m.device.getPlaybackControl()->getNumberOfFrames(m.depth);
    if (m.depth.start() != openni::STATUS_OK || m.color.start() != openni::STATUS_OK) {
      m.FailDevice("cannot start the streams");
    }
  } catch (...) {
    m.Close();
    m.ReleaseAlias();
    openni::OpenNI::shutdown();
    throw;
  }
}

OpenNi2Source::~OpenNi2Source() {
  impl_->Close();
  impl_->ReleaseAlias();
  if (impl_->initialized) openni::OpenNI::shutdown();
}

std::string OpenNi2Source::name() const { return "openni2:" + impl_->Where(); }
CameraIntrinsics OpenNi2Source::intrinsics() const { return impl_->intrinsics; }
bool OpenNi2Source::is_recording() const { return impl_->playback; }
long OpenNi2Source::recorded_frames() const { return impl_->recorded; }

std::optional<RgbdFrame> OpenNi2Source::DoNext() {
  Impl& m = *impl_;
  if (m.ended) return std::nullopt;
  if ((m.options.max_frames > 0 && m.frames >= m.options.max_frames) ||
      (m.playback && m.depth_read >= m.recorded)) {
    m.ended = true;
    m.Close();
    return std::nullopt;
  }
  // Colour first: on equal timestamps OpenNI hands out the first stream of this list.
  openni::VideoStream* streams[] = {&m.color, &m.depth};
  const int w = m.intrinsics.width, h = m.intrinsics.height;
  for (;;) {
    int ready = -1;
    const openni::Status s = openni::OpenNI::waitForAnyStream(
        streams, 2, &ready, static_cast<int>(m.options.frame_timeout.count()));
    if (s != openni::STATUS_OK) {
      m.FailDevice("no frame within " + std::to_string(m.options.frame_timeout.count()) + " ms" +
                   (m.playback ? " (frame " + std::to_string(m.frames + 1) + " of " +
                                     std::to_string(m.recorded) + ")"
                               : std::string()));
    }
    openni::VideoFrameRef frame;
    if (streams[ready]->readFrame(&frame) != openni::STATUS_OK) m.FailDevice("readFrame failed");
    const size_t row_bytes = static_cast<size_t>(w) * (ready == 0 ? 3 : 2);
    if (frame.getWidth() != w || frame.getHeight() != h || !frame.getData() ||
        frame.getStrideInBytes() < static_cast<int>(row_bytes) ||
        frame.getDataSize() < frame.getStrideInBytes() * (h - 1) + static_cast<int>(row_bytes)) {
      m.FailDevice(std::string(ready == 0 ? "colour" : "depth") + " frame " +
                   std::to_string(frame.getFrameIndex()) + " is " + std::to_string(frame.getWidth()) +
                   "x" + std::to_string(frame.getHeight()) + " with " +
                   std::to_string(frame.getDataSize()) + " bytes (expected " + std::to_string(w) + "x" +
                   std::to_string(h) + ")");
    }
    const auto* data = static_cast<const uint8_t*>(frame.getData());
    if (ready == 0) {
      if (m.last_rgb.empty()) m.last_rgb.create(h, w, CV_8UC3);
      for (int v = 0; v < h; ++v) {
        std::memcpy(m.last_rgb.ptr(v), data + static_cast<size_t>(v) * frame.getStrideInBytes(), row_bytes);
      }
      continue;
    }
    ++m.depth_read;
    if (m.last_rgb.empty()) {  // depth before any colour: nothing to pair it with
      if (m.playback && m.depth_read >= m.recorded) {
        m.ended = true;
        m.Close();
        return std::nullopt;
      }
      continue;
    }
    RgbdFrame f;
    f.timestamp = std::chrono::microseconds(frame.getTimestamp());
    f.intrinsics = m.intrinsics;
    f.rgb = m.last_rgb.clone();
    f.depth_m.create(h, w, CV_32FC1);
    for (int v = 0; v < h; ++v) {
      const auto* row = reinterpret_cast<const uint16_t*>(data + static_cast<size_t>(v) * frame.getStrideInBytes());
      float* out = f.depth_m.ptr<float>(v);
      for (int u = 0; u < w; ++u) out[u] = static_cast<float>(row[u]) * m.depth_scale_m;
    }
    ++m.frames;
    return f;
  }
}

}  // namespace sensors
