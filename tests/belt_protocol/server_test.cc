// The belt server and its network client over loopback (127.0.0.1, ephemeral ports only): round trip,
// the heartbeat watchdog, dropped connections, malformed input, authentication, a second client.
//
// No test sleeps a fixed time and then checks; each waits (bounded, 5 s) for the event it expects and
// then checks the server's own timestamps, so a loaded machine makes them slower, not flaky.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <mutex>
#include <sstream>
#include <thread>

#include "belt_model/belt_auth.h"
#include "belt_model/belt_server.h"
#include "belt_model/network_belt.h"
#include "common/error.h"

namespace belt_model {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using protocol::ErrorCode;

constexpr auto kWaitBound = 5s;

// Records every Apply with its time; thread-safe because the server applies on its own thread.
class RecordingDriver : public MotorDriver {
 public:
  struct Entry {
    Clock::time_point at;
    std::vector<MotorState> states;
  };
  explicit RecordingDriver(int motor_count) : motor_count_(motor_count) {}
  int motor_count() const override { return motor_count_; }
  std::string name() const override { return "recording driver"; }
  std::vector<Entry> entries() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return entries_;
  }
  // The first all-off entry at or after `after`, waiting up to kWaitBound for it.
  std::optional<Entry> WaitForOff(Clock::time_point after) const {
    const auto give_up = Clock::now() + kWaitBound;
    while (Clock::now() < give_up) {
      for (const Entry& e : entries()) {
        const bool off = std::all_of(e.states.begin(), e.states.end(),
                                     [](const MotorState& s) { return s.intensity == 0.0; });
        if (off && e.at >= after) return e;
      }
      std::this_thread::sleep_for(2ms);
    }
    return std::nullopt;
  }
  std::vector<MotorState> last() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return entries_.empty() ? std::vector<MotorState>() : entries_.back().states;
  }

 private:
  void DoApply(const std::vector<MotorState>& states) override {
    std::lock_guard<std::mutex> lock(mutex_);
    entries_.push_back({Clock::now(), states});
  }
  int motor_count_;
  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
};

template <typename Pred>
bool WaitUntil(Pred pred) {
  const auto give_up = Clock::now() + kWaitBound;
  while (Clock::now() < give_up) {
    if (pred()) return true;
    std::this_thread::sleep_for(2ms);
  }
  return pred();
}

// A server on 127.0.0.1:<ephemeral> running on its own thread for the test's lifetime.
class ServerFixture {
 public:
  explicit ServerFixture(BeltServerOptions options = {}, int motors = 6) : driver_(motors) {
    options.listen = "127.0.0.1:0";
    server_ = std::make_unique<BeltServer>(options, driver_, log_);
    thread_ = std::thread([this] { server_->Run(); });
  }
  ~ServerFixture() { StopAndJoin(); }
  void StopAndJoin() {
    if (!thread_.joinable()) return;
    server_->Stop();
    thread_.join();
  }
  BeltServer& server() { return *server_; }
  RecordingDriver& driver() { return driver_; }
  uint16_t port() const { return server_->endpoint().port; }
  NetworkBeltOptions ClientOptions(std::string secret = "") const {
    NetworkBeltOptions o;
    o.server = "127.0.0.1:" + std::to_string(port());
    o.secret = std::move(secret);
    return o;
  }
  // Only after StopAndJoin(): the log is written by the server thread.
  std::string log() const { return log_.str(); }

 private:
  RecordingDriver driver_;
  std::ostringstream log_;
  std::unique_ptr<BeltServer> server_;
  std::thread thread_;
};

