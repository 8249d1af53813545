// The belt server that runs on the belt's Raspberry Pi: speaks the belt protocol (belt_protocol.h,
// docs/belt_protocol.md) to one client at a time and drives a MotorDriver.
//
// Safety rules it enforces (each has a test in tests/belt_protocol/):
//  - every motor off when no valid frame has arrived for `heartbeat_timeout` (the client then gets an
//    Error heartbeat_lost and the connection is closed), when the connection drops, when a frame is
//    rejected, and when the server stops;
//  - malformed, oversized, out-of-range or unexpected frames get an Error reply and a log line; they
//    never stop the server. A frame that breaks the stream (bad magic, version, length or CRC) also
//    closes that connection, since the next frame boundary can no longer be trusted;
//  - it listens on loopback unless told otherwise; any other address needs a shared secret, which every
//    client must then prove (HMAC challenge, belt_auth.h);
//  - a connection that has not finished hello (and auth) within `handshake_timeout` (200 ms) is
//    dropped, so a silent or slow client cannot keep the belt from the real one;
//  - a source address with `handshake_throttle.max_failures` (10) failed handshakes in the last
//    `handshake_throttle.window` (1 s) is refused at accept with Error too_many_attempts, before any
//    handshake work (no nonce, no HMAC), and the refusal is counted in stats().handshakes_throttled.
// A second client while one is connected gets Error busy and is disconnected; the first is unaffected.
//
// Thread-safety: Run() on one thread; Stop() and stats() from any thread (Stop() is also safe to call
// from a signal handler).
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <ostream>
#include <string>

#include "belt_model/belt_auth.h"
#include "belt_model/belt_protocol.h"
#include "belt_model/motor_driver.h"

namespace belt_model {

struct BeltServerOptions {
  std::string listen = "127.0.0.1:" + std::to_string(protocol::kDefaultPort);  // ADDR:PORT, 0 = any
  std::string secret;  // empty: no authentication (loopback only); else >= 16 bytes
  // Motors go off this long after the last valid frame. [50, 450] ms, so that with the watchdog's
  // wake-up latency the motors are off well within the 500 ms the safety rule demands.
  std::chrono::milliseconds heartbeat_timeout{400};
  // A client must finish hello (and auth) within this of being accepted, [50, 1000] ms. Two round
  // trips and one HMAC take a few milliseconds over loopback; the bound keeps a silent connection
  // from holding the single-client belt for longer than a blink.
  std::chrono::milliseconds handshake_timeout{200};
  // Failed handshakes allowed per source address (any connection that ends before it is authenticated:
  // wrong MAC, bad or unexpected frames, timeout, hang-up); further attempts are refused at accept.
  protocol::HandshakeThrottleOptions handshake_throttle;
  // Throws wf::InputError naming the field; a non-loopback `listen` without `secret` is refused:
  // `belt_server.listen = 0.0.0.0:5710: not a loopback address, so a shared secret is required ...`.
  void Validate() const;
};

enum class OffReason {
  kNone,
  kHeartbeatLost,
  kDisconnected,
  kRejectedFrame,
  kAllOffMessage,  // the client's "stop"
  kShutdown,
};
std::string OffReasonName(OffReason reason);

struct BeltServerStats {
  int connections_accepted = 0;
  int clients_refused_busy = 0;
  int auth_failures = 0;         // wrong MACs
  int handshake_failures = 0;    // connections that ended before authenticating (auth_failures too)
  int handshakes_throttled = 0;  // connections refused by the throttle, without handshake work
  int errors_sent = 0;
  int commands_applied = 0;
  std::chrono::steady_clock::time_point last_valid_frame_at{};  // from the current/last client
  std::chrono::steady_clock::time_point last_off_at{};          // when the server last cut the motors
  OffReason last_off_reason = OffReason::kNone;
};

class BeltServer {
 public:
  // Binds and listens (so endpoint() knows the port before Run()). `driver` and `log` must outlive
  // the server. Throws wf::InputError for invalid options, wf::EnvironmentError when it cannot bind.
  BeltServer(const BeltServerOptions& options, MotorDriver& driver, std::ostream& log);
  ~BeltServer();
  BeltServer(const BeltServer&) = delete;
  BeltServer& operator=(const BeltServer&) = delete;

  // The bound address, with the actual port when options.listen asked for port 0.
  const protocol::Endpoint& endpoint() const { return endpoint_; }

  // Serves until Stop(); turns every motor off before returning. Exceptions from the driver propagate.
  void Run();
  void Stop();
  BeltServerStats stats() const;

 private:
  class Session;
  void MotorsOff(OffReason reason);

  BeltServerOptions options_;
  MotorDriver& driver_;
  std::ostream& log_;
  protocol::Endpoint endpoint_;
  int listen_fd_ = -1;
  int wake_fd_ = -1;
  std::atomic<bool> stop_{false};
  protocol::HandshakeThrottle throttle_;  // Run() thread only
  mutable std::mutex stats_mutex_;
  BeltServerStats stats_;
};

}  // namespace belt_model
