// The belt wire protocol: framed, versioned binary messages between the navigation stack (client) and
// the belt's Raspberry Pi (server) over TCP. docs/belt_protocol.md is the specification; this header is
// its implementation and must agree with it.
//
// Frame (all integers little-endian):
//   magic "WFBT" (4) | version u8 | type u8 | sequence u32 | payload length u16 | payload | CRC-32 u32
// The CRC (zlib's CRC-32) covers every byte before it. Payloads are at most kMaxPayloadBytes.
//
// Decoding is strict and total: any byte sequence yields a message, "need more bytes", or a typed
// error; it never reads outside the given span and never throws. This is what the fuzz target checks.
// Thread-safety: free functions without shared state.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "belt_model/belt.h"

namespace belt_model::protocol {

inline constexpr std::array<uint8_t, 4> kMagic = {'W', 'F', 'B', 'T'};
inline constexpr uint8_t kVersion = 1;
inline constexpr size_t kHeaderBytes = 12;
inline constexpr size_t kTrailerBytes = 4;
inline constexpr size_t kMaxPayloadBytes = 256;
inline constexpr size_t kMaxFrameBytes = kHeaderBytes + kMaxPayloadBytes + kTrailerBytes;
inline constexpr int kMaxMotors = 16;
inline constexpr size_t kNonceBytes = 16;
inline constexpr size_t kMacBytes = 32;  // HMAC-SHA256
inline constexpr size_t kMaxErrorTextBytes = 160;
// Intensities travel as integers in [0, kIntensityScale]; 1e-4 resolution is far finer than any PWM.
inline constexpr int kIntensityScale = 10000;
inline constexpr uint16_t kDefaultPort = 5710;

enum class MessageType : uint8_t {
  kHello = 1,      // client -> server: opens the session
  kChallenge = 2,  // server -> client: answer to hello, carries the server nonce
  kAuth = 3,       // client -> server: HMAC over both nonces (only when the challenge asks for it)
  kCommand = 4,    // client -> server: a BeltCommand (intensities and pulse patterns)
  kAllOff = 5,     // client -> server: the protocol's "stop": every motor off now
  kHeartbeat = 6,  // client -> server: keep the current command alive
  kAck = 7,        // server -> client: the frame with `acked_sequence` was applied
  kError = 8,      // server -> client: the frame with `sequence` was rejected, and why
};

// Typed reasons for rejection, on the wire in Error messages and returned by the decoder.
enum class ErrorCode : uint16_t {
  kBadMagic = 1,
  kUnsupportedVersion = 2,
  kOversized = 3,         // payload length above kMaxPayloadBytes
  kTruncated = 4,         // the stream ended inside a frame
  kBadChecksum = 5,
  kUnknownType = 6,
  kBadPayload = 7,        // payload length or layout wrong for its type
  kOutOfRange = 8,        // a field outside its range (intensity, motor count, pulse, kind)
  kNotAuthenticated = 9,  // a command before the handshake finished
  kAuthFailed = 10,
  kBusy = 11,             // another client holds the belt
  kUnexpectedMessage = 12,  // a valid message in the wrong state (e.g. a second hello)
  kHandshakeTimeout = 13,
  kHeartbeatLost = 14,      // no valid frame within the heartbeat timeout: motors are off
  kTooManyAttempts = 15,    // too many failed handshakes from this address lately: try again later
};
// "bad_checksum", ...; "unknown_error_<n>" for a code this build does not know.
std::string ErrorCodeName(ErrorCode code);

struct Hello {
  uint8_t client_version = kVersion;
  std::array<uint8_t, kNonceBytes> client_nonce{};
  bool operator==(const Hello&) const = default;
};

struct Challenge {
  uint8_t server_version = kVersion;
  uint8_t motor_count = 0;             // the server's belt, [1, kMaxMotors]
  bool auth_required = false;
  uint16_t heartbeat_timeout_ms = 0;   // motors go off this long after the last valid frame
  std::array<uint8_t, kNonceBytes> server_nonce{};
  bool operator==(const Challenge&) const = default;
};

struct Auth {
  std::array<uint8_t, kMacBytes> mac{};
  bool operator==(const Auth&) const = default;
};

struct Command {
  BeltCommand command;  // intensities quantised to 1/kIntensityScale on the wire
  bool operator==(const Command&) const = default;
};

struct AllOff {
  bool operator==(const AllOff&) const = default;
};

struct Heartbeat {
  bool operator==(const Heartbeat&) const = default;
};

struct Ack {
  uint32_t acked_sequence = 0;
  bool operator==(const Ack&) const = default;
};

struct Error {
  ErrorCode code = ErrorCode::kBadPayload;
  uint32_t rejected_sequence = 0;  // 0 when the rejected frame's sequence is unknown
  std::string text;                // short, printable ASCII, at most kMaxErrorTextBytes
  bool operator==(const Error&) const = default;
};

using Payload = std::variant<Hello, Challenge, Auth, Command, AllOff, Heartbeat, Ack, Error>;

struct Message {
  uint32_t sequence = 0;  // chosen by the sender, echoed in Ack/Error
  Payload payload;
  bool operator==(const Message&) const = default;
};

MessageType TypeOf(const Payload& payload);

// Encodes one frame. Throws wf::InputError for a message that cannot be sent: more than kMaxMotors
// motors, an intensity outside [0, 1] or NaN, an error text that is too long or not printable ASCII.
std::vector<uint8_t> EncodeFrame(const Message& message);

struct DecodeResult {
  enum class Status {
    kMessage,   // `message` holds a decoded frame of `consumed` bytes
    kNeedMore,  // the bytes are a valid prefix of a frame; read more
    kError,     // `error` and `detail` say what is wrong
  };
  Status status = Status::kNeedMore;
  Message message;
  size_t consumed = 0;
  ErrorCode error = ErrorCode::kBadPayload;
  std::string detail;
  // For kError: true when the frame envelope (magic, version, length, CRC) was sound and only the
  // payload was bad, so `consumed` bytes can be skipped and the stream stays in step. False means the
  // stream cannot be trusted any more (the server then closes the connection).
  bool in_step = false;
  uint32_t sequence = 0;  // of the rejected frame when in_step, else 0
};

// Decodes the frame at the start of `bytes`. Never reads past `bytes`, never throws.
DecodeResult DecodeFrame(std::span<const uint8_t> bytes);

// Reassembles frames from a byte stream read in arbitrary pieces (a TCP socket).
class FrameReader {
 public:
  // Appends bytes as they arrive.
  void Append(std::span<const uint8_t> bytes);
  // The next complete frame or error; kNeedMore when the buffered bytes are only a prefix. After an
  // error that is not `in_step`, every later call returns the same error.
  DecodeResult Next();
  // The stream ended: kTruncated when bytes of an unfinished frame remain, otherwise kNeedMore.
  DecodeResult AtEndOfStream() const;
  size_t buffered_bytes() const { return buffer_.size() - start_; }

 private:
  std::vector<uint8_t> buffer_;
  size_t start_ = 0;
  bool broken_ = false;
  DecodeResult broken_result_;
};

// The motor states a command means on a belt of `motor_count` motors. kCue and any command that
// carries motors: as given. kStop without motors: every motor at full intensity, double tap.
// kTurnAround without motors: the two outermost motors at full intensity, fast pulse. kOff: all off.
// Precondition: `command` passes Belt::Send's checks for `motor_count`.
std::vector<MotorState> MotorStatesFor(const BeltCommand& command, int motor_count);

// "ADDR:PORT" with a dotted IPv4 address or "localhost"; port in [0, 65535] (0 = any free port).
struct Endpoint {
  std::string address = "127.0.0.1";
  uint16_t port = kDefaultPort;
  bool is_loopback() const;  // 127.0.0.0/8
  std::string ToString() const;
};
// Throws wf::InputError naming `field` for anything else.
Endpoint ParseEndpoint(std::string_view text, std::string_view field);

}  // namespace belt_model::protocol
