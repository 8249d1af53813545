#include "belt_model/belt_protocol.h"

#include <arpa/inet.h>
#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <sstream>

#include "common/error.h"

namespace belt_model::protocol {
namespace {

constexpr size_t kHelloBytes = 1 + kNonceBytes;
constexpr size_t kChallengeBytes = 1 + 1 + 1 + 2 + kNonceBytes;
constexpr size_t kCommandHeadBytes = 2;
constexpr size_t kBytesPerMotor = 3;
constexpr size_t kAckBytes = 4;
constexpr size_t kErrorHeadBytes = 2 + 4 + 1;
constexpr uint8_t kFlagAuthRequired = 0x01;

uint32_t Crc32(std::span<const uint8_t> bytes) {
  uLong crc = crc32(0L, Z_NULL, 0);
  return static_cast<uint32_t>(crc32(crc, bytes.data(), static_cast<uInt>(bytes.size())));
}

void PutU16(std::vector<uint8_t>& out, uint16_t v) {
  out.push_back(static_cast<uint8_t>(v));
  out.push_back(static_cast<uint8_t>(v >> 8));
}
void PutU32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
uint16_t GetU16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t GetU32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}

bool IsPrintableAscii(std::string_view s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return c >= 0x20 && c <= 0x7e; });
}

// User text as it goes into a one-line error message: bytes outside printable ASCII as \xNN, at
// most 64 characters of it.
std::string Quoted(std::string_view text) {
  constexpr size_t kMaxShown = 64;
  std::string out = "\"";
  for (size_t i = 0; i < text.size() && i < kMaxShown; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c <= 0x7e) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", c);
      out += hex;
    }
  }
  if (text.size() > kMaxShown) out += "...";
  return out + "\"";
}

// Payload encoders: one per message type, each the mirror of its decoder below.
struct PayloadEncoder {
  std::vector<uint8_t>& out;

  void operator()(const Hello& m) {
    out.push_back(m.client_version);
    out.insert(out.end(), m.client_nonce.begin(), m.client_nonce.end());
  }
  void operator()(const Challenge& m) {
    if (m.motor_count < 1 || m.motor_count > kMaxMotors) {
      throw wf::InputError("challenge.motor_count = " + std::to_string(m.motor_count) +
                           ": must be in [1, " + std::to_string(kMaxMotors) + "]");
    }
    out.push_back(m.server_version);
    out.push_back(m.motor_count);
    out.push_back(m.auth_required ? kFlagAuthRequired : 0);
    PutU16(out, m.heartbeat_timeout_ms);
    out.insert(out.end(), m.server_nonce.begin(), m.server_nonce.end());
  }
  void operator()(const Auth& m) { out.insert(out.end(), m.mac.begin(), m.mac.end()); }
  void operator()(const Command& m) {
    const BeltCommand& c = m.command;
    if (c.motors.size() > static_cast<size_t>(kMaxMotors)) {
      throw wf::InputError("command has " + std::to_string(c.motors.size()) +
                           " motors: the protocol carries at most " + std::to_string(kMaxMotors));
    }
    if (c.kind == BeltCommand::Kind::kCue && c.motors.empty()) {
      throw wf::InputError("a cue command needs at least one motor");
    }
    out.push_back(static_cast<uint8_t>(c.kind));
    out.push_back(static_cast<uint8_t>(c.motors.size()));
    for (size_t i = 0; i < c.motors.size(); ++i) {
      const double v = c.motors[i].intensity;
      if (!(v >= 0.0 && v <= 1.0)) {
        std::ostringstream msg;
        msg << "motors[" << i << "].intensity = " << v << ": must be in [0, 1]";
        throw wf::InputError(msg.str());
      }
      PutU16(out, static_cast<uint16_t>(std::lround(v * kIntensityScale)));
      out.push_back(static_cast<uint8_t>(c.motors[i].pulse));
    }
  }
  void operator()(const AllOff&) {}
  void operator()(const Heartbeat&) {}
  void operator()(const Ack& m) { PutU32(out, m.acked_sequence); }
  void operator()(const Error& m) {
    if (m.text.size() > kMaxErrorTextBytes || !IsPrintableAscii(m.text)) {
      throw wf::InputError("error text must be printable ASCII of at most " +
                           std::to_string(kMaxErrorTextBytes) + " bytes");
    }
    PutU16(out, static_cast<uint16_t>(m.code));
    PutU32(out, m.rejected_sequence);
    out.push_back(static_cast<uint8_t>(m.text.size()));
    out.insert(out.end(), m.text.begin(), m.text.end());
  }
};

