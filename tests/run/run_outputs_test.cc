// What a closed-loop run leaves behind, checked from outside through `wayfinder run`: the waist stream
// recorded as a TUM log through the Kinect v1 model, a mesh obstacle in the built world, the same
// results whatever --jobs is, and a report that headless Chromium renders with its embedded images.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sensors/trajectory.h"
#include "sensors/tum_log.h"
#include "tests/support/test_support.h"

namespace {

// A short straight-corridor run on a small generated floor (about 8 m, a few seconds of wall time).
std::string SmallScenario(const std::string& extra) {
  return "world:\n  generate: {seed: 2, layout: double, rooms: 20}\n"
         "start: {x: 64.2, y: 8.95, heading_deg: 180}\ngoal: \"602\"\n"
         "sensors: {width: 160, height: 120, rate_hz: 15" + extra + "}\n"
         "time_limit_s: 40\npass: {goal_radius_m: 1.0}\n";
}

std::filesystem::path WriteScenario(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  std::filesystem::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

nlohmann::json Metrics(const std::filesystem::path& run) {
  return nlohmann::json::parse(wftest::ReadFile(run / "metrics.json"));
}

TEST(RunOutputs, KinectStreamIsRecordedAsATumLogWithTruePoses) {
  const auto dir = wftest::FreshTempDir("run_tum");
  const std::string table = (wftest::SourceDir() / "scenarios" / "assets" / "table.obj").string();
  const auto yaml = WriteScenario(dir, "k.yaml",
                                  SmallScenario(", model: kinect_v1") + "save_frames: tum\nobstacles:\n  items:\n"
                                  "    - {shape: mesh, mesh: " + table + ", x: 61.0, y: 7.9}\n");
  const auto r = wftest::RunWayfinder({"run", yaml.string(), "--out", (dir / "run").string(), "--no-voice", "--quiet",
                                       "--cache", (dir / "cache").string()});
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  const nlohmann::json m = Metrics(dir / "run");
  EXPECT_EQ(m["sensors"]["model"], "kinect_v1");
  EXPECT_EQ(m["sensors"]["recording"], "tum");
  const int frames = m["frames"].get<int>();
  ASSERT_GT(frames, 20);

  // Every frame the stack saw is in the log, with the camera's true pose, readable by the TUM reader.
  sensors::TumSource log(dir / "run" / "tum");
  EXPECT_EQ(static_cast<int>(log.frame_count()), frames);
  EXPECT_EQ(static_cast<int>(log.groundtruth().size()), frames);
  EXPECT_EQ(log.intrinsics().width, 160);
  long zero = 0, pixels = 0;
  float lo = 1e9f, hi = 0.0f;
  for (int i = 0; i < frames; ++i) {
    const std::optional<sensors::RgbdFrame> f = log.Next();
    ASSERT_TRUE(f.has_value()) << i;
    ASSERT_TRUE(f->T_world_camera.has_value()) << i;
    for (int y = 0; y < f->depth_m.rows; ++y) {
      for (int x = 0; x < f->depth_m.cols; ++x) {
        const float z = f->depth_m.at<float>(y, x);
        ++pixels;
        if (z == 0.0f) { ++zero; continue; }
        lo = std::min(lo, z);
        hi = std::max(hi, z);
      }
    }
  }
  EXPECT_FALSE(log.Next().has_value());
  // The Kinect model's range (0.8-4.0 m, plus a few sigma of noise) and its missing readings: the
  // renderer's own depth runs the corridor's length, 20 m and more.
  EXPECT_GT(lo, 0.75f);
  EXPECT_LT(hi, 4.2f);
  EXPECT_GT(static_cast<double>(zero) / pixels, 0.05);

  // The first ground-truth pose is the waist camera at the start, 1 m above the floor.
  const sensors::Trajectory gt = sensors::ReadTumTrajectory(dir / "run" / "tum" / "groundtruth.txt");
  ASSERT_FALSE(gt.empty());
  const Eigen::Vector3d t0 = gt.front().T_world_camera.translation();
  EXPECT_NEAR(t0.x(), 64.2, 0.4);
  EXPECT_NEAR(t0.y(), 8.95, 0.4);
  EXPECT_NEAR(t0.z(), 1.0, 0.2);

  // The table went into the world as a visual mesh with a box proxy.
  std::string world;
  for (const auto& e : std::filesystem::directory_iterator(dir / "cache")) {
    if (std::filesystem::exists(e.path() / "world" / "world.xml")) world = wftest::ReadFile(e.path() / "world" / "world.xml");
  }
  EXPECT_NE(world.find("<mesh"), std::string::npos);
}

TEST(RunOutputs, FakenectRecordingNeedsVgaFrames) {
  const auto dir = wftest::FreshTempDir("run_fakenect");
  const auto yaml = WriteScenario(dir, "f.yaml", SmallScenario("") + "save_frames: fakenect\n");
  const auto r = wftest::RunWayfinder({"run", yaml.string(), "--out", (dir / "run").string(), "--no-voice", "--quiet",
                                       "--cache", (dir / "cache").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("save_frames: fakenect records 640x480 frames only"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "run" / "metrics.json"));
}

TEST(RunOutputs, JobsDoNotChangeResults) {
  const auto dir = wftest::FreshTempDir("run_jobs");
  const auto a = WriteScenario(dir, "a.yaml", SmallScenario("") + "seed: 4\n");
  const auto b = WriteScenario(dir, "b.yaml", SmallScenario("") + "seed: 5\nwalker: {perception_sigma_deg: 20}\n");
  for (const char* jobs : {"1", "2"}) {
    const auto r = wftest::RunWayfinder({"run", a.string(), b.string(), "--jobs", jobs, "--out",
                                         (dir / (std::string("j") + jobs)).string(), "--no-voice", "--no-report",
                                         "--quiet", "--cache", (dir / "cache").string()});
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  }
  for (const char* name : {"a", "b"}) {
    // Same seeds, same runs: every row of the trajectory and every metric but the clocks.
    EXPECT_EQ(wftest::ReadFile(dir / "j1" / name / "trajectory.csv"), wftest::ReadFile(dir / "j2" / name / "trajectory.csv")) << name;
    nlohmann::json m1 = Metrics(dir / "j1" / name), m2 = Metrics(dir / "j2" / name);
    for (nlohmann::json* m : {&m1, &m2}) {
      for (const char* clock : {"wall_time_s", "real_time_factor", "stage_wall_s"}) m->erase(clock);
    }
    EXPECT_EQ(m1.dump(), m2.dump()) << name;
    EXPECT_GT(m1["frames"].get<int>(), 20) << name;
    // Contacts and criteria agree with each other: the counts are the listed events by kind, the rate
    // is per 100 m of the path walked, and the run passed exactly when every listed criterion did.
    int obstacle = 0, scrapes = 0;
    for (const nlohmann::json& c : m1["contacts"]) {
      const std::string geom = c["geom"];
      EXPECT_EQ(c["kind"], geom.rfind("wall", 0) == 0 ? "scrape" : "obstacle") << geom;
      EXPECT_GE(c["end_s"].get<double>(), c["at_s"].get<double>());
      (c["kind"] == "obstacle" ? obstacle : scrapes)++;
    }
    EXPECT_EQ(m1["obstacle_collisions"].get<int>(), obstacle) << name;
    EXPECT_EQ(m1["scrapes"].get<int>(), scrapes) << name;
    EXPECT_NEAR(m1["scrapes_per_100m"].get<double>(), 100.0 * scrapes / m1["path_length_m"].get<double>(), 1e-9);
    bool all = true;
    std::set<std::string> names;
    for (const nlohmann::json& c : m1["criteria"]) {
      names.insert(c["name"].get<std::string>());
      all = all && c["passed"].get<bool>();
    }
    EXPECT_EQ(m1["passed"].get<bool>(), all) << name;
    EXPECT_EQ(m1["failed_criteria"].empty(), all) << name;
    for (const char* c : {"completed", "pass.goal_radius_m", "pass.max_obstacle_collisions", "pass.max_scrapes_per_100m"}) {
      EXPECT_TRUE(names.count(c)) << name << ": " << c;
    }
  }
  // The two walkers differ (perception error), so equal files are not a coincidence of both.
  EXPECT_NE(wftest::ReadFile(dir / "j1" / "a" / "trajectory.csv"), wftest::ReadFile(dir / "j1" / "b" / "trajectory.csv"));
  const nlohmann::json summary = nlohmann::json::parse(wftest::ReadFile(dir / "j2" / "summary.json"));
  ASSERT_TRUE(summary["runs"].is_array());
  EXPECT_EQ(summary["runs"].size(), 2u);
  EXPECT_EQ(summary["totals"]["runs"], 2);
}

// The scenario body of SmallScenario, indented as an episode of a suite file.
std::string AsEpisode(const std::string& id, const std::string& extra) {
  std::istringstream in(SmallScenario("") + extra);
  std::string out = "  - id: " + id + "\n", line;
  while (std::getline(in, line)) out += "    " + line + "\n";
  return out;
}

TEST(RunOutputs, ASuiteRunsItsEpisodesWithTotalsAndJunit) {
  const auto dir = wftest::FreshTempDir("run_suite");
  const auto suite = WriteScenario(dir, "tiny.yaml", "description: two walkers\nepisodes:\n" + AsEpisode("a", "seed: 4\n") +
                                                         AsEpisode("b", "seed: 5\nwalker: {perception_sigma_deg: 20}\n"));
  const auto r = wftest::RunWayfinder({"suite", "run", suite.string(), "--jobs", "2", "--out", (dir / "out").string(),
                                       "--no-voice", "--no-report", "--quiet", "--cache", (dir / "cache").string()});
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  const nlohmann::json summary = nlohmann::json::parse(wftest::ReadFile(dir / "out" / "summary.json"));
  ASSERT_EQ(summary["runs"].size(), 2u);
  EXPECT_EQ(summary["runs"][0]["scenario"], "a");
  EXPECT_EQ(summary["runs"][1]["scenario"], "b");
  const nlohmann::json& t = summary["totals"];
  EXPECT_EQ(t["runs"], 2);
  EXPECT_EQ(t["passed"].get<int>() + t["failed"].get<int>(), 2) << "no errors";
  EXPECT_EQ(r.exit_code == 0, t["passed"] == 2);
  // The totals are the runs' own figures.
  int successes = 0, scrapes = 0;
  double path = 0;
  for (const nlohmann::json& run : summary["runs"]) {
    successes += run["metrics"]["success"].get<bool>();
    scrapes += run["metrics"]["scrapes"].get<int>();
    path += run["metrics"]["path_length_m"].get<double>();
  }
  EXPECT_DOUBLE_EQ(t["success_rate"].get<double>(), successes / 2.0);
  EXPECT_NEAR(t["scrapes_per_100m"].get<double>(), 100.0 * scrapes / path, 1e-9);
  EXPECT_LE(t["success_rate_ci95"][0].get<double>(), t["success_rate"].get<double>());
  EXPECT_GE(t["success_rate_ci95"][1].get<double>(), t["success_rate"].get<double>());
  EXPECT_EQ(summary["failures"].size(), static_cast<size_t>(t["failed"].get<int>()));
  const std::string junit = wftest::ReadFile(dir / "out" / "junit.xml");
  EXPECT_NE(junit.find("<testsuite name=\"tiny\" tests=\"2\""), std::string::npos) << junit;
  EXPECT_NE(junit.find("name=\"a\""), std::string::npos) << junit;
  EXPECT_NE(junit.find("name=\"b\""), std::string::npos) << junit;
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "a" / "metrics.json"));

  // One episode alone, as the batch's children run it: the same walk.
  const auto one = wftest::RunWayfinder({"run", suite.string(), "--episode", "b", "--out", (dir / "b").string(),
                                         "--no-voice", "--no-report", "--quiet", "--cache", (dir / "cache").string()});
  ASSERT_TRUE(one.exit_code == 0 || one.exit_code == 1) << one.err;
  EXPECT_EQ(wftest::ReadFile(dir / "b" / "trajectory.csv"), wftest::ReadFile(dir / "out" / "b" / "trajectory.csv"));
  const auto missing = wftest::RunWayfinder({"run", suite.string(), "--episode", "zz", "--out", (dir / "z").string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("--episode zz: no episode with this id"), std::string::npos) << missing.err;
}

// Episode f39_e02 of `suite generate --seed 2026 --floors 50 --episodes-per-floor 4` (issue #16's first
// 200-episode suite): at 19.9 s the head camera's sign reader met a plate outline whose corners fell
// together and OpenCV's assertion on a rectified plate of no width ended the run ("unexpected
// error"). The walk must end with a verdict (0 or 1). While the loop walks the same way this replays
// that frame; a change to the walk leaves it a plain end-to-end run on a loop floor.
TEST(RunOutputs, ALoopFloorEpisodeFromTheFirstSuiteEndsWithAVerdict) {
  const auto dir = wftest::FreshTempDir("run_f39");
  const auto suite = WriteScenario(dir, "f39.yaml",
                                   "episodes:\n"
                                   "  - id: f39_e02\n"
                                   "    world: {generate: {seed: 18665868, layout: loop, rooms: 40, style: double}}\n"
                                   "    start: {label: \"EXIT\"}\n"
                                   "    goal: \"628\"\n"
                                   "    walker: {speed_mps: 1.02, perception_sigma_deg: 13.4, latency_s: 0.57}\n"
                                   "    obstacles:\n"
                                   "      items:\n"
                                   "        - {shape: cylinder, route_fraction: 0.50, offset_m: 0.26, radius_m: 0.16, "
                                   "height_m: 0.9}\n"
                                   "    time_limit_s: 240\n"
                                   "    seed: 598194\n");
  const auto r = wftest::RunWayfinder({"run", suite.string(), "--episode", "f39_e02", "--out", (dir / "run").string(),
                                       "--no-voice", "--no-report", "--quiet", "--cache", (dir / "cache").string()});
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.exit_code << ": " << r.err;
  EXPECT_EQ(r.err.find("unexpected error"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "run" / "metrics.json"));
}

// Pixels within `tol` of a BGR colour.
int CountColour(const cv::Mat& bgr, cv::Vec3b c, int tol) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      n += std::abs(p[0] - c[0]) <= tol && std::abs(p[1] - c[1]) <= tol && std::abs(p[2] - c[2]) <= tol;
    }
  }
  return n;
}

