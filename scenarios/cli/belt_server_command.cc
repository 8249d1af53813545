// `wayfinder belt-server`: the belt's Raspberry Pi side of the belt protocol (docs/belt_protocol.md).
#include <CLI/CLI.hpp>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/eventfd.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <iostream>
#include <sstream>
#include <thread>

#include "belt_model/belt_auth.h"
#include "belt_model/belt_server.h"
#include "belt_model/gpio_motor_driver.h"
#include "common/error.h"
#include "scenarios/cli/command.h"

namespace wfcli {
namespace {

using namespace std::chrono_literals;

// Every signal whose default action ends the process and that can be caught, less the ones that
// report the program's own faults (SEGV, BUS, ILL, FPE, ABRT, TRAP, SYS): each of these stops the
// server with its motors off. SIGKILL and SIGSTOP cannot be caught.
sigset_t StopSignals() {
  sigset_t set;
  sigemptyset(&set);
  for (int sig : {SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM, SIGPROF,
                  SIGXCPU, SIGXFSZ, SIGIO, SIGPWR, SIGSTKFLT}) {
    sigaddset(&set, sig);
  }
  for (int sig = SIGRTMIN; sig <= SIGRTMAX; ++sig) sigaddset(&set, sig);
  return set;
}

std::string SignalName(int sig) {
  if (sig >= SIGRTMIN && sig <= SIGRTMAX) return "SIGRTMIN+" + std::to_string(sig - SIGRTMIN);
  const char* abbrev = sigabbrev_np(sig);
  return abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(sig);
}

// Takes the stop signals on its own thread (signalfd), so none interrupts the server or the GPIO
// driver's PWM thread: each one is logged and stops the server, whose Run() then turns every motor
// off. It ends only when told to by Finish() (an eventfd, not a signal, so that no outside signal
// can end it early). Precondition: StopSignals() are blocked in every thread of the process (block
// them before starting any), or the default action would still take some of them. Throws
// wf::EnvironmentError when the kernel refuses a signalfd or eventfd.
class SignalWatcher {
 public:
  explicit SignalWatcher(belt_model::BeltServer& server) {
    const sigset_t signals = StopSignals();
    signal_fd_ = ::signalfd(-1, &signals, SFD_CLOEXEC);
    done_fd_ = ::eventfd(0, EFD_CLOEXEC);
    if (signal_fd_ < 0 || done_fd_ < 0) {
      const std::string why = std::strerror(errno);
      Close();
      throw wf::EnvironmentError("belt-server: cannot watch for signals: " + why);
    }
    thread_ = std::thread([this, &server] { Watch(server); });
  }
  ~SignalWatcher() { Finish(); }
  SignalWatcher(const SignalWatcher&) = delete;
  SignalWatcher& operator=(const SignalWatcher&) = delete;

  void Finish() {
    if (!thread_.joinable()) return;
    const uint64_t one = 1;
    [[maybe_unused]] const ssize_t n = ::write(done_fd_, &one, sizeof(one));
    thread_.join();
    Close();
  }

 private:
  void Watch(belt_model::BeltServer& server) {
    while (true) {
      pollfd fds[2] = {{signal_fd_, POLLIN, 0}, {done_fd_, POLLIN, 0}};
      if (::poll(fds, 2, -1) < 0) continue;  // EINTR: nothing is delivered to this thread
      if (fds[1].revents & POLLIN) return;
      signalfd_siginfo info{};
      if (::read(signal_fd_, &info, sizeof(info)) != sizeof(info)) continue;
      std::cerr << "belt-server: " << SignalName(static_cast<int>(info.ssi_signo))
                << ": turning motors off and stopping" << std::endl;
      server.Stop();  // idempotent: a second signal while stopping only logs again
    }
  }
  void Close() {
    if (signal_fd_ >= 0) ::close(signal_fd_);
    if (done_fd_ >= 0) ::close(done_fd_);
    signal_fd_ = done_fd_ = -1;
  }

