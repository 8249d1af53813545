// Strict scenario loading, bad input through `wayfinder run` (exit 2 with a one-line message), and
// partial outputs of runs stopped by their time limit or by SIGINT.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "scenarios/scenario.h"
#include "tests/support/test_support.h"
#include "worlds/plan_generator.h"

namespace scenarios {
namespace {

std::filesystem::path Write(const std::string& name, const std::string& text) {
  const std::filesystem::path p = wftest::FreshTempDir("scenario_yaml") / name;
  std::ofstream(p) << text;
  return p;
}

constexpr char kSmall[] = R"(world:
  generate: {seed: 2, layout: double, rooms: 20}
start: {x: 64.2, y: 8.95, heading_deg: 180}
goal: "603"
sensors: {width: 160, height: 120, rate_hz: 15}
)";

TEST(Scenario, EveryShippedScenarioLoadsStrictly) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(wftest::SourceDir() / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    ++n;
    EXPECT_NO_THROW({
      const Scenario s = LoadScenario(e.path());
      EXPECT_FALSE(s.goal.empty()) << e.path();
    }) << e.path();
  }
  EXPECT_GE(n, 10);
}

TEST(Scenario, ReadsTheFieldsItIsGiven) {
  const Scenario s = LoadScenario(Write("a.yaml", std::string(kSmall) + "walker: {latency_s: 0.7}\n"
                                                     "pass: {max_obstacle_collisions: 2, max_scrapes_per_100m: 3.5}\n"));
  EXPECT_EQ(s.world_seed, 2u);
  EXPECT_EQ(s.rooms, 20);
  ASSERT_TRUE(s.start_xy_m.has_value());
  EXPECT_DOUBLE_EQ(s.start_xy_m->x(), 64.2);
  EXPECT_EQ(s.goal, "603");
  EXPECT_EQ(s.width, 160);
  EXPECT_DOUBLE_EQ(s.latency_s, 0.7);
  EXPECT_EQ(s.max_obstacle_collisions, 2);
  EXPECT_DOUBLE_EQ(s.max_scrapes_per_100m, 3.5);
  const Scenario d = LoadScenario(Write("d.yaml", std::string(kSmall)));
  EXPECT_EQ(d.max_obstacle_collisions, 0) << "no obstacle hit unless a scenario says otherwise";
  EXPECT_DOUBLE_EQ(d.max_scrapes_per_100m, 2.0);
}

TEST(Scenario, TheOldCollisionBudgetIsAnErrorNamingItsReplacements) {
  const auto p = Write("old.yaml", std::string(kSmall) + "pass: {goal_radius_m: 1.0, max_collisions: 6}\n");
  try {
    LoadScenario(p);
    FAIL() << "no error";
  } catch (const wf::InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find(p.string() + ": pass.max_collisions: replaced"), std::string::npos) << w;
    EXPECT_NE(w.find("max_obstacle_collisions"), std::string::npos) << w;
    EXPECT_NE(w.find("max_scrapes_per_100m"), std::string::npos) << w;
    EXPECT_EQ(w.find('\n'), std::string::npos) << "one line: " << w;
  }
}