// A client that writes raw bytes, to send what NetworkBelt never would.
class RawClient {
 public:
  explicit RawClient(uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    WF_DEMAND(::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0);
  }
  ~RawClient() { Close(); }
  void Close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  void Write(const std::vector<uint8_t>& bytes) {
    ASSERT_EQ(::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL), static_cast<ssize_t>(bytes.size()));
  }
  void Send(uint32_t sequence, const protocol::Payload& payload) {
    Write(protocol::EncodeFrame({sequence, payload}));
  }
  // The next frame from the server, or nullopt when it closed the connection or 5 s passed.
  std::optional<protocol::Message> Read() {
    const auto give_up = Clock::now() + kWaitBound;
    while (Clock::now() < give_up) {
      const protocol::DecodeResult r = reader_.Next();
      if (r.status == protocol::DecodeResult::Status::kMessage) return r.message;
      if (r.status == protocol::DecodeResult::Status::kError) return std::nullopt;
      pollfd pfd{fd_, POLLIN, 0};
      if (::poll(&pfd, 1, 50) <= 0) continue;
      uint8_t buf[512];
      const ssize_t n = ::recv(fd_, buf, sizeof(buf), 0);
      if (n <= 0) return std::nullopt;
      reader_.Append({buf, static_cast<size_t>(n)});
    }
    return std::nullopt;
  }
  protocol::Error ReadError() {
    std::optional<protocol::Message> m = Read();
    if (!m || !std::holds_alternative<protocol::Error>(m->payload)) {
      ADD_FAILURE() << "expected an Error frame";
      return {};
    }
    return std::get<protocol::Error>(m->payload);
  }
  void ExpectAck(uint32_t sequence) {
    std::optional<protocol::Message> m = Read();
    ASSERT_TRUE(m.has_value()) << "no reply";
    const auto* ack = std::get_if<protocol::Ack>(&m->payload);
    ASSERT_NE(ack, nullptr) << "expected an Ack";
    EXPECT_EQ(ack->acked_sequence, sequence);
  }
  // Hello and challenge of a server without a secret.
  protocol::Challenge Handshake() {
    Send(1, protocol::Hello{});
    std::optional<protocol::Message> m = Read();
    WF_DEMAND(m && std::holds_alternative<protocol::Challenge>(m->payload));
    return std::get<protocol::Challenge>(m->payload);
  }
  bool ClosedByServer() {
    pollfd pfd{fd_, POLLIN, 0};
    if (::poll(&pfd, 1, static_cast<int>(std::chrono::milliseconds(kWaitBound).count())) <= 0) {
      return false;
    }
    uint8_t b;
    return ::recv(fd_, &b, 1, 0) == 0;
  }

 private:
  int fd_ = -1;
  protocol::FrameReader reader_;
};

BeltCommand Cue(std::vector<double> intensities) {
  BeltCommand c{BeltCommand::Kind::kCue, {}};
  for (double v : intensities) c.motors.push_back({v, Pulse::kSteady});
  return c;
}

