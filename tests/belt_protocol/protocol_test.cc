// The belt wire protocol's encoder and strict decoder: every message type round-trips; every kind of
// malformed input is rejected with its own error code and never read past its end.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "belt_model/belt_protocol.h"
#include "common/error.h"

namespace belt_model::protocol {
namespace {

// Bitwise CRC-32 (reflected, polynomial 0xEDB88320), written independently of zlib so the tests also
// check that the frames use the standard CRC-32 that docs/belt_protocol.md names.
uint32_t ReferenceCrc32(std::span<const uint8_t> bytes) {
  uint32_t crc = 0xFFFFFFFFu;
  for (uint8_t b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

// A frame with an arbitrary header and payload and a correct CRC.
std::vector<uint8_t> RawFrame(uint8_t type, uint32_t sequence, const std::vector<uint8_t>& payload,
                              uint8_t version = kVersion) {
  std::vector<uint8_t> f = {'W', 'F', 'B', 'T', version, type};
  for (int i = 0; i < 4; ++i) f.push_back(static_cast<uint8_t>(sequence >> (8 * i)));
  f.push_back(static_cast<uint8_t>(payload.size()));
  f.push_back(static_cast<uint8_t>(payload.size() >> 8));
  f.insert(f.end(), payload.begin(), payload.end());
  const uint32_t crc = ReferenceCrc32(f);
  for (int i = 0; i < 4; ++i) f.push_back(static_cast<uint8_t>(crc >> (8 * i)));
  return f;
}

std::vector<Message> EveryMessageType() {
  Hello hello;
  for (size_t i = 0; i < kNonceBytes; ++i) hello.client_nonce[i] = static_cast<uint8_t>(i * 7 + 1);
  Challenge challenge;
  challenge.motor_count = 6;
  challenge.auth_required = true;
  challenge.heartbeat_timeout_ms = 400;
  for (size_t i = 0; i < kNonceBytes; ++i) challenge.server_nonce[i] = static_cast<uint8_t>(255 - i);
  Auth auth;
  for (size_t i = 0; i < kMacBytes; ++i) auth.mac[i] = static_cast<uint8_t>(i * 13);
  BeltCommand cue{BeltCommand::Kind::kCue,
                  {{0.0, Pulse::kSteady}, {0.25, Pulse::kSlow}, {0.5, Pulse::kFast},
                   {0.75, Pulse::kDoubleTap}, {1.0, Pulse::kSteady}, {0.1234, Pulse::kSlow}}};
  BeltCommand stop{BeltCommand::Kind::kStop, {}};
  BeltCommand turn{BeltCommand::Kind::kTurnAround, {}};
  BeltCommand off{BeltCommand::Kind::kOff, {}};
  BeltCommand max_cue{BeltCommand::Kind::kCue, std::vector<MotorState>(kMaxMotors, {1.0, Pulse::kFast})};
  return {
      {1, hello},
      {2, challenge},
      {3, auth},
      {4, Command{cue}},
      {5, Command{stop}},
      {6, Command{turn}},
      {7, Command{off}},
      {8, Command{max_cue}},
      {9, AllOff{}},
      {10, Heartbeat{}},
      {0xFFFFFFFFu, Ack{0x01020304u}},
      {12, Error{ErrorCode::kOutOfRange, 44, "motors[2].intensity = 1.5: must be in [0, 1]"}},
      {13, Error{ErrorCode::kBusy, 0, std::string(kMaxErrorTextBytes, 'x')}},
  };
}

TEST(BeltProtocol, CrcIsStandardCrc32) {
  const std::string check = "123456789";
  EXPECT_EQ(ReferenceCrc32({reinterpret_cast<const uint8_t*>(check.data()), check.size()}),
            0xCBF43926u);
  const std::vector<uint8_t> frame = EncodeFrame({1, Heartbeat{}});
  EXPECT_EQ(frame, RawFrame(static_cast<uint8_t>(MessageType::kHeartbeat), 1, {}));
}

TEST(BeltProtocol, EveryMessageTypeRoundTrips) {
  for (const Message& m : EveryMessageType()) {
    SCOPED_TRACE("type " + std::to_string(static_cast<int>(TypeOf(m.payload))));
    const std::vector<uint8_t> bytes = EncodeFrame(m);
    ASSERT_LE(bytes.size(), kMaxFrameBytes);
    const DecodeResult r = DecodeFrame(bytes);
    ASSERT_EQ(r.status, DecodeResult::Status::kMessage) << r.detail;
    EXPECT_EQ(r.consumed, bytes.size());
    EXPECT_EQ(r.message, m);
  }
}

TEST(BeltProtocol, IntensitiesAreQuantisedToOneTenThousandth) {
  BeltCommand c{BeltCommand::Kind::kCue, {{0.33333, Pulse::kSteady}, {0.99996, Pulse::kSteady}}};
  const DecodeResult r = DecodeFrame(EncodeFrame({1, Command{c}}));
  ASSERT_EQ(r.status, DecodeResult::Status::kMessage);
  const auto& got = std::get<Command>(r.message.payload).command.motors;
  EXPECT_DOUBLE_EQ(got[0].intensity, 0.3333);
  EXPECT_DOUBLE_EQ(got[1].intensity, 1.0);
}

TEST(BeltProtocol, ReaderReassemblesFramesSplitAtEveryByte) {
  std::vector<uint8_t> stream;
  const std::vector<Message> messages = EveryMessageType();
  for (const Message& m : messages) {
    const std::vector<uint8_t> f = EncodeFrame(m);
    stream.insert(stream.end(), f.begin(), f.end());
  }
  for (size_t chunk : {size_t{1}, size_t{2}, size_t{5}, size_t{13}, size_t{64}, stream.size()}) {
    FrameReader reader;
    std::vector<Message> got;
    for (size_t pos = 0; pos < stream.size(); pos += chunk) {
      reader.Append(std::span<const uint8_t>(stream).subspan(pos, std::min(chunk, stream.size() - pos)));
      for (DecodeResult r = reader.Next(); r.status != DecodeResult::Status::kNeedMore; r = reader.Next()) {
        ASSERT_EQ(r.status, DecodeResult::Status::kMessage) << r.detail;
        got.push_back(r.message);
      }
    }
    EXPECT_EQ(got, messages) << "chunk " << chunk;
    EXPECT_EQ(reader.AtEndOfStream().status, DecodeResult::Status::kNeedMore);
  }
}

TEST(BeltProtocol, EveryStrictPrefixNeedsMoreAndEndOfStreamIsTruncated) {
  const std::vector<uint8_t> f = EncodeFrame(EveryMessageType()[3]);
  for (size_t n = 0; n < f.size(); ++n) {
    // A copy of exactly n bytes, so that AddressSanitizer would catch a read past the prefix.
    const std::vector<uint8_t> prefix(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_EQ(DecodeFrame(prefix).status, DecodeResult::Status::kNeedMore) << n;
  }
  FrameReader reader;
  reader.Append(std::span<const uint8_t>(f).first(f.size() - 1));
  EXPECT_EQ(reader.Next().status, DecodeResult::Status::kNeedMore);
  const DecodeResult end = reader.AtEndOfStream();
  ASSERT_EQ(end.status, DecodeResult::Status::kError);
  EXPECT_EQ(end.error, ErrorCode::kTruncated);
}

struct Rejection {
  const char* what;
  std::vector<uint8_t> bytes;
  ErrorCode code;
  bool in_step;
};

std::vector<Rejection> Rejections() {
  std::vector<Rejection> out;
  const std::vector<uint8_t> good = EncodeFrame({77, Heartbeat{}});
  auto cmd = [](uint8_t kind, std::vector<std::array<uint8_t, 3>> motors) {
    std::vector<uint8_t> p = {kind, static_cast<uint8_t>(motors.size())};
    for (const auto& m : motors) p.insert(p.end(), m.begin(), m.end());
    return RawFrame(static_cast<uint8_t>(MessageType::kCommand), 3, p);
  };
  {
    std::vector<uint8_t> b = good;
    b[0] = 'X';
    out.push_back({"bad magic", b, ErrorCode::kBadMagic, false});
  }
  out.push_back({"garbage text", {'G', 'E', 'T', ' ', '/'}, ErrorCode::kBadMagic, false});
  out.push_back({"one wrong byte", {'W', 'F', 'X'}, ErrorCode::kBadMagic, false});
  out.push_back({"version 2", RawFrame(6, 1, {}, 2), ErrorCode::kUnsupportedVersion, false});
  out.push_back({"version 0", RawFrame(6, 1, {}, 0), ErrorCode::kUnsupportedVersion, false});
  {
    // Only the header: an oversized length is refused before the payload arrives.
    std::vector<uint8_t> b(good.begin(), good.begin() + kHeaderBytes);
    b[10] = 0x01;
    b[11] = 0x01;  // 257
    out.push_back({"oversized 257", b, ErrorCode::kOversized, false});
    b[10] = 0xFF;
    b[11] = 0xFF;
    out.push_back({"oversized 65535", b, ErrorCode::kOversized, false});
  }
  {
    std::vector<uint8_t> b = EncodeFrame({9, Ack{1234}});
    b[kHeaderBytes + 1] ^= 0x10;
    out.push_back({"flipped payload bit", b, ErrorCode::kBadChecksum, false});
    std::vector<uint8_t> c = good;
    c.back() ^= 0x80;
    out.push_back({"flipped crc bit", c, ErrorCode::kBadChecksum, false});
    std::vector<uint8_t> d = good;
    d[6] ^= 0x01;  // sequence
    out.push_back({"flipped sequence bit", d, ErrorCode::kBadChecksum, false});
  }
  out.push_back({"type 0", RawFrame(0, 3, {}), ErrorCode::kUnknownType, true});
  out.push_back({"type 9", RawFrame(9, 3, {1, 2, 3}), ErrorCode::kUnknownType, true});
  out.push_back({"type 255", RawFrame(255, 3, {}), ErrorCode::kUnknownType, true});
  out.push_back({"heartbeat with payload", RawFrame(6, 3, {0}), ErrorCode::kBadPayload, true});
  out.push_back({"short hello", RawFrame(1, 3, std::vector<uint8_t>(16, 0)), ErrorCode::kBadPayload, true});
  out.push_back({"short ack", RawFrame(7, 3, {1, 2, 3}), ErrorCode::kBadPayload, true});
  out.push_back({"long auth", RawFrame(3, 3, std::vector<uint8_t>(33, 0)), ErrorCode::kBadPayload, true});
  out.push_back({"intensity 1.0001", cmd(0, {{0x11, 0x27, 0}}), ErrorCode::kOutOfRange, true});
  out.push_back({"intensity 6.5535", cmd(0, {{0xFF, 0xFF, 0}}), ErrorCode::kOutOfRange, true});
  out.push_back({"pulse 4", cmd(0, {{0x10, 0x27, 4}}), ErrorCode::kOutOfRange, true});
  out.push_back({"kind 4", cmd(4, {}), ErrorCode::kOutOfRange, true});
  out.push_back({"cue without motors", cmd(0, {}), ErrorCode::kOutOfRange, true});
  out.push_back({"17 motors", cmd(0, std::vector<std::array<uint8_t, 3>>(17, {0, 0, 0})),
                 ErrorCode::kOutOfRange, true});
  {
    std::vector<uint8_t> p = {0, 2, 0, 0, 0};  // says 2 motors, carries 1
    out.push_back({"command count mismatch", RawFrame(4, 3, p), ErrorCode::kBadPayload, true});
  }
  out.push_back({"command head cut", RawFrame(4, 3, {0}), ErrorCode::kBadPayload, true});
  {
    std::vector<uint8_t> p(21, 0);
    p[1] = 17;
    out.push_back({"challenge 17 motors", RawFrame(2, 3, p), ErrorCode::kOutOfRange, true});
    p[1] = 6;
    p[2] = 0x02;
    out.push_back({"challenge unknown flag", RawFrame(2, 3, p), ErrorCode::kOutOfRange, true});
  }
  out.push_back({"error text too long", RawFrame(8, 3, [] {
                   std::vector<uint8_t> p = {8, 0, 0, 0, 0, 0, 161};
                   p.resize(7 + 161, 'a');
                   return p;
                 }()),
                 ErrorCode::kOutOfRange, true});
  out.push_back({"error text control char", RawFrame(8, 3, {8, 0, 0, 0, 0, 0, 2, 'a', '\n'}),
                 ErrorCode::kOutOfRange, true});
  out.push_back({"error text length lies", RawFrame(8, 3, {8, 0, 0, 0, 0, 0, 5, 'a'}),
                 ErrorCode::kBadPayload, true});
  return out;
}

TEST(BeltProtocol, MalformedInputIsRejectedWithItsOwnCode) {
  for (const Rejection& rej : Rejections()) {
    SCOPED_TRACE(rej.what);
    const DecodeResult r = DecodeFrame(rej.bytes);
    ASSERT_EQ(r.status, DecodeResult::Status::kError);
    EXPECT_EQ(r.error, rej.code) << ErrorCodeName(r.error) << ": " << r.detail;
    EXPECT_EQ(r.in_step, rej.in_step);
    EXPECT_FALSE(r.detail.empty());
    if (rej.in_step) {
      EXPECT_EQ(r.consumed, rej.bytes.size());
      EXPECT_EQ(r.sequence, 3u);
    }
  }
}

TEST(BeltProtocol, ReaderSkipsInStepErrorsAndStopsAtBrokenStream) {
  FrameReader reader;
  const std::vector<uint8_t> unknown = RawFrame(42, 8, {1, 2});
  const std::vector<uint8_t> beat = EncodeFrame({9, Heartbeat{}});
  std::vector<uint8_t> bad_magic = beat;
  bad_magic[1] = 'x';
  for (const std::vector<uint8_t>& f : {unknown, beat, bad_magic, beat}) reader.Append(f);
  DecodeResult r = reader.Next();
  EXPECT_EQ(r.error, ErrorCode::kUnknownType);
  EXPECT_TRUE(r.in_step);
  r = reader.Next();
  ASSERT_EQ(r.status, DecodeResult::Status::kMessage);
  EXPECT_EQ(r.message.sequence, 9u);
  r = reader.Next();
  EXPECT_EQ(r.error, ErrorCode::kBadMagic);
  EXPECT_FALSE(r.in_step);
  // The heartbeat after the broken frame is not trusted.
  EXPECT_EQ(reader.Next().error, ErrorCode::kBadMagic);
}

TEST(BeltProtocol, EncoderRefusesWhatTheDecoderWouldReject) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double v : {-0.01, 1.01, nan}) {
    EXPECT_THROW(EncodeFrame({1, Command{{BeltCommand::Kind::kCue, {{v, Pulse::kSteady}}}}}),
                 wf::InputError);
  }
  EXPECT_THROW(EncodeFrame({1, Command{{BeltCommand::Kind::kCue,
                                        std::vector<MotorState>(17, MotorState{})}}}),
               wf::InputError);
  EXPECT_THROW(EncodeFrame({1, Command{{BeltCommand::Kind::kCue, {}}}}), wf::InputError);
  EXPECT_THROW(EncodeFrame({1, Error{ErrorCode::kBusy, 0, std::string(161, 'a')}}), wf::InputError);
  EXPECT_THROW(EncodeFrame({1, Error{ErrorCode::kBusy, 0, "tab\there"}}), wf::InputError);
  EXPECT_THROW(EncodeFrame({1, Challenge{}}), wf::InputError);  // motor_count 0
}

TEST(BeltProtocol, PatternsWithoutMotorsExpandToTheBelt) {
  const auto stop = MotorStatesFor({BeltCommand::Kind::kStop, {}}, 6);
  ASSERT_EQ(stop.size(), 6u);
  for (const MotorState& s : stop) EXPECT_EQ(s, (MotorState{1.0, Pulse::kDoubleTap}));
  const auto turn = MotorStatesFor({BeltCommand::Kind::kTurnAround, {}}, 6);
  EXPECT_EQ(turn.front(), (MotorState{1.0, Pulse::kFast}));
  EXPECT_EQ(turn.back(), (MotorState{1.0, Pulse::kFast}));
  for (size_t i = 1; i + 1 < turn.size(); ++i) EXPECT_EQ(turn[i].intensity, 0.0);
  const std::vector<MotorState> lit(6, {0.5, Pulse::kSlow});
  for (const MotorState& s : MotorStatesFor({BeltCommand::Kind::kOff, lit}, 6)) {
    EXPECT_EQ(s.intensity, 0.0);
  }
  EXPECT_EQ(MotorStatesFor({BeltCommand::Kind::kStop, lit}, 6), lit);
  EXPECT_EQ(MotorStatesFor({BeltCommand::Kind::kCue, lit}, 6), lit);
}

TEST(BeltProtocol, EndpointsParseStrictly) {
  const Endpoint e = ParseEndpoint("192.168.1.20:5710", "x");
  EXPECT_EQ(e.address, "192.168.1.20");
  EXPECT_EQ(e.port, 5710);
  EXPECT_FALSE(e.is_loopback());
  EXPECT_TRUE(ParseEndpoint("localhost:0", "x").is_loopback());
  EXPECT_TRUE(ParseEndpoint("127.1.2.3:1", "x").is_loopback());
  EXPECT_FALSE(ParseEndpoint("0.0.0.0:1", "x").is_loopback());
  for (const char* bad : {"", "5710", ":5710", "127.0.0.1:", "127.0.0.1:65536", "127.0.0.1:-1",
                          "127.0.0.1:12x", "belt.local:5710", "::1:5710", "1.2.3:4"}) {
    EXPECT_THROW(ParseEndpoint(bad, "--listen"), wf::InputError) << bad;
  }
  try {
    ParseEndpoint("127.0.0.1:99999", "--listen");
  } catch (const wf::InputError& err) {
    EXPECT_NE(std::string(err.what()).find("--listen"), std::string::npos) << err.what();
  }
  // Found by fuzz/belt_endpoint: the text is quoted with control bytes escaped, so the message stays
  // one line.
  try {
    ParseEndpoint("short\n", "--listen");
    FAIL() << "accepted";
  } catch (const wf::InputError& err) {
    EXPECT_STREQ(err.what(), "--listen = \"short\\x0a\": expected ADDR:PORT, e.g. 127.0.0.1:5710");
  }
}

TEST(BeltProtocol, ErrorCodesHaveNames) {
  EXPECT_EQ(ErrorCodeName(ErrorCode::kBadChecksum), "bad_checksum");
  EXPECT_EQ(ErrorCodeName(ErrorCode::kHeartbeatLost), "heartbeat_lost");
  EXPECT_EQ(ErrorCodeName(static_cast<ErrorCode>(999)), "unknown_error_999");
}

}  // namespace
}  // namespace belt_model::protocol
