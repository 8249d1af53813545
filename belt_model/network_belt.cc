#include "belt_model/network_belt.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "belt_model/belt_auth.h"

namespace belt_model {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using protocol::DecodeResult;
using protocol::ErrorCode;

void NetworkBeltOptions::Validate() const {
  protocol::ParseEndpoint(server, "network_belt.server");
  if (!secret.empty() && secret.size() < protocol::kMinSecretBytes) {
    throw wf::InputError("network_belt.secret: " + std::to_string(secret.size()) +
                         " bytes, must have at least " + std::to_string(protocol::kMinSecretBytes));
  }
  if (reply_timeout < 10ms || reply_timeout > 60000ms) {
    throw wf::InputError("network_belt.reply_timeout = " + std::to_string(reply_timeout.count()) +
                         " ms: must be in [10, 60000]");
  }
}

NetworkBelt::NetworkBelt(const NetworkBeltOptions& options) : options_(options) {
  options_.Validate();
  const protocol::Endpoint e = protocol::ParseEndpoint(options_.server, "network_belt.server");
  server_ = e.ToString();
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw wf::EnvironmentError(name() + ": cannot create a socket: " + std::strerror(errno));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(e.port);
  ::inet_pton(AF_INET, e.address.c_str(), &addr.sin_addr);
  if (::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw wf::EnvironmentError(name() + ": cannot connect: " + why +
                               " (is `wayfinder belt-server` running there?)");
  }
  const int one = 1;
  ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));

  try {
    protocol::Hello hello;
    hello.client_nonce = protocol::RandomNonce();
    WriteFrame({next_sequence_++, hello});
    const protocol::Message reply = ReadFrame("hello");
    const auto* challenge = std::get_if<protocol::Challenge>(&reply.payload);
    if (!challenge) Fail(ErrorCode::kUnexpectedMessage, name() + ": answered hello without a challenge");
    if (challenge->server_version != protocol::kVersion) {
      Fail(ErrorCode::kUnsupportedVersion,
           name() + ": server speaks protocol version " + std::to_string(challenge->server_version) +
               ", this client " + std::to_string(protocol::kVersion));
    }
    motor_count_ = challenge->motor_count;
    heartbeat_timeout_ = std::chrono::milliseconds(challenge->heartbeat_timeout_ms);
    if (challenge->auth_required) {
      if (options_.secret.empty()) {
        throw wf::InputError(name() +
                             ": the server requires a shared secret; give the client the server's "
                             "secret file (--secret-file)");
      }
      protocol::Auth auth;
      auth.mac = protocol::AuthMac(options_.secret, challenge->server_nonce, hello.client_nonce);
      RoundTrip(auth, "authentication");
      authenticated_ = true;
    }
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
}

NetworkBelt::~NetworkBelt() {
  if (fd_ < 0) return;
  if (broken_.empty()) {
    try {
      AllOff();
    } catch (const std::exception&) {
      // Closing the connection turns the motors off too (the server's dropped-connection rule).
    }
  }
  ::close(fd_);
}

void NetworkBelt::AllOff() { RoundTrip(protocol::AllOff{}, "all-off"); }

void NetworkBelt::DoSend(const BeltCommand& command, std::chrono::nanoseconds) {
  RoundTrip(protocol::Command{command}, "command");
}

void NetworkBelt::DoHeartbeat(std::chrono::nanoseconds) {
  RoundTrip(protocol::Heartbeat{}, "heartbeat");
}

void NetworkBelt::Fail(ErrorCode code, const std::string& message) {
  broken_ = message;
  broken_code_ = code;
  throw BeltProtocolError(code, message);
}

protocol::Message NetworkBelt::RoundTrip(const protocol::Payload& payload, const char* what) {
  if (!broken_.empty()) throw BeltProtocolError(broken_code_, broken_);
  const uint32_t sequence = next_sequence_++;
  WriteFrame({sequence, payload});
  const protocol::Message reply = ReadFrame(what);
  if (const auto* ack = std::get_if<protocol::Ack>(&reply.payload)) {
    if (ack->acked_sequence != sequence) {
      Fail(ErrorCode::kUnexpectedMessage,
           name() + ": acknowledged frame " + std::to_string(ack->acked_sequence) + ", expected " +
               std::to_string(sequence));
    }
    return reply;
  }
  Fail(ErrorCode::kUnexpectedMessage, name() + ": unexpected reply to " + what);
}

void NetworkBelt::WriteFrame(const protocol::Message& message) {
  const std::vector<uint8_t> frame = protocol::EncodeFrame(message);
  size_t sent = 0;
  while (sent < frame.size()) {
    const ssize_t n = ::send(fd_, frame.data() + sent, frame.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      // The server may have said why before it hung up (heartbeat lost); prefer its reason.
      const std::string why = std::strerror(errno);
      try {
        ReadFrame("a failed send");
      } catch (const BeltProtocolError&) {
        throw;
      } catch (const std::exception&) {
      }
      Fail(ErrorCode::kUnexpectedMessage, name() + ": connection lost: " + why);
    }
    sent += static_cast<size_t>(n);
  }
}

// Reads one frame within reply_timeout; an Error frame from the server becomes a BeltProtocolError.
protocol::Message NetworkBelt::ReadFrame(const char* what) {
  const auto deadline = Clock::now() + options_.reply_timeout;
  while (true) {
    const DecodeResult r = reader_.Next();
    if (r.status == DecodeResult::Status::kMessage) {
      if (const auto* err = std::get_if<protocol::Error>(&r.message.payload)) {
        Fail(err->code, name() + " rejected the " + what + " (" + protocol::ErrorCodeName(err->code) +
                            "): " + err->text);
      }
      return r.message;
    }
    if (r.status == DecodeResult::Status::kError) {
      Fail(r.error, name() + ": malformed reply (" + protocol::ErrorCodeName(r.error) + "): " + r.detail);
    }
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
    if (left <= 0ms) {
      Fail(ErrorCode::kUnexpectedMessage, name() + ": no reply to the " + what + " within " +
                                              std::to_string(options_.reply_timeout.count()) + " ms");
    }
    pollfd pfd{fd_, POLLIN, 0};
    const int ready = ::poll(&pfd, 1, static_cast<int>(left.count()));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    uint8_t buf[1024];
    const ssize_t n = ::recv(fd_, buf, sizeof(buf), 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      Fail(ErrorCode::kUnexpectedMessage,
           name() + ": the server closed the connection while waiting for the reply to the " + what +
               (n < 0 ? std::string(" (") + std::strerror(errno) + ")" : std::string()));
    }
    reader_.Append({buf, static_cast<size_t>(n)});
  }
}

}  // namespace belt_model
