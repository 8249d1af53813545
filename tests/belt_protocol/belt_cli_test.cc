// `wayfinder belt-server` and `wayfinder belt-send` as a user runs them: refusals with exit 2, a
// dry-run server driven by belt-send over loopback, stopped by SIGTERM with its motors off, and every
// catchable terminating signal (SIGHUP from a dropped SSH session, SIGQUIT, SIGUSR1, ...) stopping it
// the same way while a client holds a cue; SIGPIPE is ignored.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "belt_model/network_belt.h"
#include "tests/support/test_support.h"

extern char** environ;

namespace {

using namespace std::chrono_literals;

std::filesystem::path WriteSecret(const std::filesystem::path& dir, const std::string& name,
                                  const std::string& secret, mode_t mode) {
  const auto p = dir / name;
  std::ofstream(p) << secret << "\n";
  ::chmod(p.c_str(), mode);
  return p;
}

// A `wayfinder belt-server` child with stdout/stderr in files; SIGKILLed if a test leaves it running.
class ServerProcess {
 public:
  ServerProcess(const std::filesystem::path& dir, std::vector<std::string> args)
      : out_(dir / "server_out.txt"), err_(dir / "server_err.txt") {
    args.insert(args.begin(), {WAYFINDER_BINARY, "belt-server"});
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int rc = posix_spawn(&pid_, WAYFINDER_BINARY, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) pid_ = -1;
  }
  ~ServerProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  // The port from "listening on 127.0.0.1:PORT", waiting up to 10 s; 0 if it never came.
  int WaitForPort() {
    const std::regex listening("listening on 127\\.0\\.0\\.1:([0-9]+)");
    const auto give_up = std::chrono::steady_clock::now() + 10s;
    while (std::chrono::steady_clock::now() < give_up) {
      std::smatch m;
      const std::string err = wftest::ReadFile(err_);
      if (std::regex_search(err, m, listening)) return std::stoi(m[1]);
      std::this_thread::sleep_for(10ms);
    }
    return 0;
  }
  // Sends `sig` and returns the exit status (-1 if it did not exit within 10 s).
  int SignalAndWait(int sig) {
    Signal(sig);
    return Wait();
  }
  void Signal(int sig) { ::kill(pid_, sig); }
  // The exit status (128 + signal number when a signal killed it), -1 if it did not exit within 10 s.
  int Wait() {
    const auto give_up = std::chrono::steady_clock::now() + 10s;
    while (std::chrono::steady_clock::now() < give_up) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(10ms);
    }
    return -1;
  }
  bool started() const { return pid_ > 0; }
  // Whether the process is still running (not exited, not killed).
  bool running() {
    int status = 0;
    return pid_ > 0 && ::waitpid(pid_, &status, WNOHANG) == 0;
  }
  std::string out() const { return wftest::ReadFile(out_); }
  std::string err() const { return wftest::ReadFile(err_); }

 private:
  std::filesystem::path out_, err_;
  pid_t pid_ = -1;
};