// Recomputes a frame's CRC-32 after a test edited its bytes.
void FixCrc(std::vector<uint8_t>& frame) {
  const size_t body = frame.size() - protocol::kTrailerBytes;
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < body; ++i) {
    crc ^= frame[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  crc = ~crc;
  for (int i = 0; i < 4; ++i) frame[body + i] = static_cast<uint8_t>(crc >> (8 * i));
}

bool AllOff(const std::vector<MotorState>& states) {
  return !states.empty() && std::all_of(states.begin(), states.end(),
                                        [](const MotorState& s) { return s.intensity == 0.0; });
}

TEST(BeltServer, RoundTripOverLoopback) {
  ServerFixture f;
  NetworkBelt belt(f.ClientOptions());
  EXPECT_EQ(belt.motor_count(), 6);
  EXPECT_EQ(belt.heartbeat_timeout(), 400ms);
  EXPECT_FALSE(belt.authenticated());

  const BeltCommand cue{BeltCommand::Kind::kCue,
                        {{0, Pulse::kSteady}, {0.25, Pulse::kSlow}, {1.0, Pulse::kFast},
                         {0.5, Pulse::kDoubleTap}, {0, Pulse::kSteady}, {0.0625, Pulse::kSteady}}};
  belt.Send(cue, 0ns);  // the Ack has arrived, so the driver has applied it
  EXPECT_EQ(f.driver().last(), cue.motors);
  belt.Heartbeat(0ns);
  belt.Send({BeltCommand::Kind::kStop, {}}, 0ns);
  EXPECT_EQ(f.driver().last(), std::vector<MotorState>(6, {1.0, Pulse::kDoubleTap}));
  belt.AllOff();
  EXPECT_TRUE(AllOff(f.driver().last()));
  EXPECT_EQ(f.server().stats().last_off_reason, OffReason::kAllOffMessage);
  EXPECT_EQ(f.server().stats().commands_applied, 2);
  // The client's own checks (Belt::Send) stop a wrong-sized command before the wire.
  EXPECT_THROW(belt.Send(Cue({1, 1}), 0ns), wf::InputError);
}

TEST(BeltServer, LostHeartbeatTurnsMotorsOffAfterTheTimeoutAndWithin500ms) {
  BeltServerOptions o;
  o.heartbeat_timeout = 200ms;
  ServerFixture f(o);
  NetworkBelt belt(f.ClientOptions());
  belt.Send(Cue({0, 0, 1, 1, 0, 0}), 0ns);
  const Clock::time_point sent = Clock::now();
  // The client goes quiet here.
  const std::optional<RecordingDriver::Entry> off = f.driver().WaitForOff(sent);
  ASSERT_TRUE(off.has_value()) << "motors still on " << kWaitBound.count() << " s after the last frame";
  const BeltServerStats stats = f.server().stats();
  EXPECT_EQ(stats.last_off_reason, OffReason::kHeartbeatLost);
  const auto silence = std::chrono::duration_cast<std::chrono::milliseconds>(
      off->at - stats.last_valid_frame_at);
  ::testing::Test::RecordProperty("silence_ms", static_cast<int>(silence.count()));
  EXPECT_GE(silence, 200ms);
  EXPECT_LE(silence, 500ms);
  // The client learns why at its next call.
  try {
    belt.Heartbeat(0ns);
    FAIL() << "heartbeat after a lost session succeeded";
  } catch (const BeltProtocolError& e) {
    EXPECT_EQ(e.code(), ErrorCode::kHeartbeatLost) << e.what();
    EXPECT_NE(std::string(e.what()).find("heartbeat_lost"), std::string::npos) << e.what();
  }
}

TEST(BeltServer, HeartbeatsKeepTheCueAlive) {
  BeltServerOptions o;
  o.heartbeat_timeout = 450ms;
  ServerFixture f(o);
  NetworkBelt belt(f.ClientOptions());
  belt.Send(Cue({0, 0, 1, 1, 0, 0}), 0ns);
  // Beat every 10 ms for three heartbeat timeouts. The widest window in which the server can have
  // heard nothing is from sending one beat to receiving the ack of the next; measure it, so that a
  // machine too starved to keep the beat is told apart from a server that cuts a live client.
  Clock::time_point previous_send = Clock::now();
  Clock::duration widest_window{0};
  std::string lost;
  const auto end = Clock::now() + 3 * o.heartbeat_timeout;
  while (Clock::now() < end && lost.empty()) {
    std::this_thread::sleep_for(10ms);
    const Clock::time_point send = Clock::now();
    try {
      belt.Heartbeat(0ns);
    } catch (const BeltProtocolError& e) {
      lost = e.what();
    }
    widest_window = std::max(widest_window, Clock::now() - previous_send);
    previous_send = send;
  }
  if (widest_window >= o.heartbeat_timeout) {
    GTEST_SKIP() << "this machine starved the client for "
                 << std::chrono::duration_cast<std::chrono::milliseconds>(widest_window).count()
                 << " ms: cannot judge the watchdog here";
  }
  EXPECT_TRUE(lost.empty()) << lost;
  EXPECT_FALSE(AllOff(f.driver().last()));
  EXPECT_EQ(f.server().stats().last_off_reason, OffReason::kNone);
}

TEST(BeltServer, DroppedConnectionTurnsMotorsOff) {
  ServerFixture f;
  RawClient c(f.port());
  c.Handshake();
  c.Send(2, protocol::Command{Cue({1, 0, 0, 0, 0, 1})});
  c.ExpectAck(2);
  ASSERT_FALSE(AllOff(f.driver().last()));
  const Clock::time_point closed = Clock::now();
  c.Close();
  const std::optional<RecordingDriver::Entry> off = f.driver().WaitForOff(closed);
  ASSERT_TRUE(off.has_value());
  EXPECT_LE(off->at - closed, 500ms);
  EXPECT_EQ(f.server().stats().last_off_reason, OffReason::kDisconnected);
}

TEST(BeltServer, MalformedInputGetsAnErrorReplyAndTheServerKeepsServing) {
  ServerFixture f;
  {
    RawClient c(f.port());
    c.Handshake();
    c.Send(2, protocol::Command{Cue({1, 1, 1, 1, 1, 1})});
    c.ExpectAck(2);

    // Out of range on the wire (intensity 1.0001), in a frame that is otherwise sound.
    std::vector<uint8_t> bad = protocol::EncodeFrame({3, protocol::Command{Cue({1})}});
    bad[protocol::kHeaderBytes + 2] = 0x11;  // 10001 = 0x2711
    bad[protocol::kHeaderBytes + 3] = 0x27;
    FixCrc(bad);  // so that the decoder gets as far as the range check
    c.Write(bad);
    protocol::Error e = c.ReadError();
    EXPECT_EQ(e.code, ErrorCode::kOutOfRange) << e.text;
    EXPECT_EQ(e.rejected_sequence, 3u);
    EXPECT_NE(e.text.find("intensity"), std::string::npos) << e.text;
    EXPECT_TRUE(AllOff(f.driver().last())) << "a rejected frame must not leave the old cue running";
    EXPECT_EQ(f.server().stats().last_off_reason, OffReason::kRejectedFrame);

    // A command for the wrong number of motors.
    c.Send(4, protocol::Command{Cue({1, 1, 1, 1, 1})});
    e = c.ReadError();
    EXPECT_EQ(e.code, ErrorCode::kOutOfRange);
    EXPECT_NE(e.text.find("the belt has 6"), std::string::npos) << e.text;

    // A frame only the server may send.
    c.Send(5, protocol::Ack{1});
    EXPECT_EQ(c.ReadError().code, ErrorCode::kUnexpectedMessage);

    // The same connection still serves.
    c.Send(6, protocol::Heartbeat{});
    c.ExpectAck(6);

    // Garbage breaks the stream: error reply, then the server hangs up.
    c.Write({'G', 'E', 'T', ' ', '/', ' ', 'H', 'T', 'T', 'P'});
    EXPECT_EQ(c.ReadError().code, ErrorCode::kBadMagic);
    EXPECT_TRUE(c.ClosedByServer());
  }
  {
    // Oversized: refused from the header alone.
    RawClient c(f.port());
    c.Handshake();
    std::vector<uint8_t> header = protocol::EncodeFrame({2, protocol::Heartbeat{}});
    header.resize(protocol::kHeaderBytes);
    header[10] = 0xFF;
    header[11] = 0x7F;
    c.Write(header);
    EXPECT_EQ(c.ReadError().code, ErrorCode::kOversized);
    EXPECT_TRUE(c.ClosedByServer());
  }
  {
    RawClient c(f.port());
    c.Handshake();
    std::vector<uint8_t> beat = protocol::EncodeFrame({2, protocol::Heartbeat{}});
    beat.back() ^= 1;
    c.Write(beat);
    EXPECT_EQ(c.ReadError().code, ErrorCode::kBadChecksum);
    EXPECT_TRUE(c.ClosedByServer());
  }
  {
    // A command before hello.
    RawClient c(f.port());
    c.Send(1, protocol::Command{Cue({1, 1, 1, 1, 1, 1})});
    EXPECT_EQ(c.ReadError().code, ErrorCode::kNotAuthenticated);
    EXPECT_TRUE(c.ClosedByServer());
  }
  // And a well-behaved client is served afterwards.
  NetworkBelt belt(f.ClientOptions());
  belt.Send(Cue({0, 0, 0.5, 0.5, 0, 0}), 0ns);
  EXPECT_DOUBLE_EQ(f.driver().last()[2].intensity, 0.5);
  EXPECT_GE(f.server().stats().errors_sent, 7);
  f.StopAndJoin();
  const std::string log = f.log();
  for (const char* code : {"out_of_range", "bad_magic", "oversized", "bad_checksum", "not_authenticated"}) {
    EXPECT_NE(log.find(code), std::string::npos) << code << " not logged:\n" << log;
  }
}

TEST(BeltServer, WrongSecretIsRefusedAndTheRightOneAccepted) {
  BeltServerOptions o;
  o.secret = "the-belt-secret-0123456789";
  ServerFixture f(o);
  try {
    NetworkBelt belt(f.ClientOptions("not-the-belt-secret-000"));
    FAIL() << "a wrong secret was accepted";
  } catch (const BeltProtocolError& e) {
    EXPECT_EQ(e.code(), ErrorCode::kAuthFailed) << e.what();
    EXPECT_NE(std::string(e.what()).find("wrong secret"), std::string::npos) << e.what();
  }
  EXPECT_THROW(NetworkBelt belt(f.ClientOptions()), wf::InputError);  // no secret at all
  {
    // Skipping authentication does not work either.
    RawClient c(f.port());
    EXPECT_TRUE(c.Handshake().auth_required);
    c.Send(2, protocol::Command{Cue({1, 1, 1, 1, 1, 1})});
    EXPECT_EQ(c.ReadError().code, ErrorCode::kNotAuthenticated);
  }
  EXPECT_EQ(f.server().stats().auth_failures, 1);
  EXPECT_EQ(f.server().stats().commands_applied, 0);
  for (const auto& e : f.driver().entries()) EXPECT_TRUE(AllOff(e.states));

  NetworkBelt belt(f.ClientOptions(o.secret));
  EXPECT_TRUE(belt.authenticated());
  belt.Send(Cue({1, 0, 0, 0, 0, 0}), 0ns);
  EXPECT_EQ(f.driver().last()[0].intensity, 1.0);
}

TEST(BeltServer, NonLoopbackAddressRequiresASecret) {
  BeltServerOptions o;
  o.listen = "0.0.0.0:0";
  try {
    o.Validate();
    FAIL() << "non-loopback listen without a secret was accepted";
  } catch (const wf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("shared secret is required"), std::string::npos) << e.what();
  }
  RecordingDriver driver(6);
  std::ostringstream log;
  EXPECT_THROW(BeltServer(o, driver, log), wf::InputError);
  o.listen = "192.168.7.2:5710";
  EXPECT_THROW(o.Validate(), wf::InputError);
  o.secret = "short";
  EXPECT_THROW(o.Validate(), wf::InputError);
  o.secret = "long-enough-secret-1234";
  o.Validate();  // would bind there; not done in a test, which stays on 127.0.0.1
  o.listen = "127.0.0.1:0";
  o.heartbeat_timeout = 500ms;  // leaves no margin for the 500 ms rule
  EXPECT_THROW(o.Validate(), wf::InputError);
}

