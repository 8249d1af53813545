// `wayfinder belt-server` and `wayfinder belt-send` as a user runs them: refusals with exit 2, and a
// dry-run server driven by belt-send over loopback, stopped by SIGTERM with its motors off.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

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
    ::kill(pid_, sig);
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

}  // namespace
