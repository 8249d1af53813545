// The belt on the rig, seen from the navigation stack: a Belt that talks to `wayfinder belt-server`
// over TCP with the belt protocol (docs/belt_protocol.md).
//
// The constructor connects, says hello and, when the server asks for it, proves the shared secret.
// Every Send()/Heartbeat() is one round trip: the frame, then the server's Ack or Error. The caller
// must beat at least every heartbeat_timeout()/2 (the Belt contract says 200 ms); the server turns
// the motors off and hangs up when it hears nothing for heartbeat_timeout().
// The `now` arguments of Send()/Heartbeat() are not used: the server keeps time by its own clock.
// Not thread-safe: one thread drives a NetworkBelt.
#pragma once

#include <chrono>
#include <string>

#include "belt_model/belt.h"
#include "belt_model/belt_protocol.h"
#include "common/error.h"

namespace belt_model {

struct NetworkBeltOptions {
  std::string server = "127.0.0.1:" + std::to_string(protocol::kDefaultPort);  // ADDR:PORT
  std::string secret;  // required when the server asks for one
  std::chrono::milliseconds reply_timeout{1000};  // [10, 60000] ms for each Ack/Error
  // Throws wf::InputError naming the field.
  void Validate() const;
};

// A reply or failure of the belt server, with the protocol's code: the server rejected a frame
// (out_of_range, auth_failed, busy, heartbeat_lost, ...) or broke the protocol.
class BeltProtocolError : public wf::EnvironmentError {
 public:
  BeltProtocolError(protocol::ErrorCode code, const std::string& message)
      : wf::EnvironmentError(message), code_(code) {}
  protocol::ErrorCode code() const { return code_; }

 private:
  protocol::ErrorCode code_;
};

class NetworkBelt : public Belt {
 public:
  // Throws wf::InputError for invalid options or a server that requires a secret none was given
  // for; wf::EnvironmentError when it cannot connect or the server does not answer in time;
  // BeltProtocolError when the server refuses (wrong secret: code auth_failed; busy).
  explicit NetworkBelt(const NetworkBeltOptions& options);
  // Sends all-off (best effort) and closes.
  ~NetworkBelt() override;
  NetworkBelt(const NetworkBelt&) = delete;
  NetworkBelt& operator=(const NetworkBelt&) = delete;

  int motor_count() const override { return motor_count_; }
  std::string name() const override { return "network belt " + server_; }
  std::chrono::milliseconds heartbeat_timeout() const { return heartbeat_timeout_; }
  bool authenticated() const { return authenticated_; }
  // The protocol's stop: every motor off now. Throws like Send().
  void AllOff();

 private:
  // Throw BeltProtocolError when the server answers with an Error, wf::EnvironmentError when the
  // connection is gone or the reply does not come within reply_timeout. After either, every later
  // call throws the same error.
  void DoSend(const BeltCommand& command, std::chrono::nanoseconds now) override;
  void DoHeartbeat(std::chrono::nanoseconds now) override;
  protocol::Message RoundTrip(const protocol::Payload& payload, const char* what);
  void WriteFrame(const protocol::Message& message);
  protocol::Message ReadFrame(const char* what);
  [[noreturn]] void Fail(protocol::ErrorCode code, const std::string& message);

  NetworkBeltOptions options_;
  std::string server_;
  int fd_ = -1;
  int motor_count_ = 0;
  std::chrono::milliseconds heartbeat_timeout_{0};
  bool authenticated_ = false;
  uint32_t next_sequence_ = 1;
  protocol::FrameReader reader_;
  std::string broken_;  // non-empty after a failure: the message every later call throws
  protocol::ErrorCode broken_code_ = protocol::ErrorCode::kUnexpectedMessage;
};

}  // namespace belt_model