TEST(RunOutputs, ReportRendersInHeadlessChromium) {
  if (std::system("command -v chromium >/dev/null 2>&1") != 0) {
    FAIL() << "chromium is not installed (scripts/setup.sh installs Debian's chromium package)";
  }
  const auto dir = wftest::FreshTempDir("run_chromium");
  const auto yaml = WriteScenario(dir, "c.yaml", SmallScenario(""));
  const auto r = wftest::RunWayfinder({"run", yaml.string(), "--out", (dir / "run").string(), "--quiet", "--cache",
                                       (dir / "cache").string()});
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  const auto png = dir / "shot.png";
  const std::string cmd = "chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --user-data-dir=" +
                          (dir / "profile").string() + " --window-size=1200,2400 --screenshot=" + png.string() +
                          " file://" + std::filesystem::absolute(dir / "run" / "report.html").string() + " >" +
                          (dir / "chromium.log").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << wftest::ReadFile(dir / "chromium.log");
  const cv::Mat shot = cv::imread(png.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(shot.empty()) << wftest::ReadFile(dir / "chromium.log");
  EXPECT_EQ(shot.cols, 1200);
  // The title's verdict (CSS colours #080 / #c00).
  const bool passed = Metrics(dir / "run")["passed"].get<bool>();
  EXPECT_GT(CountColour(shot, passed ? cv::Vec3b(0, 136, 0) : cv::Vec3b(0, 0, 204), 30), 100);
  // Colours that only the embedded trajectory.png holds (data: URI): the walked path's green and the
  // instant goals' orange. A page whose image failed to decode shows neither.
  EXPECT_GT(CountColour(shot, cv::Vec3b(40, 160, 40), 20), 30);
  EXPECT_GT(CountColour(shot, cv::Vec3b(0, 140, 255), 25), 30);
  // The inline SVG plot of the cue error (#e65100).
  EXPECT_GT(CountColour(shot, cv::Vec3b(0, 81, 230), 25), 30);
}

}  // namespace