TEST(BeltCli, HelpNamesTheDrivers) {
  const wftest::CommandResult r = wftest::RunWayfinder({"belt-server", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* flag : {"--listen", "--secret-file", "--gpio", "--dry-run", "SIGTERM"}) {
    EXPECT_NE(r.out.find(flag), std::string::npos) << flag << "\n" << r.out;
  }
}

TEST(BeltCli, RefusesUnsafeOrIncompleteSetUps) {
  const auto dir = wftest::FreshTempDir("cli");
  struct Case {
    std::vector<std::string> args;
    const char* message;
  };
  const std::string open_secret = WriteSecret(dir, "open.secret", "0123456789abcdef0123", 0644).string();
  for (const Case& c : std::vector<Case>{
           {{"belt-server", "--listen", "0.0.0.0:5710", "--dry-run"}, "shared secret is required"},
           {{"belt-server"}, "give --gpio CHIP:LINE,... or --dry-run"},
           {{"belt-server", "--gpio", "gpiochip0"}, "expected CHIP:LINE"},
           {{"belt-server", "--dry-run", "--secret-file", open_secret}, "chmod 600"},
           {{"belt-server", "--dry-run", "--listen", "localhost"}, "expected ADDR:PORT"},
           {{"belt-server", "--dry-run", "--heartbeat-timeout-ms", "900"}, "[50, 450]"},
           {{"belt-server", "--dry-run", "--handshake-timeout-ms", "2000"},
            "belt_server.handshake_timeout = 2000 ms: must be in [50, 1000]"},
           {{"belt-send", "--kind", "cue"}, "needs --intensities"},
           {{"belt-send", "--intensities", "0,1,x"}, "is not a number"},
       }) {
    const wftest::CommandResult r = wftest::RunWayfinder(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args[0] << " " << c.message << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line:\n" << r.err;
  }
}

TEST(BeltCli, BeltSendDrivesADryRunServerAndSigtermTurnsItOff) {
  const auto dir = wftest::FreshTempDir("e2e");
  const std::string secret = WriteSecret(dir, "belt.secret", "rig-secret-0123456789", 0600).string();
  const std::string wrong = WriteSecret(dir, "wrong.secret", "not-the-rig-secret-99", 0600).string();
  ServerProcess server(dir, {"--listen", "127.0.0.1:0", "--secret-file", secret, "--dry-run"});
  ASSERT_TRUE(server.started());
  const int port = server.WaitForPort();
  ASSERT_GT(port, 0) << server.err();
  const std::string at = "127.0.0.1:" + std::to_string(port);

  wftest::CommandResult r = wftest::RunWayfinder(
      {"belt-send", "--connect", at, "--secret-file", wrong, "--intensities", "1,1,1,1,1,1"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("auth_failed"), std::string::npos) << r.err;

  r = wftest::RunWayfinder({"belt-send", "--connect", at, "--secret-file", secret, "--intensities",
                            "0,0,1,0.5,0,0", "--pulse", "slow", "--hold-s", "0.3"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("authenticated"), std::string::npos) << r.out;

  EXPECT_EQ(server.SignalAndWait(SIGTERM), 0) << server.err();
  const std::string out = server.out();
  EXPECT_NE(out.find("motors: 0.00/off 0.00/off 1.00/slow 0.50/slow 0.00/off 0.00/off"),
            std::string::npos)
      << out;
  const std::string last_line = out.substr(out.rfind("motors:", out.size() - 2));
  EXPECT_EQ(last_line, "motors: 0.00/off 0.00/off 0.00/off 0.00/off 0.00/off 0.00/off\n");
  const std::string err = server.err();
  EXPECT_NE(err.find("auth_failed"), std::string::npos) << err;
  EXPECT_NE(err.find("SIGTERM"), std::string::npos) << err;
}

// A client that holds a cue on the server and beats every 20 ms on its own thread until the server
// hangs up, so that the motors are on when the test signals the server.
class CueHolder {
 public:
  explicit CueHolder(int port) : belt_(Options(port)) {
    belt_model::BeltCommand cue{belt_model::BeltCommand::Kind::kCue, {}};
    for (double v : {0.0, 0.0, 1.0, 0.5, 0.0, 0.0}) cue.motors.push_back({v, belt_model::Pulse::kSteady});
    belt_.Send(cue, 0ns);  // acked: the server has applied it
    thread_ = std::thread([this] {
      while (!stop_.load()) {
        std::this_thread::sleep_for(20ms);
        try {
          belt_.Heartbeat(0ns);
        } catch (const belt_model::BeltProtocolError& e) {
          lost_heartbeat_ = e.code() == belt_model::protocol::ErrorCode::kHeartbeatLost;
          return;
        }
      }
    });
  }
  ~CueHolder() {
    stop_.store(true);
    thread_.join();
  }
  // The server cut the session for a lost heartbeat: this machine starved the client for 450 ms.
  bool lost_heartbeat() const { return lost_heartbeat_.load(); }

 private:
  static belt_model::NetworkBeltOptions Options(int port) {
    belt_model::NetworkBeltOptions o;
    o.server = "127.0.0.1:" + std::to_string(port);
    return o;
  }
  belt_model::NetworkBelt belt_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> lost_heartbeat_{false};
  std::thread thread_;
};

constexpr char kCueLine[] = "motors: 0.00/off 0.00/off 1.00/steady 0.50/steady 0.00/off 0.00/off";
constexpr char kOffLine[] = "motors: 0.00/off 0.00/off 0.00/off 0.00/off 0.00/off 0.00/off\n";

// Checks that `out` shows the cue and then, as its last line, every motor off.
void ExpectCueThenAllOff(const std::string& out) {
  const size_t cue = out.find(kCueLine);
  ASSERT_NE(cue, std::string::npos) << out;
  const size_t last = out.rfind("motors:", out.size() - 2);
  EXPECT_GT(last, cue) << out;
  EXPECT_EQ(out.substr(last), kOffLine) << out;
}

class BeltCliSignal : public ::testing::TestWithParam<int> {};

TEST_P(BeltCliSignal, TurnsTheMotorsOffAndStopsTheServer) {
  const int sig = GetParam();
  // As the server logs it (sigabbrev_np knows no real-time signals).
  const std::string name =
      sig >= SIGRTMIN ? "SIGRTMIN+" + std::to_string(sig - SIGRTMIN) : std::string("SIG") + sigabbrev_np(sig);
  const auto dir = wftest::FreshTempDir("signal_" + name);
  ServerProcess server(dir, {"--listen", "127.0.0.1:0", "--dry-run", "--heartbeat-timeout-ms", "450"});
  ASSERT_TRUE(server.started());
  const int port = server.WaitForPort();
  ASSERT_GT(port, 0) << server.err();
  int status = -1;
  {
    CueHolder holder(port);
    server.Signal(sig);
    status = server.Wait();
    if (holder.lost_heartbeat()) GTEST_SKIP() << "this machine starved the client past 450 ms";
  }
  EXPECT_EQ(status, 0) << name << "\n" << server.err();
  ExpectCueThenAllOff(server.out());
  const std::string err = server.err();
  EXPECT_NE(err.find(name + ": turning motors off and stopping"), std::string::npos) << err;
  // The session was live when the signal came: the signal, not the watchdog, turned the motors off.
  EXPECT_NE(err.find("connection closed (server stopping)"), std::string::npos) << err;
  EXPECT_EQ(err.find("heartbeat lost"), std::string::npos) << err;
}

INSTANTIATE_TEST_SUITE_P(EveryTerminatingSignal, BeltCliSignal,
                         ::testing::Values(SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGUSR1, SIGUSR2,
                                           SIGALRM, SIGVTALRM, SIGXCPU, SIGPWR, SIGRTMIN + 3),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return info.param >= SIGRTMIN ? std::string("RTMIN_3")
                                                         : std::string(sigabbrev_np(info.param));
                         });

// The command wakes its own signal thread when it ends; an outside SIGUSR1 used to end that thread,
// after which SIGTERM stayed pending for ever and nothing turned the motors off.
TEST(BeltCli, SigusrOneThenSigtermStillStopsWithMotorsOff) {
  const auto dir = wftest::FreshTempDir("usr1_term");
  ServerProcess server(dir, {"--listen", "127.0.0.1:0", "--dry-run", "--heartbeat-timeout-ms", "450"});
  ASSERT_TRUE(server.started());
  const int port = server.WaitForPort();
  ASSERT_GT(port, 0) << server.err();
  int status = -1;
  {
    CueHolder holder(port);
    server.Signal(SIGUSR1);
    server.Signal(SIGTERM);
    status = server.Wait();
    if (holder.lost_heartbeat()) GTEST_SKIP() << "this machine starved the client past 450 ms";
  }
  EXPECT_EQ(status, 0) << server.err();
  ExpectCueThenAllOff(server.out());
  EXPECT_NE(server.err().find("turning motors off and stopping"), std::string::npos) << server.err();
}

TEST(BeltCli, SigpipeIsIgnored) {
  const auto dir = wftest::FreshTempDir("sigpipe");
  ServerProcess server(dir, {"--listen", "127.0.0.1:0", "--dry-run"});
  ASSERT_TRUE(server.started());
  const int port = server.WaitForPort();
  ASSERT_GT(port, 0) << server.err();
  server.Signal(SIGPIPE);
  // A full round trip needs the server to run: had SIGPIPE killed it, the kernel would have done so
  // before it could answer the hello.
  const wftest::CommandResult r = wftest::RunWayfinder(
      {"belt-send", "--connect", "127.0.0.1:" + std::to_string(port), "--intensities", "1,0,0,0,0,0"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(server.running()) << server.err();
  EXPECT_EQ(server.SignalAndWait(SIGTERM), 0) << server.err();
  EXPECT_NE(server.out().find("motors: 1.00/steady"), std::string::npos) << server.out();
}

}  // namespace
