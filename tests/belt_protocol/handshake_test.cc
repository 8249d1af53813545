// The server's handshake state machine (ServerHandshake) and the failed-handshake throttle
// (HandshakeThrottle), without sockets or clocks: fixed nonces, time points chosen by the test.
#include <gtest/gtest.h>

#include "belt_model/belt_auth.h"
#include "common/error.h"

namespace belt_model::protocol {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using State = ServerHandshake::State;

const std::string kSecret = "the-belt-secret-0123456789";

Nonce Filled(uint8_t byte) {
  Nonce n;
  n.fill(byte);
  return n;
}

Hello HelloWith(uint8_t nonce_byte) {
  Hello h;
  h.client_nonce = Filled(nonce_byte);
  return h;
}

ErrorCode ErrorOf(const ServerHandshake::Step& step) {
  const auto* e = std::get_if<Error>(&step.reply);
  return e ? e->code : static_cast<ErrorCode>(0);
}

TEST(ServerHandshake, WithoutASecretHelloOpensTheSession) {
  ServerHandshake h("", 6, 400, Filled(0xa5));
  const ServerHandshake::Step step = h.OnMessage({1, HelloWith(0x5a)});
  const auto* c = std::get_if<Challenge>(&step.reply);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->motor_count, 6);
  EXPECT_FALSE(c->auth_required);
  EXPECT_EQ(c->heartbeat_timeout_ms, 400);
  EXPECT_EQ(c->server_nonce, Filled(0xa5));
  EXPECT_TRUE(h.authenticated());
  EXPECT_EQ(step.log, "session open (no authentication: loopback)");
}

TEST(ServerHandshake, TheRightMacForTheHellosNonceAuthenticates) {
  ServerHandshake h(kSecret, 6, 400, Filled(0xa5));
  const ServerHandshake::Step challenge = h.OnMessage({1, HelloWith(0x5a)});
  ASSERT_TRUE(std::get<Challenge>(challenge.reply).auth_required);
  EXPECT_EQ(h.state(), State::kAwaitAuth);
  const ServerHandshake::Step ack =
      h.OnMessage({2, Auth{AuthMac(kSecret, Filled(0xa5), Filled(0x5a))}});
  ASSERT_TRUE(std::holds_alternative<Ack>(ack.reply));
  EXPECT_EQ(std::get<Ack>(ack.reply).acked_sequence, 2u);
  EXPECT_TRUE(h.authenticated());
  EXPECT_FALSE(ack.wrong_mac);
}

TEST(ServerHandshake, EveryOtherPathFailsWithItsErrorCode) {
  struct Case {
    const char* name;
    std::vector<Payload> sent;
    ErrorCode code;
    bool wrong_mac;
  };
  Hello v2 = HelloWith(0x5a);
  v2.client_version = 2;
  const Mac right = AuthMac(kSecret, Filled(0xa5), Filled(0x5a));
  Mac off_by_one_bit = right;
  off_by_one_bit[31] ^= 1;
  for (const Case& c : std::vector<Case>{
           {"command first", {Command{}}, ErrorCode::kNotAuthenticated, false},
           {"auth before hello", {Auth{right}}, ErrorCode::kNotAuthenticated, false},
           {"hello version 2", {v2}, ErrorCode::kUnsupportedVersion, false},
           {"second hello", {HelloWith(0x5a), HelloWith(0x5a)}, ErrorCode::kNotAuthenticated, false},
           {"command instead of auth", {HelloWith(0x5a), Heartbeat{}}, ErrorCode::kNotAuthenticated,
            false},
           {"one bit off", {HelloWith(0x5a), Auth{off_by_one_bit}}, ErrorCode::kAuthFailed, true},
           // The right MAC for another hello's nonce: a replayed Auth does not work.
           {"other client nonce", {HelloWith(0x5b), Auth{right}}, ErrorCode::kAuthFailed, true},
           {"other secret",
            {HelloWith(0x5a), Auth{AuthMac("not-the-belt-secret-00", Filled(0xa5), Filled(0x5a))}},
            ErrorCode::kAuthFailed, true},
       }) {
    ServerHandshake h(kSecret, 6, 400, Filled(0xa5));
    ServerHandshake::Step step;
    uint32_t sequence = 1;
    for (const Payload& p : c.sent) step = h.OnMessage({sequence++, p});
    EXPECT_EQ(h.state(), State::kFailed) << c.name;
    EXPECT_EQ(ErrorOf(step), c.code) << c.name;
    EXPECT_EQ(std::get<Error>(step.reply).rejected_sequence, sequence - 1) << c.name;
    EXPECT_EQ(step.wrong_mac, c.wrong_mac) << c.name;
  }
}