TEST(BeltServer, SecondClientIsRefusedAsBusyAndTheFirstKeepsTheBelt) {
  ServerFixture f;
  NetworkBelt first(f.ClientOptions());
  try {
    NetworkBelt second(f.ClientOptions());
    FAIL() << "second client accepted";
  } catch (const BeltProtocolError& e) {
    EXPECT_EQ(e.code(), ErrorCode::kBusy) << e.what();
  }
  first.Send(Cue({0, 1, 0, 0, 0, 0}), 0ns);
  EXPECT_EQ(f.driver().last()[1].intensity, 1.0);
  EXPECT_EQ(f.server().stats().clients_refused_busy, 1);
}

TEST(BeltServer, StopTurnsMotorsOff) {
  ServerFixture f;
  NetworkBelt belt(f.ClientOptions());
  belt.Send(Cue({1, 1, 1, 1, 1, 1}), 0ns);
  f.StopAndJoin();
  EXPECT_TRUE(AllOff(f.driver().last()));
  EXPECT_EQ(f.server().stats().last_off_reason, OffReason::kShutdown);
}

TEST(BeltServer, SilentConnectionIsDroppedAfter200msAndTheRealClientGetsTheBelt) {
  EXPECT_EQ(BeltServerOptions{}.handshake_timeout, 200ms);
  ServerFixture f;
  const Clock::time_point connected = Clock::now();
  RawClient silent(f.port());  // connects and says nothing
  ASSERT_TRUE(WaitUntil([&] { return f.server().stats().connections_accepted == 1; }));
  const protocol::Error e = silent.ReadError();
  const auto held = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - connected);
  ::testing::Test::RecordProperty("silent_connection_held_ms", static_cast<int>(held.count()));
  EXPECT_EQ(e.code, ErrorCode::kHandshakeTimeout) << e.text;
  EXPECT_EQ(e.text, "handshake not finished within 200 ms");
  EXPECT_TRUE(silent.ClosedByServer());
  EXPECT_GE(held, 200ms);
  // Well short of the 2 s the belt used to be held for (the bound leaves room for a loaded machine).
  EXPECT_LT(held, 1000ms);
  // The real client connects right after and is served: no busy, no wait.
  NetworkBelt belt(f.ClientOptions());
  belt.Send(Cue({0, 0, 1, 1, 0, 0}), 0ns);
  EXPECT_EQ(f.driver().last()[2].intensity, 1.0);
  const BeltServerStats stats = f.server().stats();
  EXPECT_EQ(stats.clients_refused_busy, 0);
  EXPECT_EQ(stats.handshake_failures, 1);
  EXPECT_EQ(stats.connections_accepted, 2);
}