DecodeResult Fail(ErrorCode code, std::string detail) {
  DecodeResult r;
  r.status = DecodeResult::Status::kError;
  r.error = code;
  r.detail = std::move(detail);
  return r;
}

std::string ExpectedLength(const char* type, size_t want, size_t got) {
  return std::string(type) + " payload is " + std::to_string(got) + " bytes, expected " +
         std::to_string(want);
}

// Decodes a payload whose envelope was already checked. Returns an error result (without the
// envelope fields, which the caller fills in) or the payload in `out`.
std::optional<DecodeResult> DecodePayload(MessageType type, std::span<const uint8_t> p,
                                          Payload& out) {
  const size_t n = p.size();
  switch (type) {
    case MessageType::kHello: {
      if (n != kHelloBytes) return Fail(ErrorCode::kBadPayload, ExpectedLength("hello", kHelloBytes, n));
      Hello m;
      m.client_version = p[0];
      std::copy_n(p.begin() + 1, kNonceBytes, m.client_nonce.begin());
      out = m;
      return std::nullopt;
    }
    case MessageType::kChallenge: {
      if (n != kChallengeBytes) {
        return Fail(ErrorCode::kBadPayload, ExpectedLength("challenge", kChallengeBytes, n));
      }
      Challenge m;
      m.server_version = p[0];
      m.motor_count = p[1];
      if (m.motor_count < 1 || m.motor_count > kMaxMotors) {
        return Fail(ErrorCode::kOutOfRange, "challenge motor count " + std::to_string(p[1]) +
                                                " outside [1, " + std::to_string(kMaxMotors) + "]");
      }
      if ((p[2] & ~kFlagAuthRequired) != 0) {
        return Fail(ErrorCode::kOutOfRange, "challenge has unknown flag bits");
      }
      m.auth_required = (p[2] & kFlagAuthRequired) != 0;
      m.heartbeat_timeout_ms = GetU16(&p[3]);
      std::copy_n(p.begin() + 5, kNonceBytes, m.server_nonce.begin());
      out = m;
      return std::nullopt;
    }
    case MessageType::kAuth: {
      if (n != kMacBytes) return Fail(ErrorCode::kBadPayload, ExpectedLength("auth", kMacBytes, n));
      Auth m;
      std::copy_n(p.begin(), kMacBytes, m.mac.begin());
      out = m;
      return std::nullopt;
    }
    case MessageType::kCommand: {
      if (n < kCommandHeadBytes) {
        return Fail(ErrorCode::kBadPayload, "command payload is " + std::to_string(n) +
                                                " bytes, shorter than its 2-byte head");
      }
      const uint8_t kind = p[0];
      const uint8_t count = p[1];
      if (kind > static_cast<uint8_t>(BeltCommand::Kind::kOff)) {
        return Fail(ErrorCode::kOutOfRange, "command kind " + std::to_string(kind) + " unknown");
      }
      if (count > kMaxMotors) {
        return Fail(ErrorCode::kOutOfRange, "command has " + std::to_string(count) +
                                                " motors, at most " + std::to_string(kMaxMotors));
      }
      const size_t want = kCommandHeadBytes + kBytesPerMotor * count;
      if (n != want) return Fail(ErrorCode::kBadPayload, ExpectedLength("command", want, n));
      Command m;
      m.command.kind = static_cast<BeltCommand::Kind>(kind);
      if (m.command.kind == BeltCommand::Kind::kCue && count == 0) {
        return Fail(ErrorCode::kOutOfRange, "cue command without motors");
      }
      m.command.motors.resize(count);
      for (size_t i = 0; i < count; ++i) {
        const uint8_t* q = &p[kCommandHeadBytes + kBytesPerMotor * i];
        const uint16_t q_intensity = GetU16(q);
        if (q_intensity > kIntensityScale) {
          return Fail(ErrorCode::kOutOfRange,
                      "motors[" + std::to_string(i) + "].intensity = " +
                          std::to_string(q_intensity / static_cast<double>(kIntensityScale)) +
                          ": must be in [0, 1]");
        }
        if (q[2] > static_cast<uint8_t>(Pulse::kDoubleTap)) {
          return Fail(ErrorCode::kOutOfRange, "motors[" + std::to_string(i) + "].pulse = " +
                                                  std::to_string(q[2]) + " unknown");
        }
        m.command.motors[i].intensity = q_intensity / static_cast<double>(kIntensityScale);
        m.command.motors[i].pulse = static_cast<Pulse>(q[2]);
      }
      out = std::move(m);
      return std::nullopt;
    }
    case MessageType::kAllOff:
    case MessageType::kHeartbeat:
      if (n != 0) {
        return Fail(ErrorCode::kBadPayload,
                    ExpectedLength(type == MessageType::kAllOff ? "all-off" : "heartbeat", 0, n));
      }
      if (type == MessageType::kAllOff) {
        out = AllOff{};
      } else {
        out = Heartbeat{};
      }
      return std::nullopt;
    case MessageType::kAck:
      if (n != kAckBytes) return Fail(ErrorCode::kBadPayload, ExpectedLength("ack", kAckBytes, n));
      out = Ack{GetU32(p.data())};
      return std::nullopt;
    case MessageType::kError: {
      if (n < kErrorHeadBytes) {
        return Fail(ErrorCode::kBadPayload, "error payload is " + std::to_string(n) +
                                                " bytes, shorter than its 7-byte head");
      }
      const size_t len = p[6];
      if (len > kMaxErrorTextBytes) {
        return Fail(ErrorCode::kOutOfRange, "error text of " + std::to_string(len) +
                                                " bytes, at most " +
                                                std::to_string(kMaxErrorTextBytes));
      }
      if (n != kErrorHeadBytes + len) {
        return Fail(ErrorCode::kBadPayload, ExpectedLength("error", kErrorHeadBytes + len, n));
      }
      Error m;
      m.code = static_cast<ErrorCode>(GetU16(&p[0]));
      m.rejected_sequence = GetU32(&p[2]);
      m.text.assign(reinterpret_cast<const char*>(&p[kErrorHeadBytes]), len);
      if (!IsPrintableAscii(m.text)) {
        return Fail(ErrorCode::kOutOfRange, "error text is not printable ASCII");
      }
      out = std::move(m);
      return std::nullopt;
    }
  }
  return Fail(ErrorCode::kUnknownType,
              "message type " + std::to_string(static_cast<int>(type)) + " unknown");
}

}  // namespace