TEST(HandshakeThrottle, TheEleventhFailureWithinASecondIsRefusedPerAddress) {
  HandshakeThrottle t;
  const Clock::time_point t0{};
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(t.Allows("10.0.0.1", t0 + i * 10ms)) << i;
    t.RecordFailure("10.0.0.1", t0 + i * 10ms);
  }
  EXPECT_FALSE(t.Allows("10.0.0.1", t0 + 90ms));
  EXPECT_FALSE(t.Allows("10.0.0.1", t0 + 999ms));
  EXPECT_TRUE(t.Allows("10.0.0.2", t0 + 90ms)) << "another address is not affected";
  // The first failure leaves the window at t0 + 1 s: one more try, and no more until the second does.
  EXPECT_TRUE(t.Allows("10.0.0.1", t0 + 1000ms));
  t.RecordFailure("10.0.0.1", t0 + 1000ms);
  EXPECT_FALSE(t.Allows("10.0.0.1", t0 + 1009ms));
  EXPECT_TRUE(t.Allows("10.0.0.1", t0 + 1010ms));
}

TEST(HandshakeThrottle, AFloodGetsTenTriesASecond) {
  // One wrong MAC every 0.5 ms for 10 s (about the 1,844 a second the issue measured, and then
  // some): exactly 10 tries in each second.
  HandshakeThrottle t;
  const Clock::time_point t0{};
  std::vector<int> tries_per_second(10, 0);
  for (int k = 0; k < 20000; ++k) {
    const Clock::time_point now = t0 + k * 500us;
    if (!t.Allows("192.168.7.9", now)) continue;
    t.RecordFailure("192.168.7.9", now);
    ++tries_per_second[static_cast<size_t>(k / 2000)];
  }
  EXPECT_EQ(tries_per_second, std::vector<int>(10, 10));
}

TEST(HandshakeThrottle, MemoryIsBoundedByMaxAddresses) {
  HandshakeThrottleOptions o;
  o.max_failures = 2;
  o.max_addresses = 3;
  HandshakeThrottle t(o);
  const Clock::time_point t0{};
  for (int a = 0; a < 5; ++a) {
    const std::string address = "10.0.0." + std::to_string(a);
    t.RecordFailure(address, t0 + a * 1ms);
    t.RecordFailure(address, t0 + a * 1ms);
    EXPECT_LE(t.tracked_addresses(), 3u);
  }
  EXPECT_EQ(t.tracked_addresses(), 3u);
  // The two oldest were forgotten to make room; the three newest are still refused.
  EXPECT_TRUE(t.Allows("10.0.0.0", t0 + 5ms));
  EXPECT_TRUE(t.Allows("10.0.0.1", t0 + 5ms));
  for (int a = 2; a < 5; ++a) EXPECT_FALSE(t.Allows("10.0.0." + std::to_string(a), t0 + 5ms)) << a;
  // Addresses whose failures have all left the window are dropped when next looked at.
  EXPECT_TRUE(t.Allows("10.0.0.2", t0 + 2s));
  EXPECT_EQ(t.tracked_addresses(), 2u);
}

TEST(HandshakeThrottle, OptionsValidateByName) {
  HandshakeThrottleOptions o;
  o.Validate();
  o.max_failures = 0;
  try {
    HandshakeThrottle t(o);
    FAIL() << "max_failures = 0 accepted";
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(), "handshake_throttle.max_failures = 0: must be in [1, 1000]");
  }
  o = {};
  o.window = 50ms;
  EXPECT_THROW(o.Validate(), wf::InputError);
  o = {};
  o.max_addresses = 0;
  EXPECT_THROW(o.Validate(), wf::InputError);
}

}  // namespace
}  // namespace belt_model::protocol