TEST(Scenario, UnknownKeyNamesFileAndKey) {
  const auto p = Write("typo.yaml", std::string(kSmall) + "walker: {latency: 0.7}\n");
  try {
    LoadScenario(p);
    FAIL() << "no error";
  } catch (const wf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("walker.latency"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unknown key"), std::string::npos) << e.what();
  }
}

TEST(Scenario, OutOfRangeValueNamesTheField) {
  EXPECT_THROW(LoadScenario(Write("r.yaml", std::string(kSmall) + "pass: {goal_radius_m: -1}\n")), wf::InputError);
  EXPECT_THROW(LoadScenario(Write("l.yaml", std::string(kSmall) + "localization: gps\n")), wf::InputError);
}

TEST(Scenario, FaultsAreReadAndCheckedByField) {
  const Scenario s = LoadScenario(Write("f.yaml", std::string(kSmall) +
                                                      "faults:\n  - {kind: blackout, at_s: 5, duration_s: 3}\n"
                                                      "  - {kind: kidnap, at_s: 9, to: {x: 50.5, y: 8.95}}\n"));
  ASSERT_EQ(s.faults.size(), 2u);
  EXPECT_EQ(s.faults[0].kind, "blackout");
  EXPECT_DOUBLE_EQ(s.faults[0].duration_s, 3.0);
  EXPECT_EQ(s.faults[1].kind, "kidnap");
  EXPECT_DOUBLE_EQ(s.faults[1].at_s, 9.0);
  EXPECT_DOUBLE_EQ(s.faults[1].to_m.x(), 50.5);
  auto error = [&](const std::string& faults) {
    try {
      LoadScenario(Write("e.yaml", std::string(kSmall) + "faults:\n" + faults));
    } catch (const wf::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("  - {kind: flood, at_s: 1}\n").find("faults[0].kind: must be kidnap or blackout"), std::string::npos);
  EXPECT_NE(error("  - {kind: blackout, at_s: 1}\n").find("faults[0].duration_s: missing"), std::string::npos);
  EXPECT_NE(error("  - {kind: kidnap, at_s: 1}\n").find("faults[0].to: missing"), std::string::npos);
  EXPECT_NE(error("  - {kind: kidnap, at_s: 1, to: {x: 1}}\n").find("faults[0].to: give both x and y"), std::string::npos);
  // A kidnap by distance walked (where on the route, whatever the walk's timing).
  const Scenario d = LoadScenario(Write("d.yaml", std::string(kSmall) +
                                                      "faults:\n  - {kind: kidnap, after_m: 16, to: {x: 1, y: 2}}\n"));
  ASSERT_EQ(d.faults.size(), 1u);
  ASSERT_TRUE(d.faults[0].after_m);
  EXPECT_DOUBLE_EQ(*d.faults[0].after_m, 16.0);
  EXPECT_NE(error("  - {kind: kidnap, at_s: 1, after_m: 3, to: {x: 1, y: 2}}\n").find("faults[0]: give either at_s or after_m"),
            std::string::npos);
  EXPECT_NE(error("  - {kind: blackout, after_m: 3, duration_s: 1}\n").find("faults[0].after_m: only for kind: kidnap"),
            std::string::npos);
  EXPECT_NE(error("  - {kind: kidnap, after_m: -1, to: {x: 1, y: 2}}\n").find("faults[0].after_m"), std::string::npos);
  EXPECT_NE(error("  - {kind: blackout, at_s: 4, duration_s: 1}\n  - {kind: blackout, at_s: 2, duration_s: 1}\n")
                .find("faults[1].at_s: faults must be listed by time"),
            std::string::npos);
  EXPECT_NE(error("  - {kind: blackout, duration_s: 1}\n").find("faults[0].at_s: missing"), std::string::npos);
}

TEST(RunCli, AKidnapIntoAWallExitsTwo) {
  const auto out = wftest::FreshTempDir("kidnap_wall");
  const auto r = wftest::RunWayfinder(
      {"run", Write("k.yaml", std::string(kSmall) + "faults:\n  - {kind: kidnap, at_s: 1, to: {x: -50, y: -50}}\n").string(),
       "--out", out.string(), "--no-voice", "--cache", (out / "cache").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("faults[0].to"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out / "metrics.json"));
}

TEST(RunCli, BadInputExitsTwoWithOneLine) {
  const auto invalid = Write("bad.yaml", "world: [unclosed\n");
  auto r = wftest::RunWayfinder({"run", invalid.string(), "--no-voice"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("invalid YAML"), std::string::npos) << r.err;

  r = wftest::RunWayfinder({"run", "/nonexistent/x.yaml"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("no such scenario file"), std::string::npos) << r.err;

  r = wftest::RunWayfinder({"run", Write("k.yaml", std::string(kSmall) + "colour: red\n").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("colour"), std::string::npos) << r.err;
}

TEST(RunCli, GoalNotOnThePlanListsClosestLabels) {
  std::string text = kSmall;
  text.replace(text.find("\"603\""), 5, "\"6O3\"");
  const auto out = wftest::FreshTempDir("goal_label");
  const auto r = wftest::RunWayfinder({"run", Write("g.yaml", text).string(), "--out", out.string(), "--no-voice",
                                       "--cache", (out / "cache").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("closest"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("603"), std::string::npos) << r.err;
}

TEST(RunCli, StartInsideAWallExitsTwo) {
  worlds::PlanGeneratorOptions g;
  g.seed = 2;
  g.rooms = 20;
  const worlds::GeneratedPlan plan = worlds::GeneratePlan(g);
  const worlds::WallSegment& w = plan.truth.walls.front();
  const Eigen::Vector2d xy = plan.truth.PixelToWorld(0.5 * (w.p0_px + w.p1_px));
  std::string text = kSmall;
  text.replace(text.find("{x: 64.2, y: 8.95, heading_deg: 180}"), 36, "{x: " + std::to_string(xy.x()) + ", y: " + std::to_string(xy.y()) + "}");
  const auto out = wftest::FreshTempDir("start_wall");
  const auto r = wftest::RunWayfinder({"run", Write("w.yaml", text).string(), "--out", out.string(), "--no-voice",
                                       "--cache", (out / "cache").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("inside a wall"), std::string::npos) << r.err;
}

void ExpectIncomplete(const std::filesystem::path& out, const std::string& outcome) {
  ASSERT_TRUE(std::filesystem::exists(out / "metrics.json"));
  const nlohmann::json j = nlohmann::json::parse(wftest::ReadFile(out / "metrics.json"));
  EXPECT_FALSE(j["completed"].get<bool>());
  EXPECT_FALSE(j["passed"].get<bool>());
  EXPECT_EQ(j["outcome"], outcome);
  EXPECT_EQ(j["localization"]["mode"], "full");
  EXPECT_GT(j["frames"].get<int>(), 0);
  const std::string csv = wftest::ReadFile(out / "trajectory.csv");
  EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 2);
  EXPECT_NE(wftest::ReadFile(out / "events.log").find("route_started"), std::string::npos);
}

TEST(RunCli, TimeLimitLeavesIncompleteMetricsAndLogs) {
  const auto out = wftest::FreshTempDir("time_limit");
  const auto r = wftest::RunWayfinder({"run", Write("t.yaml", std::string(kSmall) + "time_limit_s: 2\n").string(), "--out",
                                       (out / "run").string(), "--no-voice", "--cache", (out / "cache").string()});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  ExpectIncomplete(out / "run", "time_limit");
}

TEST(RunCli, SigintLeavesIncompleteMetricsAndLogs) {
  const auto out = wftest::FreshTempDir("sigint");
  const auto yaml = Write("s.yaml", std::string(kSmall) + "time_limit_s: 600\n");
  const pid_t pid = fork();
  if (pid == 0) {
    setenv("OMP_THREAD_LIMIT", "1", 1);
    execl(WAYFINDER_BINARY, WAYFINDER_BINARY, "run", yaml.c_str(), "--out", (out / "run").c_str(), "--no-voice", "--quiet",
          "--cache", (out / "cache").c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Interrupt once the loop is under way (trajectory rows are written), whenever that is.
  const auto csv = out / "run" / "trajectory.csv";
  for (int i = 0; i < 6000; ++i) {
    if (std::filesystem::exists(csv) && std::filesystem::file_size(csv) > 2000) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  ExpectIncomplete(out / "run", "interrupted");
}

}  // namespace
}  // namespace scenarios