std::string ErrorCodeName(ErrorCode code) {
  switch (code) {
    case ErrorCode::kBadMagic: return "bad_magic";
    case ErrorCode::kUnsupportedVersion: return "unsupported_version";
    case ErrorCode::kOversized: return "oversized";
    case ErrorCode::kTruncated: return "truncated";
    case ErrorCode::kBadChecksum: return "bad_checksum";
    case ErrorCode::kUnknownType: return "unknown_type";
    case ErrorCode::kBadPayload: return "bad_payload";
    case ErrorCode::kOutOfRange: return "out_of_range";
    case ErrorCode::kNotAuthenticated: return "not_authenticated";
    case ErrorCode::kAuthFailed: return "auth_failed";
    case ErrorCode::kBusy: return "busy";
    case ErrorCode::kUnexpectedMessage: return "unexpected_message";
    case ErrorCode::kHandshakeTimeout: return "handshake_timeout";
    case ErrorCode::kHeartbeatLost: return "heartbeat_lost";
    case ErrorCode::kTooManyAttempts: return "too_many_attempts";
  }
  return "unknown_error_" + std::to_string(static_cast<int>(code));
}

MessageType TypeOf(const Payload& payload) {
  return static_cast<MessageType>(payload.index() + 1);
}

std::vector<uint8_t> EncodeFrame(const Message& message) {
  std::vector<uint8_t> out(kMagic.begin(), kMagic.end());
  out.reserve(kMaxFrameBytes);
  out.push_back(kVersion);
  out.push_back(static_cast<uint8_t>(TypeOf(message.payload)));
  PutU32(out, message.sequence);
  PutU16(out, 0);  // length, patched below
  std::visit(PayloadEncoder{out}, message.payload);
  const size_t length = out.size() - kHeaderBytes;
  WF_DEMAND(length <= kMaxPayloadBytes);
  out[10] = static_cast<uint8_t>(length);
  out[11] = static_cast<uint8_t>(length >> 8);
  PutU32(out, Crc32(out));
  return out;
}

