// `wayfinder render`: one RGB-D frame of a world from a named camera or a given pose.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/num.h"
#include "scenarios/cli/command.h"
#include "sensors/depth_io.h"
#include "sim/mujoco_model.h"
#include "sim/rgbd_renderer.h"

namespace wfcli {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// Ranges of the numeric flags. Positions stay within 10 km of the origin: the renderer works in
// single-precision floats, which resolve about a millimetre there. Pitch spans straight down to straight
// up (the image x axis stays horizontal, so +-90 is well defined); beyond it the image would be upside
// down. A field of view below 1 degree or above 170 gives focal lengths that overflow or a fisheye no
// pinhole model describes.
constexpr double kMaxPositionM = 1e4;
constexpr double kMaxYawDeg = 360.0;
constexpr double kMaxPitchDeg = 90.0;
constexpr double kMinFovyDeg = 1.0, kMaxFovyDeg = 170.0;

using wf::Num;

// "x,y,z,yaw,pitch" (metres, degrees); every value finite and in range, else wf::InputError naming the
// flag and the value.
Eigen::Isometry3d ParseCameraPose(const std::string& text) {
  std::vector<double> v;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      v.clear();
      break;
    }
  }
  if (v.size() != 5 || text.empty() || text.back() == ',') {
    throw wf::InputError("--camera-pose = \"" + text +
                         "\": expected x,y,z,yaw,pitch (metres, degrees), e.g. 0.5,0,1.6,0,-10");
  }
  const char* names[5] = {"x", "y", "z", "yaw", "pitch"};
  const double limits[5] = {kMaxPositionM, kMaxPositionM, kMaxPositionM, kMaxYawDeg, kMaxPitchDeg};
  for (int i = 0; i < 5; ++i) {
    if (!(std::isfinite(v[i]) && std::abs(v[i]) <= limits[i])) {
      throw wf::InputError("--camera-pose = \"" + text + "\": " + names[i] + " = " + Num(v[i]) + ": must be in [" +
                           Num(-limits[i]) + ", " + Num(limits[i]) + "]" + (i < 3 ? " m" : " degrees"));
    }
  }
  return sim::CameraPoseFromYawPitch({v[0], v[1], v[2]}, v[3] * kDegToRad, v[4] * kDegToRad);
}

class RenderCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    app.add_option("--world", world_, "MJCF world file (e.g. worlds/demo/demo.xml)")->required();
    auto* camera = app.add_option("--camera", camera_, "name of an MJCF camera in the world");
    auto* pose = app.add_option("--camera-pose", pose_,
                                "camera pose x,y,z,yaw,pitch (metres; degrees, yaw from +x about "
                                "+z, pitch up from horizontal)");
    camera->excludes(pose);
    app.add_option("--fovy-deg", fovy_deg_, "vertical field of view for --camera-pose, degrees")
        ->capture_default_str();
    app.add_option("--width", render_.width, "image width, pixels")->capture_default_str();
    app.add_option("--height", render_.height, "image height, pixels")->capture_default_str();
    app.add_flag("--no-shadows", no_shadows_, "turn shadows off (faster)");
    app.add_flag("--reflections", render_.reflections, "turn reflections on");
    app.add_option("--out", out_, "output folder: rgb.png, depth.png (16-bit mm), "
                                  "depth_preview.png, intrinsics.json")
        ->required();
    app.footer(
        "Example: wayfinder render --world worlds/demo/demo.xml --camera corridor --out out/demo");
  }

  int Run() override {
    // Every flag is checked, by its own name, before the world is loaded.
    render_.shadows = !no_shadows_;
    render_.Validate({{"width", "--width"}, {"height", "--height"}});
    if (camera_.empty() && pose_.empty()) {
      throw wf::InputError("render: give --camera NAME or --camera-pose x,y,z,yaw,pitch");
    }
    if (!(fovy_deg_ >= kMinFovyDeg && fovy_deg_ <= kMaxFovyDeg)) {
      throw wf::InputError("--fovy-deg = " + Num(fovy_deg_) + ": must be in [" + Num(kMinFovyDeg) + ", " +
                           Num(kMaxFovyDeg) + "] degrees");
    }
    std::optional<Eigen::Isometry3d> T_world_camera;
    if (!pose_.empty()) T_world_camera = ParseCameraPose(pose_);

    sim::MjModelPtr model = sim::LoadModelFromFile(world_);
    const int camera_id =
        camera_.empty() ? -1 : sim::RequireId(*model, mjOBJ_CAMERA, camera_);
    wf::EnsureWritableDirectory(out_);

    sim::MjDataPtr data = sim::MakeData(*model);
    mj_forward(model.get(), data.get());
    auto renderer = sim::RgbdRenderer::Create(*model, render_);
    const sensors::RgbdFrame frame =
        camera_id >= 0 ? renderer->RenderCamera(*data, camera_id)
                       : renderer->RenderPose(*data, *T_world_camera, fovy_deg_ * kDegToRad);

    const std::filesystem::path out(out_);
    sensors::WriteRgbPng(out / "rgb.png", frame.rgb);
    sensors::WriteDepthPng(out / "depth.png", frame.depth_m, sensors::DepthScale::kMillimetres);
    sensors::WriteDepthPreviewPng(out / "depth_preview.png", frame.depth_m);

    const sensors::CameraIntrinsics& k = frame.intrinsics;
    nlohmann::json T = nlohmann::json::array();
    const Eigen::Matrix4d M = frame.T_world_camera->matrix();
    for (int r = 0; r < 4; ++r) T.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
    const nlohmann::json info = {
        {"width", k.width},
        {"height", k.height},
        {"fx", k.fx},
        {"fy", k.fy},
        {"cx", k.cx},
        {"cy", k.cy},
        {"depth_units_per_m", sensors::UnitsPerMetre(sensors::DepthScale::kMillimetres)},
        {"depth_convention", "z depth, 0 = no reading"},
        {"camera", camera_.empty() ? nlohmann::json(nullptr) : nlohmann::json(camera_)},
        {"T_world_camera", T},
        {"camera_frame", "x right, y down, z forward"},
        {"world", world_},
        {"znear_m", renderer->znear_m()},
        {"zfar_m", renderer->zfar_m()},
        {"egl", renderer->egl().platform() + ": " + renderer->egl().description()},
    };
    wf::WriteFileAtomically(out / "intrinsics.json", info.dump(2) + "\n");

    int valid = cv::countNonZero(frame.depth_m > 0.0f);
    double lo = 0.0, hi = 0.0;
    cv::minMaxLoc(frame.depth_m, &lo, &hi, nullptr, nullptr, frame.depth_m > 0.0f);
    std::printf("rendered %dx%d from %s: depth %.2f..%.2f m on %.1f%% of pixels\nwrote %s/{rgb.png, "
                "depth.png, depth_preview.png, intrinsics.json}\n",
                k.width, k.height, camera_.empty() ? ("pose " + pose_).c_str() : camera_.c_str(), lo,
                hi, 100.0 * valid / (k.width * k.height), out_.c_str());
    return 0;
  }

 private:
  std::string world_;
  std::string camera_;
  std::string pose_;
  double fovy_deg_ = 45.0;
  sim::RenderOptions render_;
  bool no_shadows_ = false;
  std::string out_;
};

}  // namespace

WAYFINDER_COMMAND("render", "render one RGB-D frame of a world (off-screen, EGL)", RenderCommand);

}  // namespace wfcli
