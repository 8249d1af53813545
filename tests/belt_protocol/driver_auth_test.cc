// Motor drivers (pulse patterns, software PWM, dry run, GPIO line specs) and the authentication
// primitives (HMAC over nonces, constant-time compare, secret files).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <sstream>

#include "belt_model/belt_auth.h"
#include "belt_model/gpio_motor_driver.h"
#include "belt_model/motor_driver.h"
#include "common/error.h"
#include "tests/support/test_support.h"

namespace belt_model {
namespace {

using namespace std::chrono_literals;

// Fraction of one second (sampled every 0.1 ms) during which `on(t)` holds, and its rising edges.
template <typename F>
std::pair<double, int> DutyAndEdges(F on) {
  int high = 0;
  int edges = 0;
  bool prev = false;
  constexpr int kSamples = 10000;
  for (int i = 0; i < kSamples; ++i) {
    const bool level = on(std::chrono::nanoseconds(i * 100'000));
    high += level;
    edges += level && !prev;
    prev = level;
  }
  return {static_cast<double>(high) / kSamples, edges};
}

TEST(MotorDriver, PulsePatternsHaveTheirDocumentedRhythm) {
  struct Want {
    Pulse pulse;
    double duty;
    int taps_per_second;
  };
  for (const Want& w : {Want{Pulse::kSteady, 1.0, 1}, Want{Pulse::kSlow, 0.5, 2},
                        Want{Pulse::kFast, 0.5, 6}, Want{Pulse::kDoubleTap, 0.2, 2}}) {
    const auto [duty, edges] = DutyAndEdges([&](auto t) { return PulseGateOn(w.pulse, t); });
    EXPECT_NEAR(duty, w.duty, 1e-3) << PulseName(w.pulse);
    EXPECT_EQ(edges, w.taps_per_second) << PulseName(w.pulse);
  }
  EXPECT_FALSE(PulseGateOn(Pulse::kSteady, -1ns));
}

TEST(MotorDriver, SoftPwmDutyIsIntensityTimesPattern) {
  for (double intensity : {0.0, 0.1, 0.35, 0.8, 1.0}) {
    const auto [steady, e1] = DutyAndEdges(
        [&](auto t) { return SoftPwmLevel({intensity, Pulse::kSteady}, t, 10ms); });
    EXPECT_NEAR(steady, intensity, 0.011) << intensity;
    const auto [slow, e2] =
        DutyAndEdges([&](auto t) { return SoftPwmLevel({intensity, Pulse::kSlow}, t, 10ms); });
    EXPECT_NEAR(slow, 0.5 * intensity, 0.011) << intensity;
  }
}

TEST(MotorDriver, ApplyValidatesThenDryRunPrintsChangesOnly) {
  std::ostringstream out;
  DryRunMotorDriver driver(3, out);
  EXPECT_THROW(driver.Apply(std::vector<MotorState>(2)), wf::InputError);
  EXPECT_THROW(driver.Apply({{0, Pulse::kSteady}, {1.5, Pulse::kSteady}, {0, Pulse::kSteady}}),
               wf::InputError);
  EXPECT_TRUE(out.str().empty());
  driver.Apply({{0.5, Pulse::kSlow}, {0.0, Pulse::kSteady}, {1.0, Pulse::kDoubleTap}});
  driver.Apply({{0.5, Pulse::kSlow}, {0.0, Pulse::kSteady}, {1.0, Pulse::kDoubleTap}});
  driver.AllOff();
  const std::string text = out.str();
  EXPECT_NE(text.find("motors: 0.50/slow 0.00/off 1.00/double-tap"), std::string::npos) << text;
  EXPECT_NE(text.find("motors: 0.00/off 0.00/off 0.00/off"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2) << text;
  EXPECT_THROW(DryRunMotorDriver(0, out), wf::InputError);
  EXPECT_THROW(DryRunMotorDriver(17, out), wf::InputError);
}

TEST(MotorDriver, PulseNamesParse) {
  for (Pulse p : {Pulse::kSteady, Pulse::kSlow, Pulse::kFast, Pulse::kDoubleTap}) {
    EXPECT_EQ(ParsePulse(PulseName(p), "--pulse"), p);
  }
  EXPECT_THROW(ParsePulse("buzz", "--pulse"), wf::InputError);
}

TEST(GpioMotorDriver, LineSpecsParseStrictly) {
  const std::vector<GpioLine> lines = ParseGpioLines("gpiochip0:17,gpiochip0:27,/dev/gpiochip1:3", "--gpio");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], (GpioLine{"gpiochip0", 17}));
  EXPECT_EQ(lines[2], (GpioLine{"/dev/gpiochip1", 3}));
  for (const char* bad : {"", "gpiochip0", "gpiochip0:", ":4", "gpiochip0:x", "gpiochip0:-1",
                          "gpiochip0:1,", "gpiochip0:1,gpiochip0:1", "gpiochip0:1 "}) {
    EXPECT_THROW(ParseGpioLines(bad, "--gpio"), wf::InputError) << bad;
  }
  std::string seventeen;
  for (int i = 0; i < 17; ++i) seventeen.append(i ? ",c:" : "c:").append(std::to_string(i));
  EXPECT_THROW(ParseGpioLines(seventeen, "--gpio"), wf::InputError);
}

TEST(GpioMotorDriver, OptionsValidateAndAbsentChipIsAnEnvironmentError) {
  GpioDriverOptions o;
  EXPECT_THROW(o.Validate(), wf::InputError);  // no lines
  o.lines = {{"wayfinder-no-such-chip", 3}};
  o.pwm_steps = 1;
  EXPECT_THROW(o.Validate(), wf::InputError);
  o.pwm_steps = 20;
  o.pwm_period = 500us;
  EXPECT_THROW(o.Validate(), wf::InputError);
  o.pwm_period = 10ms;
  o.Validate();
  try {
    CreateGpioMotorDriver(o);
    FAIL() << "opened a chip that does not exist";
  } catch (const wf::EnvironmentError& e) {
    EXPECT_NE(std::string(e.what()).find("wayfinder-no-such-chip"), std::string::npos) << e.what();
  }
}

TEST(BeltAuth, MacDependsOnSecretAndBothNonces) {
  const std::string secret = "correct horse battery staple";
  protocol::Nonce a{};
  protocol::Nonce b{};
  b[0] = 1;
  const protocol::Mac m = protocol::AuthMac(secret, a, b);
  EXPECT_TRUE(protocol::MacsEqual(m, protocol::AuthMac(secret, a, b)));
  EXPECT_FALSE(protocol::MacsEqual(m, protocol::AuthMac(secret + "!", a, b)));
  EXPECT_FALSE(protocol::MacsEqual(m, protocol::AuthMac(secret, b, a)));
  protocol::Nonce c = b;
  c[15] ^= 0x80;
  EXPECT_FALSE(protocol::MacsEqual(m, protocol::AuthMac(secret, a, c)));
  protocol::Mac last_bit = m;
  last_bit[31] ^= 1;
  EXPECT_FALSE(protocol::MacsEqual(m, last_bit));
  // Fresh nonces differ (2^-128 chance of a false failure).
  EXPECT_NE(protocol::RandomNonce(), protocol::RandomNonce());
}

TEST(BeltAuth, SecretFilesMustBePrivateAndLongEnough) {
  const auto dir = wftest::FreshTempDir("secrets");
  auto write = [&](const std::string& name, const std::string& text, mode_t mode) {
    const auto p = dir / name;
    std::ofstream(p) << text;
    ::chmod(p.c_str(), mode);
    return p;
  };
  EXPECT_EQ(protocol::ReadSecretFile(write("ok", "0123456789abcdef\n", 0600)), "0123456789abcdef");
  EXPECT_EQ(protocol::ReadSecretFile(write("crlf", "0123456789abcdefXY\r\n", 0400)),
            "0123456789abcdefXY");
  // One trailing newline goes, nothing else (found by fuzz/belt_endpoint: a lone '\r' was dropped).
  EXPECT_EQ(protocol::ReadSecretFile(write("cr", "0123456789abcdef\r", 0600)), "0123456789abcdef\r");
  EXPECT_EQ(protocol::ReadSecretFile(write("two", "0123456789abcdef\n\n", 0600)),
            "0123456789abcdef\n");
  auto message = [](const std::filesystem::path& p) {
    try {
      protocol::ReadSecretFile(p);
    } catch (const wf::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(write("open", "0123456789abcdef", 0644)).find("chmod 600"), std::string::npos);
  EXPECT_NE(message(write("short", "short\n", 0600)).find("at least 16"), std::string::npos);
  EXPECT_NE(message(dir / "absent").find("cannot read"), std::string::npos);
}

}  // namespace
}  // namespace belt_model
