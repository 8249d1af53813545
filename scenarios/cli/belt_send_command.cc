// `wayfinder belt-send`: a tiny client of the belt server for trying the belt by hand on the rig.
#include <CLI/CLI.hpp>

#include <iostream>
#include <sstream>
#include <thread>

#include "belt_model/belt_auth.h"
#include "belt_model/motor_driver.h"
#include "belt_model/network_belt.h"
#include "common/error.h"
#include "scenarios/cli/command.h"

namespace wfcli {
namespace {

using namespace std::chrono_literals;

class BeltSendCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    app.add_option("--connect", options_.server, "the belt server, ADDR:PORT")->capture_default_str();
    app.add_option("--secret-file", secret_file_, "the server's shared secret, if it has one");
    app.add_option("--kind", kind_, "cue, stop, turn-around or off")->capture_default_str();
    app.add_option("--intensities", intensities_,
                   "for --kind cue: one intensity in [0, 1] per motor, comma separated "
                   "(e.g. 0,0,1,0.5,0,0)");
    app.add_option("--pulse", pulse_, "steady, slow, fast or double-tap")->capture_default_str();
    app.add_option("--hold-s", hold_s_, "keep the command alive with heartbeats this long, then "
                                        "turn the motors off")
        ->capture_default_str();
    app.footer("Example: wayfinder belt-send --intensities 0,0,1,1,0,0 --pulse slow --hold-s 3");
  }

  int Run() override {
    if (!secret_file_.empty()) options_.secret = belt_model::protocol::ReadSecretFile(secret_file_);
    if (!(hold_s_ >= 0.0 && hold_s_ <= 3600.0)) {
      throw wf::InputError("--hold-s = " + std::to_string(hold_s_) + ": must be in [0, 3600]");
    }
    belt_model::BeltCommand command;
    if (kind_ == "cue") {
      command.kind = belt_model::BeltCommand::Kind::kCue;
    } else if (kind_ == "stop") {
      command.kind = belt_model::BeltCommand::Kind::kStop;
    } else if (kind_ == "turn-around") {
      command.kind = belt_model::BeltCommand::Kind::kTurnAround;
    } else if (kind_ == "off") {
      command.kind = belt_model::BeltCommand::Kind::kOff;
    } else {
      throw wf::InputError("--kind = \"" + kind_ + "\": expected cue, stop, turn-around or off");
    }
    const belt_model::Pulse pulse = belt_model::ParsePulse(pulse_, "--pulse");
    std::stringstream in(intensities_);
    for (std::string item; std::getline(in, item, ',');) {
      try {
        size_t used = 0;
        const double v = std::stod(item, &used);
        if (used != item.size()) throw std::invalid_argument(item);
        command.motors.push_back({v, pulse});
      } catch (const std::exception&) {
        throw wf::InputError("--intensities = \"" + intensities_ + "\": \"" + item +
                             "\" is not a number");
      }
    }
    if (command.kind == belt_model::BeltCommand::Kind::kCue && command.motors.empty()) {
      throw wf::InputError("belt-send: --kind cue needs --intensities, one per motor");
    }

    belt_model::NetworkBelt belt(options_);
    belt.Send(command, 0ns);
    std::cout << "belt-send: " << kind_ << " acknowledged by " << belt.name() << " ("
              << belt.motor_count() << " motors" << (belt.authenticated() ? ", authenticated" : "")
              << ")" << std::endl;
    const auto beat = std::max<std::chrono::milliseconds>(belt.heartbeat_timeout() / 4, 10ms);
    const auto end = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::nanoseconds>(
                         std::chrono::duration<double>(hold_s_));
    while (std::chrono::steady_clock::now() + beat < end) {
      std::this_thread::sleep_for(beat);
      belt.Heartbeat(0ns);
    }
    std::this_thread::sleep_until(end);
    belt.AllOff();
    std::cout << "belt-send: motors off" << std::endl;
    return 0;
  }

 private:
  belt_model::NetworkBeltOptions options_;
  std::string secret_file_;
  std::string kind_ = "cue";
  std::string intensities_;
  std::string pulse_ = "steady";
  double hold_s_ = 1.0;
};

}  // namespace

WAYFINDER_COMMAND("belt-send", "send one command to a belt server by hand, then turn it off",
                  BeltSendCommand);

}  // namespace wfcli
