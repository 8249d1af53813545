// `wayfinder run SCENARIO.yaml... [--out DIR] [--jobs N]`: runs scenarios headless in closed loop.
// One scenario: its run folder is --out (default runs/<name>); exit 0 when its pass criteria hold,
// 1 when not, 2 on bad input, 77 when it needs ../shared/data and that is absent (ctest's skip code).
// Several, or a suite file (scenario.h, LoadScenarios): one child process per scenario, N at a time,
// each into --out/<name> (default runs/), then a summary table with totals, --out/summary.json (runs,
// totals, failures with their reasons) and --out/junit.xml; the exit status is the worst of the
// children's. `wayfinder suite run` is the same batch over one suite file.
#include <CLI/CLI.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/folder_lock.h"
#include "scenarios/cli/command.h"
#include "scenarios/runner.h"
#include "scenarios/scenario.h"
#include "scenarios/suite.h"

namespace wfcli {
namespace {

// SIGINT, SIGTERM and SIGHUP end a run alike: the loop stops at its next frame and writes metrics.json
// marked incomplete. A second signal, or a run that has not stopped kGraceS seconds after the first
// (stuck in a step that never returns), ends the process at once with 128 + the signal.
std::atomic<bool> g_interrupt{false};
std::atomic<int> g_signal{0};
constexpr unsigned kGraceS = 10;
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free);

void WriteStderr(const char* text) {
  [[maybe_unused]] const ssize_t n = write(2, text, std::strlen(text));
}

// Written before any signal can arrive (a handler may not format text).
char g_grace_message[128];

extern "C" void OnGraceExpired(int) {
  WriteStderr(g_grace_message);
  _exit(128 + g_signal.load());
}

extern "C" void OnStopSignal(int sig) {
  if (g_interrupt.exchange(true)) {
    WriteStderr("\nwayfinder: second signal; exiting now\n");
    _exit(128 + sig);
  }
  g_signal.store(sig);
  alarm(kGraceS);
}

void InstallStopHandlers() {
  std::snprintf(g_grace_message, sizeof(g_grace_message),
                "\nwayfinder: the run did not stop within %u s of the signal; exiting without metrics.json\n", kGraceS);
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a parent blocked in waitpid wakes up to forward the signal
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
  struct sigaction alarm_sa {};
  alarm_sa.sa_handler = OnGraceExpired;
  sigemptyset(&alarm_sa.sa_mask);
  sigaction(SIGALRM, &alarm_sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

constexpr int kSkip = 77;

class RunCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    app.add_option("scenarios", files_, "scenario YAML files (scenarios/*.yaml) or suite files")->required();
    app.add_option("--episode", episode_, "of a suite file: run this episode (by its id) alone");
    ConfigureBatch(app);
    app.footer("Example: wayfinder run scenarios/default.yaml\n         wayfinder run scenarios/*.yaml --jobs 2 --out runs");
  }

  int Run() override {
    Prepare();
    if (!episode_.empty()) {
      if (files_.size() != 1) throw wf::InputError("--episode " + episode_ + ": give one suite file");
      for (const scenarios::Scenario& sc : scenarios::LoadScenarios(files_.front())) {
        if (sc.name == episode_) return RunOne(sc, out_.empty() ? "runs/" + sc.name : out_);
      }
      throw wf::InputError(files_.front() + ": --episode " + episode_ + ": no episode with this id");
    }
    std::vector<Entry> entries = Expand();
    if (entries.size() == 1 && !entries.front().scenario.episode) {
      return RunOne(entries.front().scenario, out_.empty() ? "runs/" + entries.front().scenario.name : out_);
    }
    return RunMany(entries);
  }

 protected:
  // One scenario to run and its file (for an episode of a suite, the child is told which).
  struct Entry {
    std::string file;
    scenarios::Scenario scenario;
  };

  void Prepare() const {
    if (jobs_ < 1) throw wf::InputError("--jobs = " + std::to_string(jobs_) + ": must be >= 1");
    InstallStopHandlers();
  }

  // Every file's scenarios, checked before anything runs: bad input stops the batch at once.
  std::vector<Entry> Expand() const {
    std::vector<Entry> entries;
    std::map<std::string, std::string> names;
    for (const std::string& f : files_) {
      std::vector<scenarios::Scenario> all = scenarios::LoadScenarios(f);
      for (scenarios::Scenario& sc : all) {
        if (const auto [it, fresh] = names.emplace(sc.name, f); !fresh) {
          throw wf::InputError(f + ": two scenarios named " + sc.name + " (the other in " + it->second + ")");
        }
        entries.push_back({f, std::move(sc)});
      }
    }
    return entries;
  }

  void ConfigureBatch(CLI::App& app,
                      const std::string& out_help =
                          "run folder (one scenario; default runs/<name>) or parent folder (several; default runs)") {
    app.add_option("--out", out_, out_help);
    app.add_option("--jobs,-j", jobs_, "scenarios run in parallel processes")->capture_default_str();
    app.add_option("--cache", cache_, "world cache folder (default $WAYFINDER_CACHE_DIR, $XDG_CACHE_HOME/wayfinder/worlds)");
    app.add_flag("--no-voice", no_voice_, "do not synthesise voice WAVs (messages are still logged)");
    app.add_flag("--no-report", no_report_, "skip trajectory.png and report.html");
    app.add_flag("--quiet,-q", quiet_, "no progress lines");
  }

  int RunOne(const scenarios::Scenario& sc, const std::filesystem::path& out) {
    if (sc.needs_shared_data && !(std::filesystem::exists(sc.plan_image) && std::filesystem::exists(sc.annotations))) {
      std::printf("%s: skipped: %s is absent (../shared/data)\n", sc.name.c_str(), sc.plan_image.string().c_str());
      return kSkip;
    }
    scenarios::RunOptions ro;
    ro.out_dir = out;
    ro.cache_dir = cache_;
    ro.interrupt = &g_interrupt;
    ro.interrupt_signal = &g_signal;
    ro.voice = !no_voice_;
    ro.report = !no_report_;
    if (!quiet_) ro.progress = [&](const std::string& s) { std::fprintf(stderr, "\r%s: %-50s", sc.name.c_str(), s.c_str()); };
    const scenarios::Metrics m = scenarios::RunScenario(sc, ro);
    alarm(0);  // stopped in time: metrics.json is written
    if (!quiet_) std::fprintf(stderr, "\r%-80s\r", "");
    std::printf("%s", scenarios::FormatSummary(m, out).c_str());
    if (!m.completed && m.outcome == "interrupted") return 128 + g_signal.load();
    if (m.outcome == "sim_stalled") {
      std::fprintf(stderr, "wayfinder: %s: the simulation broke down (see %s); metrics.json is marked incomplete\n",
                   sc.name.c_str(), (out / "events.log").c_str());
      return 3;
    }
    return m.passed ? 0 : 1;
  }

  int RunMany(const std::vector<Entry>& all) {
    const std::filesystem::path parent = out_.empty() ? "runs" : out_;
    const wf::FolderLock lock(parent);  // one batch per folder (each child locks its own run folder)
    const auto started = std::chrono::steady_clock::now();
    std::vector<int> codes(all.size(), -1);
    std::map<pid_t, size_t> running;
    size_t next = 0, done = 0;
    bool forwarded = false;
    auto progress = [&]() {
      if (quiet_) return;
      const int width = 30;
      const int filled = static_cast<int>(width * done / all.size());
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      char eta[48] = "";
      if (done > 0 && done < all.size()) {
        std::snprintf(eta, sizeof(eta), ", about %.0f s left", elapsed / done * (all.size() - done));
      }
      std::fprintf(stderr, "\r[%s%s] %zu/%zu done, %zu running%s   ", std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), done, all.size(), running.size(), eta);
      std::fflush(stderr);
    };
    progress();
    while (done < all.size()) {
      while (running.size() < static_cast<size_t>(jobs_) && next < all.size() && !g_interrupt.load()) {
        const size_t i = next++;
        const std::string out = (parent / all[i].scenario.name).string();
        const pid_t pid = fork();
        if (pid == 0) {
          std::vector<std::string> args = {"/proc/self/exe", "run", all[i].file, "--out", out, "--quiet"};
          if (all[i].scenario.episode) { args.push_back("--episode"); args.push_back(all[i].scenario.name); }
          if (!cache_.empty()) { args.push_back("--cache"); args.push_back(cache_); }
          if (no_voice_) args.push_back("--no-voice");
          if (no_report_) args.push_back("--no-report");
          const std::string log = out + ".log";
          std::FILE* f = std::fopen(log.c_str(), "w");
          if (f) { dup2(fileno(f), 1); dup2(fileno(f), 2); }
          std::vector<char*> argv;
          for (std::string& a : args) argv.push_back(a.data());
          argv.push_back(nullptr);
          execv("/proc/self/exe", argv.data());
          _exit(3);
        }
        running[pid] = i;
        progress();  // the true number running, not the one left after the last wait
      }
      if (running.empty()) break;  // interrupted before the rest started
      if (g_interrupt.load() && !forwarded) {
        // The children stop as this process was asked to (a terminal's SIGINT reaches them anyway;
        // a SIGTERM to this process alone would not).
        for (const auto& [child, index] : running) kill(child, g_signal.load() > 0 ? g_signal.load() : SIGTERM);
        forwarded = true;
        alarm(0);  // the children have their own grace period; this one waits for them
      }
      int status = 0;
      const pid_t pid = waitpid(-1, &status, 0);
      if (pid < 0) {
        if (errno == EINTR) continue;
        break;
      }
      auto it = running.find(pid);
      if (it == running.end()) continue;
      codes[it->second] = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      running.erase(it);
      ++done;
      progress();
    }
    if (!quiet_) std::fprintf(stderr, "\n");
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    // Summary table, summary.json and junit.xml, in the order given (independent of --jobs).
    nlohmann::ordered_json rows = nlohmann::ordered_json::array(), failures = nlohmann::ordered_json::array();
    std::vector<scenarios::SuiteRun> runs;
    std::printf("%-28s %-6s %-18s %8s %7s %6s %5s %7s %7s\n", "scenario", "result", "outcome", "time_s", "path_m", "SPL",
                "obst", "scrapes", "RTF");
    int worst = 0;
    for (size_t i = 0; i < all.size(); ++i) {
      const std::string& name = all[i].scenario.name;
      const std::filesystem::path mp = parent / name / "metrics.json";
      nlohmann::ordered_json row;
      row["scenario"] = name;
      row["file"] = all[i].file;
      row["exit_code"] = codes[i];
      const char* result = codes[i] == 0 ? "PASS" : codes[i] == 1 ? "FAIL" : codes[i] == kSkip ? "SKIP"
                           : codes[i] < 0 ? "NOT RUN" : "ERROR";
      row["result"] = result;
      const nlohmann::json j = codes[i] != kSkip && std::filesystem::exists(mp)
                                   ? nlohmann::json::parse(wf::ReadWholeFile(mp), nullptr, false)
                                   : nlohmann::json();
      const scenarios::SuiteRun run = scenarios::SuiteRunFromMetrics(name, codes[i], j);
      if (run.has_metrics) {
        row["metrics"] = j;
      } else if (codes[i] != kSkip) {
        row["log"] = (parent / (name + ".log")).string();
      }
      if (codes[i] != 0 && codes[i] != kSkip) {
        nlohmann::ordered_json why = run.failed_criteria;
        if (why.empty()) why.push_back(codes[i] < 0 ? std::string("not run (the batch was stopped)")
                                                    : "exit status " + std::to_string(codes[i]) + ", see " +
                                                          (parent / (name + ".log")).string());
        failures.push_back({{"scenario", name}, {"result", result}, {"reasons", why}});
      }
      rows.push_back(row);
      runs.push_back(run);
      std::printf("%-28s %-6s %-18s %8s %7.1f %6.2f %5d %7d %6.1fx\n", name.c_str(), result,
                  run.has_metrics ? run.outcome.c_str() : "-",
                  run.time_to_goal_s < 0 ? "-" : std::to_string(run.time_to_goal_s).substr(0, 6).c_str(),
                  run.path_length_m, run.spl,
                  run.obstacle_collisions, run.scrapes, run.real_time_factor);
      if (codes[i] != kSkip) worst = std::max(worst, codes[i] == 0 ? 0 : codes[i] == 1 ? 1 : 2);
    }
    const scenarios::SuiteTotals tot = scenarios::Aggregate(runs, wall_s, jobs_);
    std::printf("totals: %d runs: %d passed, %d failed, %d errors, %d skipped\n", tot.episodes, tot.passed, tot.failed,
                tot.errors, tot.skipped);
    std::printf("  success %.1f %% (95 %% interval %.1f-%.1f %%), SPL %.3f, obstacle collisions %.3f per run, "
                "scrapes %.2f per 100 m, %.1f messages per minute\n",
                100 * tot.success_rate, 100 * tot.success_rate_ci95.min, 100 * tot.success_rate_ci95.max, tot.spl_mean, tot.obstacle_collisions_per_episode,
                tot.scrapes_per_100m, tot.messages_per_minute);
    std::printf("  %.0f m walked in %.0f s simulated; wall %.1f s on %d jobs (%.1f runs per core-hour), real-time "
                "factor %.2fx\n",
                tot.path_length_m, tot.sim_time_s, tot.wall_time_s, tot.jobs, tot.episodes_per_core_hour,
                tot.real_time_factor);
    for (const auto& f : failures) {
      std::printf("  %s %s: %s\n", f["result"].get<std::string>().c_str(), f["scenario"].get<std::string>().c_str(),
                  f["reasons"][0].get<std::string>().c_str());
    }
    nlohmann::ordered_json totals = {
        {"runs", tot.episodes}, {"passed", tot.passed}, {"failed", tot.failed}, {"errors", tot.errors},
        {"skipped", tot.skipped}, {"success_rate", tot.success_rate},
        {"success_rate_ci95", {tot.success_rate_ci95.min, tot.success_rate_ci95.max}}, {"spl_mean", tot.spl_mean},
        {"obstacle_collisions_per_episode", tot.obstacle_collisions_per_episode},
        {"scrapes_per_100m", tot.scrapes_per_100m}, {"messages_per_minute", tot.messages_per_minute},
        {"path_length_m", tot.path_length_m}, {"sim_time_s", tot.sim_time_s}, {"wall_time_s", tot.wall_time_s},
        {"jobs", tot.jobs}, {"episodes_per_core_hour", tot.episodes_per_core_hour},
        {"real_time_factor", tot.real_time_factor}};
    const nlohmann::ordered_json summary = {{"runs", rows}, {"totals", totals}, {"failures", failures}};
    wf::WriteFileAtomically(parent / "summary.json", summary.dump(2) + "\n");
    const std::string suite_name = files_.size() == 1 ? std::filesystem::path(files_.front()).stem().string() : "wayfinder";
    wf::WriteFileAtomically(parent / "junit.xml", scenarios::JunitXml(suite_name, runs, wall_s));
    std::printf("summary: %s, %s\n", (parent / "summary.json").c_str(), (parent / "junit.xml").c_str());
    return worst;
  }

