#include "sim/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <vector>

#include "common/error.h"

namespace sim {
namespace {

// GL constants, to avoid pulling in GL headers for two queries.
constexpr unsigned kGlRenderer = 0x1F01;
constexpr unsigned kGlVersion = 0x1F02;
using GlGetString = const unsigned char* (*)(unsigned);

struct Candidate {
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string platform;
};

template <typename F>
F Proc(const char* name) {
  return reinterpret_cast<F>(eglGetProcAddress(name));
}

bool HasExtension(const char* list, std::string_view ext) {
  if (!list) return false;
  std::string_view all(list);
  size_t pos = 0;
  while ((pos = all.find(ext, pos)) != std::string_view::npos) {
    const size_t end = pos + ext.size();
    if ((pos == 0 || all[pos - 1] == ' ') && (end == all.size() || all[end] == ' ')) return true;
    pos = end;
  }
  return false;
}

std::vector<Candidate> DeviceDisplays() {
  std::vector<Candidate> out;
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!HasExtension(client, "EGL_EXT_platform_device")) return out;
  auto query_devices = Proc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
  auto get_display = Proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  if (!query_devices || !get_display) return out;
  EGLint count = 0;
  if (!query_devices(0, nullptr, &count) || count <= 0) return out;
  std::vector<EGLDeviceEXT> devices(static_cast<size_t>(count));
  query_devices(count, devices.data(), &count);
  for (EGLint i = 0; i < count; ++i) {
    EGLDisplay d = get_display(EGL_PLATFORM_DEVICE_EXT, devices[static_cast<size_t>(i)], nullptr);
    if (d != EGL_NO_DISPLAY) out.push_back({d, "device " + std::to_string(i)});
  }
  return out;
}

Candidate SurfacelessDisplay() {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!HasExtension(client, "EGL_MESA_platform_surfaceless")) return {};
  auto get_display = Proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  if (!get_display) return {};
  return {get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr), "surfaceless"};
}

std::string Vendor(EGLDisplay d) {
  const char* v = eglQueryString(d, EGL_VENDOR);
  return v ? v : "unknown vendor";
}

