// Conformance of the recorded-log sources: TUM (written here, and the shared fr1/xyz), fakenect dumps
// (written here, and the shared Kinect recording), an .oni recording written here and played through
// OpenNI2 (libOniFile), and the Kinect model decorator over them.
#include <map>
#include <random>

#include "sensors/fakenect.h"
#include "sensors/kinect_model.h"
#include "sensors/oni_writer.h"
#include "sensors/openni2_source.h"
#include "sensors/tum_log.h"
#include "tests/conformance/conformance.h"
#include "tests/support/test_support.h"

namespace conformance {
namespace {

// A small scene: a wall at 2.5 m with a box at 1.2 m, 640x480, n frames 33 ms apart.
class SceneSource : public sensors::RgbdSource {
 public:
  explicit SceneSource(int n) : n_(n) {}
  std::string name() const override { return "scene"; }
  sensors::CameraIntrinsics intrinsics() const override {
    return sensors::CameraIntrinsics::FromVerticalFov(640, 480, 0.8);
  }

 private:
  std::optional<sensors::RgbdFrame> DoNext() override {
    if (i_ >= n_) return std::nullopt;
    sensors::RgbdFrame f;
    f.timestamp = std::chrono::milliseconds(1000 + 33 * i_);
    f.intrinsics = intrinsics();
    f.rgb = cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 100, 110 + i_));
    f.depth_m = cv::Mat(480, 640, CV_32FC1, cv::Scalar(2.5f));
    f.depth_m(cv::Rect(250 + 5 * i_, 150, 120, 200)).setTo(cv::Scalar(1.2f));
    f.T_world_camera = Eigen::Isometry3d::Identity();
    ++i_;
    return f;
  }
  int n_, i_ = 0;
};

std::filesystem::path WrittenLog(const std::string& format) {
  static std::map<std::string, std::filesystem::path> made;
  if (!made.count(format)) {
    const auto dir = wftest::FreshTempDir("conformance_" + format);
    SceneSource scene(6);
    if (format == "tum") {
      sensors::RecordTum(scene, dir);
    } else if (format == "oni") {
      sensors::RecordOni(scene, dir / "scene.oni");
    } else {
      sensors::RecordFakenect(scene, dir);
    }
    made[format] = dir;
  }
  return made[format];
}

std::vector<SourceCase> Cases() {
  return {
      {"scene_with_kinect_model",
       [](std::string*) -> std::unique_ptr<sensors::RgbdSource> {
         return std::make_unique<sensors::KinectModelSource>(std::make_unique<SceneSource>(6),
                                                             sensors::KinectModelOptions{},
                                                             std::mt19937(1));
       },
       6},
      {"tum_written",
       [](std::string*) -> std::unique_ptr<sensors::RgbdSource> {
         return std::make_unique<sensors::TumSource>(WrittenLog("tum"));
       },
       6},
      {"tum_shared_fr1_xyz",
       [](std::string* why) -> std::unique_ptr<sensors::RgbdSource> {
         const auto d = wftest::SharedDataDir() / "tum_fr1_xyz";
         if (wftest::SharedDataDir().empty() || !std::filesystem::exists(d)) {
           *why = "../shared/data/tum_fr1_xyz is absent";
           return nullptr;
         }
         return std::make_unique<sensors::TumSource>(d);
       },
       32},
      {"fakenect_written",
       [](std::string*) -> std::unique_ptr<sensors::RgbdSource> {
         return std::make_unique<sensors::FakenectDumpSource>(WrittenLog("fakenect"));
       },
       6},
      {"fakenect_shared_kinect1",
       [](std::string* why) -> std::unique_ptr<sensors::RgbdSource> {
         const auto d = wftest::SharedDataDir() / "kinect1_fakenect/session";
         if (wftest::SharedDataDir().empty() || !std::filesystem::exists(d)) {
           *why = "../shared/data/kinect1_fakenect/session is absent";
           return nullptr;
         }
         return std::make_unique<sensors::FakenectDumpSource>(d);
       },
       20},
      {"oni_written_via_openni2",
       [](std::string*) -> std::unique_ptr<sensors::RgbdSource> {
         sensors::OpenNi2SourceOptions o;
         o.uri = (WrittenLog("oni") / "scene.oni").string();
         return std::make_unique<sensors::OpenNi2Source>(o);
       },
       6},
  };
}

INSTANTIATE_TEST_SUITE_P(Logs, RgbdSourceConformance, ::testing::ValuesIn(Cases()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace conformance