  std::vector<std::string> files_;
  std::string out_, cache_, episode_;
  int jobs_ = 1;
  bool no_voice_ = false, no_report_ = false, quiet_ = false;
};

}  // namespace

// `wayfinder suite run SUITE.yaml`: the batch of `run` over one suite file's episodes.
class SuiteRunCommand : public RunCommand {
 public:
  void Configure(CLI::App& app) override {
    app.add_option("suite", suite_, "suite file (wayfinder suite generate)")->required();
    ConfigureBatch(app, "parent folder: a run folder per episode, summary.json, junit.xml (default runs)");
    app.footer("Example: wayfinder suite run suite.yaml --jobs 2 --out runs/suite\n"
               "Writes a run folder per episode, summary.json (runs, totals, failures) and junit.xml.");
  }
  int Run() override {
    Prepare();
    files_ = {suite_};
    return RunMany(Expand());
  }

 private:
  std::string suite_;
};

// `wayfinder suite generate`: a suite file from stated sampling ranges (scenarios/suite.h).
class SuiteGenerateCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    app.add_option("--seed", o_.seed, "seed of the floors, labels, obstacles and walkers")->capture_default_str();
    app.add_option("--floors", o_.floors, "generated floors (layouts double, L, T, loop; wall styles solid, double)")
        ->capture_default_str();
    app.add_option("--episodes-per-floor", o_.episodes_per_floor, "episodes on each floor")->capture_default_str();
    app.add_option("--rooms-min", o_.rooms_min, "fewest rooms on a floor (even counts)")->capture_default_str();
    app.add_option("--rooms-max", o_.rooms_max, "most rooms on a floor")->capture_default_str();
    app.add_option("--speed", speed_, "walker speed range MIN,MAX (m/s)")->capture_default_str();
    app.add_option("--perception-sigma", sigma_, "walker perception error range MIN,MAX (deg)")->capture_default_str();
    app.add_option("--latency", latency_, "walker reaction time range MIN,MAX (s)")->capture_default_str();
    app.add_option("--max-obstacles", o_.max_obstacles, "0..N cylinders per episode, in the way and beside it")
        ->capture_default_str();
    app.add_option("--exit-starts", o_.exit_start_fraction, "share of episodes starting at the EXIT (floors with one)")
        ->capture_default_str();
    app.add_option("--time-limit", o_.time_limit_s, "time limit of each episode (s)")->capture_default_str();
    app.add_option("--out", out_, "suite file to write")->required();
    app.footer("Example: wayfinder suite generate --seed 1 --floors 8 --episodes-per-floor 4 --out suite.yaml");
  }
  int Run() override {
    o_.speed_mps = ParseRange("--speed", speed_);
    o_.perception_sigma_deg = ParseRange("--perception-sigma", sigma_);
    o_.latency_s = ParseRange("--latency", latency_);
    std::string line = "wayfinder suite generate --seed " + std::to_string(o_.seed) + " --floors " +
                       std::to_string(o_.floors) + " --episodes-per-floor " + std::to_string(o_.episodes_per_floor) +
                       " --rooms-min " + std::to_string(o_.rooms_min) + " --rooms-max " + std::to_string(o_.rooms_max) +
                       " --speed " + speed_ + " --perception-sigma " + sigma_ + " --latency " + latency_ +
                       " --max-obstacles " + std::to_string(o_.max_obstacles);
    const std::string text = scenarios::GenerateSuite(o_, line);
    const auto parent = std::filesystem::path(out_).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    wf::WriteFileAtomically(out_, text);
    const size_t n = scenarios::ParseScenarios(text, out_).size();  // what was written loads strictly
    std::printf("%s: %zu episodes on %d floors\n", out_.c_str(), n, o_.floors);
    return 0;
  }

 private:
  static scenarios::Range ParseRange(const std::string& flag, const std::string& text) {
    double a = 0, b = 0;
    char extra = 0;
    if (std::sscanf(text.c_str(), "%lf,%lf%c", &a, &b, &extra) != 2) {
      throw wf::InputError(flag + " = " + text + ": expected MIN,MAX (two numbers and a comma)");
    }
    return {a, b};
  }
  scenarios::SuiteGenerateOptions o_;
  std::string speed_ = "1.0,1.4", sigma_ = "5,15", latency_ = "0.25,0.6", out_;
};

WAYFINDER_COMMAND("run", "run scenarios headless in closed loop: metrics, trajectory, report", RunCommand);
WAYFINDER_COMMAND_GROUP("suite", "episode suites: generate many scenarios from stated ranges, run them with totals");
WAYFINDER_COMMAND("suite generate", "write a suite file of episodes sampled from stated ranges", SuiteGenerateCommand);
WAYFINDER_COMMAND("suite run", "run a suite's episodes: summary.json with totals, junit.xml", SuiteRunCommand);

}  // namespace wfcli