// Initialises `d` and creates a desktop OpenGL context on it; returns EGL_NO_CONTEXT (display
// terminated) on failure, with the reason in `why`.
EGLContext TryContext(EGLDisplay d, std::string& why) {
  EGLint major = 0, minor = 0;
  if (!eglInitialize(d, &major, &minor)) {
    why = "eglInitialize failed";
    return EGL_NO_CONTEXT;
  }
  if (!HasExtension(eglQueryString(d, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context")) {
    why = "no EGL_KHR_surfaceless_context";
    eglTerminate(d);
    return EGL_NO_CONTEXT;
  }
  const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                   EGL_OPENGL_BIT,   EGL_RED_SIZE,     8,
                                   EGL_GREEN_SIZE,   8,                EGL_BLUE_SIZE,
                                   8,                EGL_DEPTH_SIZE,   24,
                                   EGL_NONE};
  EGLConfig config = nullptr;
  EGLint n = 0;
  if (!eglChooseConfig(d, config_attribs, &config, 1, &n) || n < 1) {
    // Some device displays offer no pbuffer configs; surfaceless rendering needs none.
    const EGLint relaxed[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    if (!eglChooseConfig(d, relaxed, &config, 1, &n) || n < 1) {
      why = "no OpenGL-capable EGL config";
      eglTerminate(d);
      return EGL_NO_CONTEXT;
    }
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    why = "eglBindAPI(EGL_OPENGL_API) failed";
    eglTerminate(d);
    return EGL_NO_CONTEXT;
  }
  EGLContext ctx = eglCreateContext(d, config, EGL_NO_CONTEXT, nullptr);
  if (ctx == EGL_NO_CONTEXT) {
    why = "eglCreateContext failed";
    eglTerminate(d);
    return EGL_NO_CONTEXT;
  }
  if (!eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
    why = "eglMakeCurrent failed";
    eglDestroyContext(d, ctx);
    eglTerminate(d);
    return EGL_NO_CONTEXT;
  }
  return ctx;
}

EglPlatform ResolvePlatform(const EglOptions& options) {
  if (!options.allow_env_override) return options.platform;
  const char* env = std::getenv("WAYFINDER_EGL");
  if (!env || !*env) return options.platform;
  const std::string_view v(env);
  if (v == "surfaceless") return EglPlatform::kSurfaceless;
  if (v == "device") return EglPlatform::kDevice;
  if (v == "auto") return EglPlatform::kAuto;
  throw wf::InputError("WAYFINDER_EGL = \"" + std::string(v) +
                       "\": must be surfaceless, device or auto");
}

}  // namespace

std::unique_ptr<EglContext> EglContext::Create(const EglOptions& options) {
  const EglPlatform platform = ResolvePlatform(options);
  std::vector<Candidate> order;
  if (platform == EglPlatform::kSurfaceless) {
    order.push_back(SurfacelessDisplay());
  } else {
    std::vector<Candidate> devices = DeviceDisplays();
    if (platform == EglPlatform::kDevice) {
      order = devices;
    } else {
      // NVIDIA devices first; then surfaceless Mesa; then the remaining devices.
      std::vector<Candidate> others;
      for (Candidate& c : devices) {
        EGLint major = 0, minor = 0;
        bool nvidia = false;
        if (eglInitialize(c.display, &major, &minor)) {
          nvidia = Vendor(c.display).find("NVIDIA") != std::string::npos;
          eglTerminate(c.display);
        }
        (nvidia ? order : others).push_back(c);
      }
      order.push_back(SurfacelessDisplay());
      order.insert(order.end(), others.begin(), others.end());
    }
  }

  std::string tried;
  for (const Candidate& c : order) {
    if (c.display == EGL_NO_DISPLAY) continue;
    std::string why;
    EGLContext ctx = TryContext(c.display, why);
    if (ctx == EGL_NO_CONTEXT) {
      tried += (tried.empty() ? "" : "; ") + c.platform + ": " + why;
      continue;
    }
    std::unique_ptr<EglContext> out(new EglContext());
    out->display_ = c.display;
    out->context_ = ctx;
    out->platform_ = c.platform;
    auto gl_get_string = Proc<GlGetString>("glGetString");
    const unsigned char* renderer = gl_get_string ? gl_get_string(kGlRenderer) : nullptr;
    const unsigned char* version = gl_get_string ? gl_get_string(kGlVersion) : nullptr;
    out->description_ = Vendor(c.display) + " / " +
                        (renderer ? reinterpret_cast<const char*>(renderer) : "?") + " / " +
                        (version ? reinterpret_cast<const char*>(version) : "?");
    if (options.log_choice) {
      std::fprintf(stderr, "EGL: %s, %s\n", out->platform_.c_str(), out->description_.c_str());
    }
    return out;
  }
  const char* wanted = platform == EglPlatform::kSurfaceless ? "surfaceless"
                       : platform == EglPlatform::kDevice    ? "device"
                                                             : "auto";
  throw wf::EnvironmentError("EGL (" + std::string(wanted) + "): no OpenGL context could be created" +
                             (tried.empty() ? std::string(": no EGL display found") : ": " + tried) +
                             " (install libegl-mesa0 and libgl1-mesa-dri, or set WAYFINDER_EGL)");
}

EglContext::~EglContext() {
  EGLDisplay d = static_cast<EGLDisplay>(display_);
  eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(d, static_cast<EGLContext>(context_));
  // Not eglTerminate: displays are per process and shared with other contexts on the same platform.
}

void EglContext::MakeCurrent() {
  if (!eglMakeCurrent(static_cast<EGLDisplay>(display_), EGL_NO_SURFACE, EGL_NO_SURFACE,
                      static_cast<EGLContext>(context_))) {
    throw wf::EnvironmentError("EGL: eglMakeCurrent failed");
  }
}

}  // namespace sim
