// A headless OpenGL context through EGL: no display, no window.
//
// Platforms, in the order `kAuto` tries them:
//  1. an EGL device whose vendor is NVIDIA (EGL_EXT_platform_device), when one exists;
//  2. Mesa's surfaceless platform (EGL_MESA_platform_surfaceless): llvmpipe on a machine with no GPU;
//  3. any other EGL device (Mesa exposes its software renderer as one).
// `WAYFINDER_EGL=surfaceless|device` in the environment overrides the options. The choice is logged
// once to stderr ("EGL: device 0 (NVIDIA), OpenGL 4.6 ..."). The context is made current on the
// creating thread; a context is used by one thread at a time.
#pragma once

#include <memory>
#include <string>

namespace sim {

enum class EglPlatform { kAuto, kSurfaceless, kDevice };

struct EglOptions {
  EglPlatform platform = EglPlatform::kAuto;
  // Honour WAYFINDER_EGL. Tests that pin a platform turn this off.
  bool allow_env_override = true;
  bool log_choice = true;
};

class EglContext {
 public:
  // Throws wf::EnvironmentError with what was tried when no platform gives an OpenGL context.
  static std::unique_ptr<EglContext> Create(const EglOptions& options = {});
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  void MakeCurrent();
  // "surfaceless" or "device N".
  const std::string& platform() const { return platform_; }
  // EGL vendor, GL renderer and version, e.g. "Mesa Project / llvmpipe (LLVM 15.0.6, 256 bits) / 4.5".
  const std::string& description() const { return description_; }

 private:
  EglContext() = default;
  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
  std::string platform_;
  std::string description_;
};

}  // namespace sim
