#include "belt_model/gpio_motor_driver.h"

#include <gpiod.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <map>
#include <mutex>
#include <thread>

#include "belt_model/belt_protocol.h"
#include "common/error.h"

namespace belt_model {
namespace {

constexpr char kConsumer[] = "wayfinder-belt";

struct ChipCloser {
  void operator()(gpiod_chip* chip) const { gpiod_chip_close(chip); }
};
using ChipPtr = std::unique_ptr<gpiod_chip, ChipCloser>;

// Software PWM over requested lines. The PWM thread reads `states_`/`pattern_start_` under `mutex_`.
class GpioMotorDriver : public MotorDriver {
 public:
  explicit GpioMotorDriver(const GpioDriverOptions& options) : options_(options) {
    std::map<std::string, gpiod_chip*> by_name;
    for (const GpioLine& l : options_.lines) {
      auto it = by_name.find(l.chip);
      if (it == by_name.end()) {
        gpiod_chip* chip = gpiod_chip_open_lookup(l.chip.c_str());
        if (!chip) {
          throw wf::EnvironmentError("GPIO chip \"" + l.chip + "\": cannot open it (" +
                                     std::strerror(errno) + "); list chips with gpiodetect");
        }
        chips_.emplace_back(chip);
        it = by_name.emplace(l.chip, chip).first;
      }
      gpiod_line* line = gpiod_chip_get_line(it->second, l.offset);
      if (!line) {
        throw wf::EnvironmentError("GPIO " + l.chip + ":" + std::to_string(l.offset) +
                                   ": no such line (" + std::strerror(errno) + "); see gpioinfo");
      }
      const int flags = options_.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
      if (gpiod_line_request_output_flags(line, kConsumer, flags, 0) != 0) {
        const std::string why = std::strerror(errno);
        ReleaseAll();
        throw wf::EnvironmentError("GPIO " + l.chip + ":" + std::to_string(l.offset) +
                                   ": cannot request it as an output (" + why +
                                   "); is it in use (gpioinfo) or are permissions missing?");
      }
      lines_.push_back(line);
    }
    states_.resize(lines_.size());
    levels_.assign(lines_.size(), 0);
    pattern_start_.assign(lines_.size(), std::chrono::steady_clock::now());
    thread_ = std::thread([this] { PwmLoop(); });
  }

  ~GpioMotorDriver() override {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    ReleaseAll();
  }

  int motor_count() const override { return static_cast<int>(options_.lines.size()); }
  std::string name() const override { return "GPIO driver"; }

 private:
  void DoApply(const std::vector<MotorState>& states) override {
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    for (size_t i = 0; i < states.size(); ++i) {
      // Restart a motor's pulse pattern when it turns on or changes pattern, not on every
      // intensity update (a 5 Hz cue stream would otherwise never reach a pattern's off phase).
      const bool was_on = states_[i].intensity > 0.0;
      if (!was_on || states_[i].pulse != states[i].pulse) pattern_start_[i] = now;
      states_[i] = states[i];
    }
  }

  void PwmLoop() {
    const auto tick = std::chrono::duration_cast<std::chrono::nanoseconds>(options_.pwm_period) /
                      options_.pwm_steps;
    const auto period = std::chrono::duration_cast<std::chrono::nanoseconds>(options_.pwm_period);
    auto next = std::chrono::steady_clock::now();
    std::vector<MotorState> states;
    std::vector<std::chrono::steady_clock::time_point> starts;
    while (!stop_) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        states = states_;
        starts = pattern_start_;
      }
      const auto now = std::chrono::steady_clock::now();
      for (size_t i = 0; i < lines_.size(); ++i) {
        const int level = SoftPwmLevel(states[i], now - starts[i], period) ? 1 : 0;
        if (level != levels_[i]) {
          gpiod_line_set_value(lines_[i], level);
          levels_[i] = level;
        }
      }
      next += tick;
      if (next < now) next = now + tick;  // fell behind (a loaded Pi): skip, do not burst
      std::this_thread::sleep_until(next);
    }
  }

  void ReleaseAll() {
    for (gpiod_line* line : lines_) {
      gpiod_line_set_value(line, 0);
      gpiod_line_release(line);
    }
    lines_.clear();
    chips_.clear();
  }

  GpioDriverOptions options_;
  std::vector<ChipPtr> chips_;
  std::vector<gpiod_line*> lines_;
  std::vector<int> levels_;
  std::mutex mutex_;
  std::vector<MotorState> states_;
  std::vector<std::chrono::steady_clock::time_point> pattern_start_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace

std::vector<GpioLine> ParseGpioLines(std::string_view text, std::string_view field) {
  const std::string where = std::string(field) + " = \"" + std::string(text) + "\"";
  std::vector<GpioLine> lines;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t comma = std::min(text.find(',', pos), text.size());
    const std::string_view item = text.substr(pos, comma - pos);
    const size_t colon = item.rfind(':');
    if (colon == std::string_view::npos || colon == 0 || colon + 1 == item.size()) {
      throw wf::InputError(where + ": expected CHIP:LINE,... (e.g. gpiochip0:17,gpiochip0:27), got \"" +
                           std::string(item) + "\"");
    }
    GpioLine l;
    l.chip = std::string(item.substr(0, colon));
    const std::string_view num = item.substr(colon + 1);
    const auto [end, ec] = std::from_chars(num.data(), num.data() + num.size(), l.offset);
    if (ec != std::errc() || end != num.data() + num.size()) {
      throw wf::InputError(where + ": line offset \"" + std::string(num) +
                           "\" is not a non-negative integer");
    }
    for (const GpioLine& other : lines) {
      if (other == l) {
        throw wf::InputError(where + ": " + std::string(item) + " is given twice");
      }
    }
    lines.push_back(l);
    pos = comma + 1;
  }
  if (lines.size() > static_cast<size_t>(protocol::kMaxMotors)) {
    throw wf::InputError(where + ": " + std::to_string(lines.size()) + " lines, at most " +
                         std::to_string(protocol::kMaxMotors));
  }
  return lines;
}

void GpioDriverOptions::Validate() const {
  if (lines.empty() || lines.size() > static_cast<size_t>(protocol::kMaxMotors)) {
    throw wf::InputError("gpio.lines: " + std::to_string(lines.size()) + " lines, must be in [1, " +
                         std::to_string(protocol::kMaxMotors) + "]");
  }
  using namespace std::chrono_literals;
  if (pwm_period < 1ms || pwm_period > 100ms) {
    throw wf::InputError("gpio.pwm_period = " + std::to_string(pwm_period.count()) +
                         " us: must be in [1000, 100000] us");
  }
  if (pwm_steps < 2 || pwm_steps > 100) {
    throw wf::InputError("gpio.pwm_steps = " + std::to_string(pwm_steps) + ": must be in [2, 100]");
  }
}

std::unique_ptr<MotorDriver> CreateGpioMotorDriver(const GpioDriverOptions& options) {
  options.Validate();
  return std::make_unique<GpioMotorDriver>(options);
}

}  // namespace belt_model