  int signal_fd_ = -1;
  int done_fd_ = -1;
  std::thread thread_;
};

class BeltServerCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    app.add_option("--listen", options_.listen,
                   "ADDR:PORT to listen on (IPv4). Anything but 127.0.0.0/8 requires --secret-file")
        ->capture_default_str();
    app.add_option("--secret-file", secret_file_,
                   "file holding the shared secret clients must prove (>= 16 bytes, mode 600)");
    auto* gpio = app.add_option("--gpio", gpio_,
                                "motor lines CHIP:LINE,... in motor order, driven by libgpiod with "
                                "software PWM (e.g. gpiochip0:17,gpiochip0:27,...)");
    auto* dry = app.add_flag("--dry-run", dry_run_, "drive no hardware: print motor states to stdout");
    gpio->excludes(dry);
    app.add_option("--motors", motors_, "number of motors for --dry-run")->capture_default_str();
    app.add_option("--heartbeat-timeout-ms", heartbeat_timeout_ms_,
                   "motors off after this long without a frame, [50, 450]")
        ->capture_default_str();
    app.add_option("--handshake-timeout-ms", handshake_timeout_ms_,
                   "drop a client that has not finished hello (and auth) within this, [50, 1000]")
        ->capture_default_str();
    app.add_option("--pwm-hz", pwm_hz_, "software PWM frequency for --gpio, [10, 1000]")
        ->capture_default_str();
    app.add_flag("--active-low", active_low_, "--gpio lines are active low (low = motor on)");
    app.footer(
        "Runs until SIGINT, SIGTERM, SIGHUP, SIGQUIT or another terminating signal, then turns every "
        "motor off and exits 0; SIGPIPE is ignored. One client at a time; a second gets a busy "
        "error. Motors go off when heartbeats stop, the connection drops or a frame is rejected. A "
        "client must finish its handshake within --handshake-timeout-ms; an address with 10 "
        "failed handshakes in a second is refused for the rest of it.\n"
        "Examples:\n"
        "  wayfinder belt-server --dry-run\n"
        "  wayfinder belt-server --listen 0.0.0.0:5710 --secret-file /etc/wayfinder/belt.secret \\\n"
        "      --gpio gpiochip0:5,gpiochip0:6,gpiochip0:13,gpiochip0:19,gpiochip0:26,gpiochip0:21");
  }

  int Run() override {
    if (gpio_.empty() && !dry_run_) {
      throw wf::InputError("belt-server: give --gpio CHIP:LINE,... or --dry-run");
    }
    if (!secret_file_.empty()) options_.secret = belt_model::protocol::ReadSecretFile(secret_file_);
    options_.heartbeat_timeout = std::chrono::milliseconds(heartbeat_timeout_ms_);
    options_.handshake_timeout = std::chrono::milliseconds(handshake_timeout_ms_);
    options_.Validate();  // before touching hardware: refuses a non-loopback address without secret
    if (!(pwm_hz_ >= 10 && pwm_hz_ <= 1000)) {
      throw wf::InputError("--pwm-hz = " + std::to_string(pwm_hz_) + ": must be in [10, 1000]");
    }

    // A client that hangs up, or a closed stdout for --dry-run, must not kill the server with its
    // motors on: sends use MSG_NOSIGNAL, and SIGPIPE is ignored for everything else.
    ::signal(SIGPIPE, SIG_IGN);
    // The stop signals are blocked from here on, in this thread and every thread started later (the
    // GPIO driver's PWM thread), and taken by the watcher once the server exists. One arriving
    // before that stays pending until then.
    const sigset_t stop_signals = StopSignals();
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

    std::unique_ptr<belt_model::MotorDriver> driver;
    if (dry_run_) {
      driver = std::make_unique<belt_model::DryRunMotorDriver>(motors_, std::cout);
    } else {
      belt_model::GpioDriverOptions g;
      g.lines = belt_model::ParseGpioLines(gpio_, "--gpio");
      g.pwm_period = std::chrono::microseconds(static_cast<int64_t>(std::lround(1e6 / pwm_hz_)));
      g.active_low = active_low_;
      driver = belt_model::CreateGpioMotorDriver(g);
    }
    driver->AllOff();
    belt_model::BeltServer server(options_, *driver, std::cerr);
    std::cerr << "belt-server: listening on " << server.endpoint().ToString() << " ("
              << (options_.secret.empty() ? "no secret: loopback only" : "clients must prove the secret")
              << "), " << driver->motor_count() << " motors, " << driver->name()
              << ", heartbeat timeout " << options_.heartbeat_timeout.count() << " ms, handshake timeout "
              << options_.handshake_timeout.count() << " ms" << std::endl;

    SignalWatcher watcher(server);
    server.Run();  // turns every motor off before it returns, or throws (the watcher then finishes)
    watcher.Finish();
    return 0;
  }

 private:
  belt_model::BeltServerOptions options_;
  std::string secret_file_;
  std::string gpio_;
  bool dry_run_ = false;
  int motors_ = 6;
  int heartbeat_timeout_ms_ = 400;
  int handshake_timeout_ms_ = 200;
  double pwm_hz_ = 100.0;
  bool active_low_ = false;
};

}  // namespace

WAYFINDER_COMMAND("belt-server",
                  "serve the haptic belt over the belt protocol (runs on the belt's Raspberry Pi)",
                  BeltServerCommand);

}  // namespace wfcli