TEST(BeltServer, WrongMacsFromOneAddressAreRefusedWithoutHandshakeWorkAfterTen) {
  BeltServerOptions o;
  o.secret = "the-belt-secret-0123456789";
  ServerFixture f(o);
  // Wrong MACs as fast as the client can send them, until the server refuses one.
  int wrong_macs = 0;
  std::optional<protocol::Message> refusal;
  for (int attempt = 0; attempt < 200 && !refusal; ++attempt) {
    RawClient c(f.port());
    c.Send(1, protocol::Hello{});
    std::optional<protocol::Message> reply = c.Read();
    ASSERT_TRUE(reply.has_value()) << "attempt " << attempt;
    if (std::holds_alternative<protocol::Error>(reply->payload)) {
      refusal = reply;
      EXPECT_TRUE(c.ClosedByServer());
      break;
    }
    ASSERT_TRUE(std::holds_alternative<protocol::Challenge>(reply->payload));
    c.Send(2, protocol::Auth{});
    EXPECT_EQ(c.ReadError().code, ErrorCode::kAuthFailed);
    ++wrong_macs;
  }
  ASSERT_TRUE(refusal.has_value()) << wrong_macs << " wrong MACs and never refused";
  const auto& e = std::get<protocol::Error>(refusal->payload);
  EXPECT_EQ(e.code, ErrorCode::kTooManyAttempts) << e.text;
  // At least 10 (exactly 10 unless this machine took over a second for them), and the refused
  // connection got no Challenge: no nonce was drawn and no MAC computed for it.
  EXPECT_GE(wrong_macs, 10);
  BeltServerStats stats = f.server().stats();
  EXPECT_EQ(stats.auth_failures, wrong_macs);
  EXPECT_EQ(stats.handshake_failures, wrong_macs);
  EXPECT_EQ(stats.handshakes_throttled, 1);
  EXPECT_EQ(stats.connections_accepted, wrong_macs);

  // The right secret from the same address is refused too until the window has passed, then served.
  ASSERT_TRUE(WaitUntil([&] {
    try {
      NetworkBelt belt(f.ClientOptions(o.secret));
      belt.Send(Cue({1, 0, 0, 0, 0, 0}), 0ns);
      return true;
    } catch (const BeltProtocolError& refused) {
      EXPECT_EQ(refused.code(), ErrorCode::kTooManyAttempts) << refused.what();
      return false;
    }
  }));
  EXPECT_EQ(f.server().stats().commands_applied, 1);
  f.StopAndJoin();
  EXPECT_NE(f.log().find("refused: too_many_attempts: 10 failed handshakes from 127.0.0.1 within 1000 ms"),
            std::string::npos)
      << f.log();
}