DecodeResult DecodeFrame(std::span<const uint8_t> bytes) {
  // Envelope first, in byte order, so garbage is rejected as early as it can be recognised.
  const size_t magic_seen = std::min(bytes.size(), kMagic.size());
  if (!std::equal(bytes.begin(), bytes.begin() + magic_seen, kMagic.begin())) {
    return Fail(ErrorCode::kBadMagic, "frame does not start with \"WFBT\"");
  }
  if (bytes.size() > 4 && bytes[4] != kVersion) {
    return Fail(ErrorCode::kUnsupportedVersion, "frame version " + std::to_string(bytes[4]) +
                                                    ", this build speaks " +
                                                    std::to_string(kVersion));
  }
  if (bytes.size() < kHeaderBytes) return DecodeResult{};
  const size_t length = GetU16(&bytes[10]);
  if (length > kMaxPayloadBytes) {
    return Fail(ErrorCode::kOversized, "payload length " + std::to_string(length) +
                                           " above the limit of " +
                                           std::to_string(kMaxPayloadBytes));
  }
  const size_t frame_bytes = kHeaderBytes + length + kTrailerBytes;
  if (bytes.size() < frame_bytes) return DecodeResult{};
  const uint32_t crc = GetU32(&bytes[kHeaderBytes + length]);
  if (crc != Crc32(bytes.first(kHeaderBytes + length))) {
    return Fail(ErrorCode::kBadChecksum, "CRC-32 mismatch");
  }

  // The envelope is sound: from here on errors leave the stream in step.
  const uint8_t type = bytes[5];
  const uint32_t sequence = GetU32(&bytes[6]);
  DecodeResult r;
  if (type < static_cast<uint8_t>(MessageType::kHello) ||
      type > static_cast<uint8_t>(MessageType::kError)) {
    r = Fail(ErrorCode::kUnknownType, "message type " + std::to_string(type) + " unknown");
  } else if (std::optional<DecodeResult> bad = DecodePayload(
                 static_cast<MessageType>(type), bytes.subspan(kHeaderBytes, length),
                 r.message.payload)) {
    r = std::move(*bad);
  } else {
    r.status = DecodeResult::Status::kMessage;
    r.message.sequence = sequence;
  }
  r.consumed = frame_bytes;
  r.in_step = true;
  r.sequence = sequence;
  return r;
}

void FrameReader::Append(std::span<const uint8_t> bytes) {
  if (broken_) return;
  if (start_ > 0 && start_ == buffer_.size()) {
    buffer_.clear();
    start_ = 0;
  }
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

DecodeResult FrameReader::Next() {
  if (broken_) return broken_result_;
  DecodeResult r = DecodeFrame(std::span<const uint8_t>(buffer_).subspan(start_));
  if (r.status == DecodeResult::Status::kError && !r.in_step) {
    broken_ = true;
    broken_result_ = r;
    buffer_.clear();
    start_ = 0;
    return r;
  }
  start_ += r.consumed;
  // Keep the buffer from growing without bound on a long session.
  if (start_ > 4 * kMaxFrameBytes) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  return r;
}

DecodeResult FrameReader::AtEndOfStream() const {
  if (broken_) return broken_result_;
  if (buffered_bytes() == 0) return DecodeResult{};
  return Fail(ErrorCode::kTruncated, "stream ended " + std::to_string(buffered_bytes()) +
                                         " bytes into a frame");
}

std::vector<MotorState> MotorStatesFor(const BeltCommand& command, int motor_count) {
  WF_DEMAND(motor_count >= 1);
  if (!command.motors.empty() && command.kind != BeltCommand::Kind::kOff) return command.motors;
  std::vector<MotorState> states(static_cast<size_t>(motor_count));
  switch (command.kind) {
    case BeltCommand::Kind::kCue:
    case BeltCommand::Kind::kOff:
      break;
    case BeltCommand::Kind::kStop:
      for (MotorState& s : states) s = {1.0, Pulse::kDoubleTap};
      break;
    case BeltCommand::Kind::kTurnAround:
      states.front() = {1.0, Pulse::kFast};
      states.back() = {1.0, Pulse::kFast};
      break;
  }
  return states;
}

bool Endpoint::is_loopback() const {
  in_addr a{};
  if (inet_pton(AF_INET, address.c_str(), &a) != 1) return false;
  return (ntohl(a.s_addr) >> 24) == 127;
}

std::string Endpoint::ToString() const { return address + ":" + std::to_string(port); }

Endpoint ParseEndpoint(std::string_view text, std::string_view field) {
  const std::string where = std::string(field) + " = " + Quoted(text);
  const size_t colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 == text.size()) {
    throw wf::InputError(where + ": expected ADDR:PORT, e.g. 127.0.0.1:" +
                         std::to_string(kDefaultPort));
  }
  Endpoint e;
  e.address = std::string(text.substr(0, colon));
  if (e.address == "localhost") e.address = "127.0.0.1";
  in_addr a{};
  if (inet_pton(AF_INET, e.address.c_str(), &a) != 1) {
    throw wf::InputError(where + ": " + Quoted(e.address) +
                         " is not a dotted IPv4 address (e.g. 127.0.0.1, 0.0.0.0)");
  }
  const std::string_view port_text = text.substr(colon + 1);
  unsigned port = 0;
  const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (ec != std::errc() || end != port_text.data() + port_text.size() || port > 65535) {
    throw wf::InputError(where + ": port must be an integer in [0, 65535]");
  }
  e.port = static_cast<uint16_t>(port);
  return e;
}

}  // namespace belt_model::protocol
