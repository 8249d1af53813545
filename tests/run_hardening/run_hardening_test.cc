// Issue #19's defects of `wayfinder run`, each reproduced through the CLI: non-finite values, values
// checked before any work under the user's own key, a start the walker cannot begin from, duplicate
// keys and absurd nesting, one run per folder, a rerun that replaces the earlier run's files, and
// SIGTERM treated as SIGINT. Plus the one declaration per tunable (scenarios/tunables.h).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "scenarios/scenario.h"
#include "scenarios/tunables.h"
#include "tests/support/test_support.h"

namespace scenarios {
namespace {

// A short run on a small generated floor: EXIT to 603, about 8 m.
constexpr char kStart[] = "start: {x: 64.2, y: 8.95, heading_deg: 180}\n";
std::string Small(const std::string& start = kStart, const std::string& extra = "") {
  return "world:\n  generate: {seed: 2, layout: double, rooms: 20}\n" + start +
         "goal: \"603\"\nsensors: {width: 160, height: 120, rate_hz: 15}\n" + extra;
}

std::filesystem::path Write(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  std::filesystem::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

struct RunDir {
  std::filesystem::path dir = wftest::FreshTempDir("run_hardening");
  wftest::CommandResult Go(const std::string& yaml_text, const std::string& out = "run") {
    const auto yaml = Write(dir, "s.yaml", yaml_text);
    return wftest::RunWayfinder({"run", yaml.string(), "--out", (dir / out).string(), "--no-voice", "--no-report",
                                 "--quiet", "--cache", (dir / "cache").string()});
  }
};

void ExpectBadInput(const wftest::CommandResult& r, const std::vector<std::string>& words) {
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  EXPECT_EQ(r.err.rfind("wayfinder: ", 0), 0u) << r.err;
  for (const std::string& w : words) EXPECT_NE(r.err.find(w), std::string::npos) << "'" << w << "' in: " << r.err;
}

// ---- 1. Non-finite values are bad input (the heading used to hang the run in mj_step). ----

TEST(RunHardening, NonFiniteValuesAnywhereAreBadInput) {
  RunDir run;
  for (const char* v : {".inf", ".nan", "-.inf", ".NaN"}) {
    ExpectBadInput(run.Go(Small(std::string("start: {x: 64.2, y: 8.95, heading_deg: ") + v + "}\n")),
                   {"start.heading_deg", "finite"});
  }
  ExpectBadInput(run.Go(Small(kStart, "walker: {speed_mps: .nan}\n")), {"walker.speed_mps", "finite"});
  ExpectBadInput(run.Go(Small(kStart, "obstacles:\n  items:\n    - {shape: box, x: .inf, y: 8}\n")),
                 {"obstacles.items[0].x", "finite"});
  ExpectBadInput(run.Go(Small(kStart, "obstacles:\n  items:\n    - {shape: box, x: 60, y: 8, size_m: [0.5, .nan, 1]}\n")),
                 {"obstacles.items[0].size_m[1]", "finite"});
  EXPECT_FALSE(std::filesystem::exists(run.dir / "run")) << "nothing written for bad input";
}

// ---- 6. Every value checked before any work, under the key the user wrote. ----

TEST(RunHardening, WalkerAndBeltValuesAreNamedByTheUsersKeyBeforeAnyWork) {
  RunDir run;
  // perception_sigma_deg 61 used to fail after the world build as user.funnelled_sigma_deg = 91.5.
  ExpectBadInput(run.Go(Small(kStart, "walker: {perception_sigma_deg: 61}\n")),
                 {"s.yaml", "walker.perception_sigma_deg = 61", "[0, 60]"});
  ExpectBadInput(run.Go(Small(kStart, "walker: {speed_mps: 0}\n")), {"walker.speed_mps = 0", "(0, 3]"});
  ExpectBadInput(run.Go(Small(kStart, "walker: {latency_s: 0.01}\n")), {"walker.latency_s = 0.01"});
  ExpectBadInput(run.Go(Small(kStart, "belt: {deadband_deg: 95}\n")), {"belt.deadband_deg = 95"});
  ExpectBadInput(run.Go(Small(kStart, "belt: {smoothing_s: fast}\n")), {"belt.smoothing_s", "expected a number"});
  ExpectBadInput(run.Go(Small(kStart, "obstacles: {random: {count: 2.5}}\n")),
                 {"obstacles.random.count = 2.5", "whole number"});
  ExpectBadInput(run.Go(Small(kStart, "belt: {policy: strongest}\n")), {"belt.policy = strongest", "nearest | funnelled"});
  ExpectBadInput(run.Go(Small(kStart, "world_seed: 3\n")), {"world_seed", "unknown key"});
  EXPECT_FALSE(std::filesystem::exists(run.dir / "run")) << "nothing written for bad input";
  EXPECT_FALSE(std::filesystem::exists(run.dir / "cache")) << "no world was built";
}

TEST(RunHardening, AMeshObstacleThatIsNotAMeshIsNamedAtLoad) {
  RunDir run;
  const auto not_a_mesh = Write(run.dir, "chair.yaml", "this: is YAML, not a mesh\n");
  ExpectBadInput(run.Go(Small(kStart, "obstacles:\n  items:\n    - {shape: mesh, mesh: " + not_a_mesh.string() +
                                          ", x: 60, y: 8}\n")),
                 {"obstacles.items[0].mesh", "chair.yaml", "not a mesh"});
  EXPECT_FALSE(std::filesystem::exists(run.dir / "cache")) << "no world was built";
}

// ---- 7. A start the walker cannot begin from is bad input, found before the run. ----

TEST(RunHardening, AStartOutsideTheBuildingIsBadInput) {
  RunDir run;
  const auto t0 = std::chrono::steady_clock::now();
  ExpectBadInput(run.Go(Small("start: {x: -15, y: -15, heading_deg: 0}\n")), {"start", "not inside the building"});
  // With random obstacles the message still names the start, not obstacles.random.
  const auto r = run.Go(Small("start: {x: -15, y: -15, heading_deg: 0}\n", "obstacles:\n  random: {count: 2, seed: 3}\n"));
  ExpectBadInput(r, {"start", "not inside the building"});
  EXPECT_EQ(r.err.find("obstacles.random"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(run.dir / "run" / "trajectory.csv")) << "no simulation ran";
  // Both refused while preparing: far less than the 90 s of simulation the start used to cost.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 60.0);
}

TEST(RunHardening, AnObstacleOnTheStartIsBadInput) {
  RunDir run;
  ExpectBadInput(run.Go(Small(kStart, "obstacles:\n  items:\n    - {shape: cylinder, x: 64.3, y: 8.9, radius_m: 0.3}\n")),
                 {"obstacles.items[0]", "covers the start"});
  // Beside the start (0.4 m of gap) is fine: the run goes ahead.
  const auto r = run.Go(Small(kStart, "time_limit_s: 1\nobstacles:\n  items:\n"
                                      "    - {shape: cylinder, x: 64.2, y: 9.95, radius_m: 0.3}\n"));
  EXPECT_EQ(r.exit_code, 1) << r.err;  // the 1 s time limit: incomplete, not bad input
}

// ---- 8. Duplicate keys and absurd nesting are named. ----

TEST(RunHardening, DuplicateKeysAreNamedWithBothLines) {
  RunDir run;
  ExpectBadInput(run.Go(Small(kStart, "seed: 3\nseed: 4\n")), {"seed", "given twice", "lines 6 and 7"});
  ExpectBadInput(run.Go(Small(kStart, "walker: {latency_s: 0.3, latency_s: 0.5}\n")),
                 {"walker.latency_s", "given twice"});
}

TEST(RunHardening, DeepNestingIsNamedNotABadFile) {
  RunDir run;
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  ExpectBadInput(run.Go(Small(kStart, "description: " + deep + "\n")), {"line 6", "nested deeper than"});
  // Brackets inside a quoted string or a comment are text, not nesting.
  const std::string quoted = "description: \"" + std::string(100, '[') + "\"  # " + std::string(100, '{') + "\n";
  const Scenario s = LoadScenario(Write(run.dir, "q.yaml", Small(kStart, quoted)));
  EXPECT_EQ(s.goal, "603");
}

// ---- 4, 5, 9. One run per folder; a rerun replaces its own kinds of files; SIGTERM like SIGINT. ----

pid_t StartRun(const std::filesystem::path& yaml, const std::filesystem::path& out, const std::filesystem::path& cache) {
  const pid_t pid = fork();
  if (pid == 0) {
    setenv("OMP_THREAD_LIMIT", "1", 1);
    execl(WAYFINDER_BINARY, WAYFINDER_BINARY, "run", yaml.c_str(), "--out", out.c_str(), "--no-voice", "--no-report",
          "--quiet", "--cache", cache.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

void WaitForLoop(const std::filesystem::path& out) {
  const auto csv = out / "trajectory.csv";
  for (int i = 0; i < 6000; ++i) {
    if (std::filesystem::exists(csv) && std::filesystem::file_size(csv) > 2000) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  FAIL() << "the run never started its loop";
}

nlohmann::json Metrics(const std::filesystem::path& run) {
  return nlohmann::json::parse(wftest::ReadFile(run / "metrics.json"));
}

TEST(RunHardening, ASecondRunIntoTheSameFolderFailsAndSigtermEndsTheFirstLikeSigint) {
  RunDir run;
  const auto yaml = Write(run.dir, "long.yaml", Small(kStart, "time_limit_s: 600\n"));
  const pid_t first = StartRun(yaml, run.dir / "run", run.dir / "cache");
  WaitForLoop(run.dir / "run");
  const auto second = run.Go(Small(kStart, "time_limit_s: 5\n"));
  ExpectBadInput(second, {"another wayfinder run", "pid " + std::to_string(first)});

  kill(first, SIGTERM);
  int status = 0;
  waitpid(first, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  const nlohmann::json m = Metrics(run.dir / "run");
  EXPECT_FALSE(m["completed"].get<bool>());
  EXPECT_EQ(m["outcome"], "interrupted");
  EXPECT_GT(m["frames"].get<int>(), 10);
  EXPECT_NE(wftest::ReadFile(run.dir / "run" / "events.log").find("stopped by SIGTERM"), std::string::npos);
  // Only the first run's rows: every trajectory row has the header's 15 fields.
  std::ifstream csv(run.dir / "run" / "trajectory.csv");
  for (std::string line; std::getline(csv, line);) ASSERT_EQ(std::count(line.begin(), line.end(), ','), 14) << line;
  // The lock went with the process: the folder takes a new run at once.
  EXPECT_EQ(run.Go(Small(kStart, "time_limit_s: 1\n")).exit_code, 1);
}

TEST(RunHardening, ARerunReplacesTheEarlierRunsFilesAndBadInputLeavesThemAlone) {
  RunDir run;
  ASSERT_EQ(run.Go(Small(kStart, "time_limit_s: 2\nsave_frames: png\n")).exit_code, 1);
  const auto out = run.dir / "run";
  ASSERT_TRUE(std::filesystem::exists(out / "frames"));
  std::ofstream(out / "notes.txt") << "the user's own file\n";
  const std::string first_metrics = wftest::ReadFile(out / "metrics.json");

  // Bad input: refused before anything in the folder changes.
  ExpectBadInput(run.Go(Small(kStart, "time_limit_s: 2\nwalker: {miss_probability: 2}\n")), {"walker.miss_probability"});
  EXPECT_EQ(wftest::ReadFile(out / "metrics.json"), first_metrics);
  EXPECT_TRUE(std::filesystem::exists(out / "frames"));

  // A good rerun without frames: the old frames go, the user's file stays, one run's events.
  ASSERT_EQ(run.Go(Small(kStart, "time_limit_s: 1\n")).exit_code, 1);
  EXPECT_FALSE(std::filesystem::exists(out / "frames"));
  EXPECT_TRUE(std::filesystem::exists(out / "notes.txt"));
  EXPECT_NEAR(Metrics(out)["sim_time_s"].get<double>(), 1.0, 0.1);
  const std::string events = wftest::ReadFile(out / "events.log");
  size_t ends = 0;
  for (size_t at = events.find(" end "); at != std::string::npos; at = events.find(" end ", at + 1)) ++ends;
  EXPECT_EQ(ends, 1u) << events;
}

// ---- One declaration per tunable. ----

TEST(Tunables, EveryDefaultLiesInItsOwnRangeAndLoadsBack) {
  const Scenario defaults;
  std::string yaml = Small();
  std::map<std::string, std::string> sections;
  for (const Tunable& t : Tunables()) {
    if (t.DefaultText() == "none") continue;
    if (t.type == TunableType::kReal || t.type == TunableType::kInteger) {
      const double v = std::stod(t.DefaultText());
      EXPECT_TRUE((t.min_open ? v > t.min : v >= t.min) && v <= t.max) << t.key << " default " << v << " "
                                                                        << t.RangeText();
    }
    if (t.type == TunableType::kChoice) {
      EXPECT_NE(std::find(t.choices.begin(), t.choices.end(), t.DefaultText()), t.choices.end()) << t.key;
    }
    EXPECT_FALSE(t.doc.empty()) << t.key;
  }
  // A file that sets every tunable of the walker and the belt to its default loads to the defaults.
  std::string walker = "walker: {", belt = "belt: {";
  for (const Tunable& t : Tunables()) {
    if (t.Section() == "walker") walker += t.Leaf() + ": " + t.DefaultText() + ", ";
    if (t.Section() == "belt") belt += t.Leaf() + ": " + t.DefaultText() + ", ";
  }
  walker.resize(walker.size() - 2);
  belt.resize(belt.size() - 2);
  const Scenario s = LoadScenario(Write(wftest::FreshTempDir("tunables"), "d.yaml", Small(kStart, walker + "}\n" + belt + "}\n")));
  for (const Tunable& t : Tunables()) {
    if (t.Section() == "walker" || t.Section() == "belt") {
      EXPECT_EQ(t.ValueText(s), t.ValueText(defaults)) << t.key;
    }
  }
}

TEST(Tunables, ParamsListsEveryKeyWithItsRangeAndDefault) {
  const auto r = wftest::RunWayfinder({"params"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const Tunable& t : Tunables()) EXPECT_NE(r.out.find(t.key + " "), std::string::npos) << t.key;
  EXPECT_NE(r.out.find("walker.perception_sigma_deg"), std::string::npos);
  const auto j = wftest::RunWayfinder({"params", "--json"});
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const nlohmann::json list = nlohmann::json::parse(j.out);
  ASSERT_EQ(list.size(), Tunables().size());
  bool seen = false;
  for (const nlohmann::json& e : list) {
    if (e["key"] != "walker.speed_mps") continue;
    seen = true;
    EXPECT_EQ(e["default"], "1.2");
    EXPECT_EQ(e["unit"], "m/s");
    EXPECT_EQ(e["range"], "(0, 3]");
  }
  EXPECT_TRUE(seen);
}

}  // namespace
}  // namespace scenarios