TEST(BeltServer, HandshakeOptionsValidate) {
  BeltServerOptions o;
  o.handshake_timeout = 49ms;
  try {
    o.Validate();
    FAIL() << "handshake_timeout 49 ms accepted";
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(), "belt_server.handshake_timeout = 49 ms: must be in [50, 1000]");
  }
  o.handshake_timeout = 1001ms;
  EXPECT_THROW(o.Validate(), wf::InputError);
  o.handshake_timeout = 1000ms;
  o.Validate();
  o.handshake_throttle.max_failures = 0;
  EXPECT_THROW(o.Validate(), wf::InputError);
}

TEST(NetworkBelt, NoServerIsAClearEnvironmentError) {
  // Bind a port, then close it, so nothing listens there.
  uint16_t port = 0;
  {
    RecordingDriver driver(6);
    std::ostringstream log;
    BeltServerOptions o;
    o.listen = "127.0.0.1:0";
    BeltServer s(o, driver, log);
    port = s.endpoint().port;
  }
  NetworkBeltOptions o;
  o.server = "127.0.0.1:" + std::to_string(port);
  try {
    NetworkBelt belt(o);
    FAIL() << "connected to nothing";
  } catch (const wf::EnvironmentError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot connect"), std::string::npos) << e.what();
  }
  o.reply_timeout = 0ms;
  EXPECT_THROW(o.Validate(), wf::InputError);
}

}  // namespace
}  // namespace belt_model
