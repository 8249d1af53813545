// `wayfinder run SCENARIO.yaml... [--out DIR] [--jobs N]`: runs scenarios headless in closed loop.
// One scenario: its run folder is --out (default runs/<name>); exit 0 when its pass criteria hold,
// 1 when not, 2 on bad input, 77 when it needs ../shared/data and that is absent (ctest's skip code).
// Several: one child process per scenario, N at a time, each into --out/<name> (default runs/), then a
// summary table and --out/summary.json; the exit status is the worst of the children's.
#include <CLI/CLI.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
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
    app.add_option("scenarios", files_, "scenario YAML files (scenarios/*.yaml)")->required();
    app.add_option("--out", out_, "run folder (one scenario; default runs/<name>) or parent folder (several; default runs)");
    app.add_option("--jobs,-j", jobs_, "scenarios run in parallel processes")->capture_default_str();
    app.add_option("--cache", cache_, "world cache folder (default $WAYFINDER_CACHE_DIR, $XDG_CACHE_HOME/wayfinder/worlds)");
    app.add_flag("--no-voice", no_voice_, "do not synthesise voice WAVs (messages are still logged)");
    app.add_flag("--no-report", no_report_, "skip trajectory.png and report.html");
    app.add_flag("--quiet,-q", quiet_, "no progress lines");
    app.footer("Example: wayfinder run scenarios/default.yaml\n         wayfinder run scenarios/*.yaml --jobs 2 --out runs");
  }

  int Run() override {
    if (jobs_ < 1) throw wf::InputError("--jobs = " + std::to_string(jobs_) + ": must be >= 1");
    InstallStopHandlers();
    if (files_.size() == 1) return RunOne(files_.front(), out_.empty() ? "runs/" + std::filesystem::path(files_.front()).stem().string() : out_);
    return RunMany();
  }

 private:
  int RunOne(const std::string& file, const std::filesystem::path& out) {
    const scenarios::Scenario sc = scenarios::LoadScenario(file);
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

  int RunMany() {
    const std::filesystem::path parent = out_.empty() ? "runs" : out_;
    const wf::FolderLock lock(parent);  // one batch per folder (each child locks its own run folder)
    // Validate every file first: bad input stops before anything runs.
    std::vector<scenarios::Scenario> all;
    std::map<std::string, int> names;
    for (const std::string& f : files_) {
      all.push_back(scenarios::LoadScenario(f));
      if (names[all.back().name]++) throw wf::InputError(f + ": two scenarios named " + all.back().name);
    }
    std::vector<int> codes(all.size(), -1);
    std::map<pid_t, size_t> running;
    size_t next = 0, done = 0;
    bool forwarded = false;
    auto progress = [&]() {
      if (quiet_) return;
      const int width = 30;
      const int filled = static_cast<int>(width * done / all.size());
      std::fprintf(stderr, "\r[%s%s] %zu/%zu done, %zu running", std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), done, all.size(), running.size());
      std::fflush(stderr);
    };
    progress();
    while (done < all.size()) {
      while (running.size() < static_cast<size_t>(jobs_) && next < all.size() && !g_interrupt.load()) {
        const size_t i = next++;
        const std::string out = (parent / all[i].name).string();
        const pid_t pid = fork();
        if (pid == 0) {
          std::vector<std::string> args = {"/proc/self/exe", "run", files_[i], "--out", out, "--quiet"};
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
    // Summary table and summary.json, in the order the files were given (independent of --jobs).
    nlohmann::ordered_json summary = nlohmann::ordered_json::array();
    std::printf("%-28s %-6s %-18s %8s %7s %6s %5s %7s %7s\n", "scenario", "result", "outcome", "time_s", "path_m", "SPL",
                "obst", "scrapes", "RTF");
    int worst = 0;
    for (size_t i = 0; i < all.size(); ++i) {
      const std::filesystem::path mp = parent / all[i].name / "metrics.json";
      nlohmann::ordered_json row;
      row["scenario"] = all[i].name;
      row["file"] = files_[i];
      row["exit_code"] = codes[i];
      const char* result = codes[i] == 0 ? "PASS" : codes[i] == 1 ? "FAIL" : codes[i] == kSkip ? "SKIP" : "ERROR";
      row["result"] = result;
      std::string outcome = "-";
      double t = -1, path = 0, spl = 0, rtf = 0;
      int obstacle = 0, scrapes = 0;
      if (codes[i] != kSkip && std::filesystem::exists(mp)) {
        std::ifstream in(mp);
        const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
        if (!j.is_discarded()) {
          row["metrics"] = j;
          outcome = j.value("outcome", "-");
          t = j["time_to_goal_s"].is_number() ? j["time_to_goal_s"].get<double>() : -1;
          path = j.value("path_length_m", 0.0);
          spl = j.value("spl", 0.0);
          obstacle = j.value("obstacle_collisions", 0);
          scrapes = j.value("scrapes", 0);
          rtf = j.value("real_time_factor", 0.0);
        }
      } else if (codes[i] != kSkip) {
        row["log"] = (parent / (all[i].name + ".log")).string();
      }
      summary.push_back(row);
      std::printf("%-28s %-6s %-18s %8s %7.1f %6.2f %5d %7d %6.1fx\n", all[i].name.c_str(), result, outcome.c_str(),
                  t < 0 ? "-" : std::to_string(t).substr(0, 6).c_str(), path, spl, obstacle, scrapes, rtf);
      if (codes[i] != kSkip) worst = std::max(worst, codes[i] == 0 ? 0 : codes[i] == 1 ? 1 : 2);
    }
    wf::WriteFileAtomically(parent / "summary.json", summary.dump(2) + "\n");
    std::printf("summary: %s\n", (parent / "summary.json").c_str());
    return worst;
  }

  std::vector<std::string> files_;
  std::string out_, cache_;
  int jobs_ = 1;
  bool no_voice_ = false, no_report_ = false, quiet_ = false;
};

}  // namespace

WAYFINDER_COMMAND("run", "run scenarios headless in closed loop: metrics, trajectory, report", RunCommand);

}  // namespace wfcli
