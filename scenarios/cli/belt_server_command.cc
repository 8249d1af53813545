// `wayfinder belt-server`: the belt's Raspberry Pi side of the belt protocol (docs/belt_protocol.md).
#include <CLI/CLI.hpp>
#include <pthread.h>
#include <signal.h>

#include <cmath>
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
    app.add_option("--pwm-hz", pwm_hz_, "software PWM frequency for --gpio, [10, 1000]")
        ->capture_default_str();
    app.add_flag("--active-low", active_low_, "--gpio lines are active low (low = motor on)");
    app.footer(
        "Runs until SIGINT or SIGTERM, then turns every motor off. One client at a time; a second "
        "gets a busy error. Motors go off when heartbeats stop, the connection drops or a frame is "
        "rejected.\n"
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
    options_.Validate();  // before touching hardware: refuses a non-loopback address without secret
    if (!(pwm_hz_ >= 10 && pwm_hz_ <= 1000)) {
      throw wf::InputError("--pwm-hz = " + std::to_string(pwm_hz_) + ": must be in [10, 1000]");
    }

    // Signals are taken by one thread with sigwait; block them before any thread starts (the GPIO
    // driver's PWM thread, the watcher) so that none of them is interrupted instead.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    sigaddset(&signals, SIGUSR1);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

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
              << ", heartbeat timeout " << options_.heartbeat_timeout.count() << " ms" << std::endl;

    std::thread watcher([&server, signals] {
      int sig = 0;
      sigwait(&signals, &sig);
      if (sig != SIGUSR1) {
        std::cerr << "belt-server: " << (sig == SIGINT ? "SIGINT" : "SIGTERM")
                  << ": turning motors off and stopping" << std::endl;
        server.Stop();
      }
    });
    auto stop_watcher = [&] {
      pthread_kill(watcher.native_handle(), SIGUSR1);
      watcher.join();
    };
    try {
      server.Run();
    } catch (...) {
      stop_watcher();
      throw;
    }
    stop_watcher();
    return 0;
  }

 private:
  belt_model::BeltServerOptions options_;
  std::string secret_file_;
  std::string gpio_;
  bool dry_run_ = false;
  int motors_ = 6;
  int heartbeat_timeout_ms_ = 400;
  double pwm_hz_ = 100.0;
  bool active_low_ = false;
};

}  // namespace

WAYFINDER_COMMAND("belt-server",
                  "serve the haptic belt over the belt protocol (runs on the belt's Raspberry Pi)",
                  BeltServerCommand);

}  // namespace wfcli
