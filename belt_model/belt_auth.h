// Authentication of belt clients: a shared secret proven by HMAC-SHA256 over fresh nonces.
//
// The secret never travels. The server sends a random nonce; the client answers with
// HMAC-SHA256(secret, "wayfinder-belt-auth-v1" || server_nonce || client_nonce); the server compares
// in constant time. What this does and does not protect against is in docs/belt_protocol.md
// ("Threat model"): it keeps other hosts on the network from driving the belt; it does not encrypt
// and does not protect a session against an attacker who can rewrite TCP traffic.
//
// ServerHandshake is the server's side of hello/challenge/auth for one connection, free of sockets and
// clocks so that tests and the fuzz target (fuzz/belt_handshake/) drive it with any bytes.
// HandshakeThrottle limits failed handshakes per source address.
// Thread-safety: free functions without shared state; one thread per ServerHandshake and
// HandshakeThrottle object.
#pragma once

#include <array>
#include <chrono>
#include <deque>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

#include "belt_model/belt_protocol.h"

namespace belt_model::protocol {

inline constexpr size_t kMinSecretBytes = 16;

using Nonce = std::array<uint8_t, kNonceBytes>;
using Mac = std::array<uint8_t, kMacBytes>;

// From the kernel's CSPRNG (getrandom(2)): nonces must be unpredictable, so this is the one place
// that does not take a seeded generator. Throws wf::EnvironmentError if the kernel cannot supply it.
Nonce RandomNonce();

Mac AuthMac(std::string_view secret, const Nonce& server_nonce, const Nonce& client_nonce);

// Constant-time comparison (nettle's memeql_sec): the time taken does not depend on where they differ.
bool MacsEqual(const Mac& a, const Mac& b);

// Reads a secret file: its bytes less one trailing newline ("\n" or "\r\n"). Throws wf::InputError
// naming the file when it cannot be read, is shorter than kMinSecretBytes, or is readable or writable
// by group or others (chmod 600 it, as for an ssh key).
std::string ReadSecretFile(const std::filesystem::path& path);

// The server's handshake with one client (docs/belt_protocol.md, "State machine"):
//   AwaitHello --Hello v1--> Challenge, then AwaitAuth (secret set) or Authenticated (no secret);
//   AwaitAuth --Auth with the right MAC--> Ack, Authenticated;
//   anything else: an Error reply and Failed (the server then closes the connection).
// It only becomes Authenticated with a secret set when an Auth carries
// AuthMac(secret, server_nonce, the nonce of the Hello it answered): the invariant the fuzz target checks.
class ServerHandshake {
 public:
  enum class State { kAwaitHello, kAwaitAuth, kAuthenticated, kFailed };
  struct Step {
    Payload reply;          // to send back: Challenge, Ack or Error (with the message's sequence)
    std::string log;        // a line for the server's log when the session opens, else empty
    bool wrong_mac = false; // the Error is auth_failed: an Auth with the wrong MAC
  };

  // `secret` empty: no authentication (loopback). `secret` must outlive this object. `server_nonce`
  // fresh from RandomNonce() for every connection (tests and the fuzz target pass fixed ones).
  ServerHandshake(std::string_view secret, uint8_t motor_count, uint16_t heartbeat_timeout_ms,
                  const Nonce& server_nonce);

  // One decoded client message. Precondition: !done() (WF_DEMAND).
  Step OnMessage(const Message& message);
  State state() const { return state_; }
  bool authenticated() const { return state_ == State::kAuthenticated; }
  bool done() const { return state_ == State::kAuthenticated || state_ == State::kFailed; }

 private:
  Step Fail(ErrorCode code, uint32_t sequence, std::string text);

  std::string_view secret_;
  uint8_t motor_count_;
  uint16_t heartbeat_timeout_ms_;
  Nonce server_nonce_;
  Nonce client_nonce_{};
  State state_ = State::kAwaitHello;
};

struct HandshakeThrottleOptions {
  int max_failures = 10;                  // per source address within `window`, [1, 1000]
  std::chrono::milliseconds window{1000};  // [100, 60000] ms
  size_t max_addresses = 4096;            // addresses remembered at once, [1, 1000000]
  // Throws wf::InputError naming the field.
  void Validate() const;
};

// Counts failed handshakes per source address over a sliding window. An address with
// `max_failures` failures in the last `window` is refused until the oldest of them leaves the window,
// so no address gets more than `max_failures` tries per window. Memory is bounded by
// `max_addresses` x `max_failures` time stamps: when full, the address whose last failure is oldest is
// forgotten first. Time comes from the caller, so tests need no clock.
class HandshakeThrottle {
 public:
  using Clock = std::chrono::steady_clock;
  // Throws wf::InputError for invalid options.
  explicit HandshakeThrottle(const HandshakeThrottleOptions& options = {});
  // Whether a connection from `address` arriving at `now` may attempt a handshake.
  bool Allows(const std::string& address, Clock::time_point now);
  // A connection from `address` ended at `now` without authenticating. Times must not go backwards.
  void RecordFailure(const std::string& address, Clock::time_point now);
  size_t tracked_addresses() const { return failures_.size(); }

 private:
  void Forget(std::deque<Clock::time_point>& times, Clock::time_point now) const;

  HandshakeThrottleOptions options_;
  std::unordered_map<std::string, std::deque<Clock::time_point>> failures_;
};

}  // namespace belt_model::protocol
