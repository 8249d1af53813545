#include "belt_model/belt_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <optional>

#include "belt_model/belt_auth.h"
#include "common/error.h"

namespace belt_model {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using protocol::DecodeResult;
using protocol::ErrorCode;

namespace {

std::string AddressName(const sockaddr_in& a) {
  char buf[INET_ADDRSTRLEN] = "?";
  inet_ntop(AF_INET, &a.sin_addr, buf, sizeof(buf));
  return buf;
}

// Error texts travel as short printable ASCII.
std::string WireText(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (out.size() >= protocol::kMaxErrorTextBytes) break;
    out += (c >= 0x20 && c <= 0x7e) ? c : '?';
  }
  return out;
}

// Blocking send with a short timeout (SO_SNDTIMEO, set at accept): a client that stops reading cannot
// stall the watchdog for long. MSG_NOSIGNAL: a peer that has gone raises no SIGPIPE. False when the
// frame could not be sent whole.
bool SendFrame(int fd, const protocol::Message& message) {
  const std::vector<uint8_t> frame = protocol::EncodeFrame(message);
  size_t sent = 0;
  while (sent < frame.size()) {
    const ssize_t n = ::send(fd, frame.data() + sent, frame.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    sent += static_cast<size_t>(n);
  }
  return true;
}

// Half-close and drain what the client already sent, so that the kernel ends the connection with a
// FIN rather than a reset that could discard our last Error reply before the client reads it.
void CloseGracefully(int fd) {
  ::shutdown(fd, SHUT_WR);
  uint8_t sink[512];
  for (int i = 0; i < 64 && ::recv(fd, sink, sizeof(sink), MSG_DONTWAIT) > 0; ++i) {
  }
  ::close(fd);
}

}  // namespace

std::string OffReasonName(OffReason reason) {
  switch (reason) {
    case OffReason::kNone: return "none";
    case OffReason::kHeartbeatLost: return "heartbeat lost";
    case OffReason::kDisconnected: return "client disconnected";
    case OffReason::kRejectedFrame: return "rejected frame";
    case OffReason::kAllOffMessage: return "client stop";
    case OffReason::kShutdown: return "server shutdown";
  }
  return "?";
}

void BeltServerOptions::Validate() const {
  const protocol::Endpoint e = protocol::ParseEndpoint(listen, "belt_server.listen");
  if (!secret.empty() && secret.size() < protocol::kMinSecretBytes) {
    throw wf::InputError("belt_server.secret: " + std::to_string(secret.size()) +
                         " bytes, must have at least " + std::to_string(protocol::kMinSecretBytes));
  }
  if (!e.is_loopback() && secret.empty()) {
    throw wf::InputError("belt_server.listen = " + listen +
                         ": not a loopback address, so a shared secret is required (give "
                         "--secret-file FILE; clients must present the same secret)");
  }
  if (heartbeat_timeout < 50ms || heartbeat_timeout > 450ms) {
    throw wf::InputError("belt_server.heartbeat_timeout = " +
                         std::to_string(heartbeat_timeout.count()) + " ms: must be in [50, 450]");
  }
  if (handshake_timeout < 50ms || handshake_timeout > 1000ms) {
    throw wf::InputError("belt_server.handshake_timeout = " +
                         std::to_string(handshake_timeout.count()) + " ms: must be in [50, 1000]");
  }
  handshake_throttle.Validate();
}

// One connected client: its socket, handshake and frame reader. Lives on the Run() thread.
class BeltServer::Session {
 public:
  Session(int fd, const sockaddr_in& addr, protocol::ServerHandshake handshake)
      : fd(fd),
        address(AddressName(addr)),
        peer(address + ":" + std::to_string(ntohs(addr.sin_port))),
        handshake(std::move(handshake)) {}
  ~Session() { CloseGracefully(fd); }
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  bool ready() const { return handshake.authenticated(); }

  const int fd;
  const std::string address;  // the source address, which the throttle counts by
  const std::string peer;     // address:port, for the log
  protocol::ServerHandshake handshake;
  protocol::FrameReader reader;
  Clock::time_point accepted_at = Clock::now();
  Clock::time_point last_valid_at = Clock::now();
  uint32_t next_sequence = 1;
  bool closing = false;

  // A failed send closes the session.
  void Send(const protocol::Payload& payload) {
    if (closing) return;
    if (!SendFrame(fd, {next_sequence++, payload})) closing = true;
  }
};

BeltServer::BeltServer(const BeltServerOptions& options, MotorDriver& driver, std::ostream& log)
    : options_(options), driver_(driver), log_(log), throttle_(options.handshake_throttle) {
  options_.Validate();
  endpoint_ = protocol::ParseEndpoint(options_.listen, "belt_server.listen");

  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (wake_fd_ < 0 || listen_fd_ < 0) {
    const std::string why = std::strerror(errno);
    if (wake_fd_ >= 0) ::close(wake_fd_);
    if (listen_fd_ >= 0) ::close(listen_fd_);
    throw wf::EnvironmentError("belt server: cannot create a socket: " + why);
  }
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(endpoint_.port);
  ::inet_pton(AF_INET, endpoint_.address.c_str(), &addr.sin_addr);
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
      ::listen(listen_fd_, 4) != 0) {
    const std::string why = std::strerror(errno);
    ::close(listen_fd_);
    ::close(wake_fd_);
    throw wf::EnvironmentError("belt server: cannot listen on " + endpoint_.ToString() + ": " + why);
  }
  socklen_t len = sizeof(addr);
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  endpoint_.port = ntohs(addr.sin_port);
}

BeltServer::~BeltServer() {
  ::close(listen_fd_);
  ::close(wake_fd_);
}

void BeltServer::Stop() {
  stop_.store(true);
  const uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_, &one, sizeof(one));
}

BeltServerStats BeltServer::stats() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  return stats_;
}

void BeltServer::MotorsOff(OffReason reason) {
  driver_.AllOff();
  std::lock_guard<std::mutex> lock(stats_mutex_);
  stats_.last_off_at = Clock::now();
  stats_.last_off_reason = reason;
}

// The serving loop: poll the listening socket, the wake-up eventfd and the client; the poll timeout
// is the nearest deadline (heartbeat or handshake), so the watchdog fires within a millisecond or so
// of it. Every path that ends a client's control of the belt turns the motors off.
void BeltServer::Run() {
  std::unique_ptr<Session> session;
  const int motor_count = driver_.motor_count();
  bool motors_on = false;  // whether the last command applied left any motor running
  Clock::time_point throttle_logged_at{};  // refusals are logged at most once a second
  int throttle_unlogged = 0;

  auto count = [this](int BeltServerStats::*field) {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++(stats_.*field);
  };
  auto log = [this](const std::string& who, const std::string& what) {
    log_ << "belt-server: " << who << ": " << what << std::endl;
  };
  auto reject = [&](Session& s, ErrorCode code, uint32_t sequence, const std::string& detail) {
    log(s.peer, "rejected frame " + std::to_string(sequence) + ": " + protocol::ErrorCodeName(code) +
                    ": " + detail);
    s.Send(protocol::Error{code, sequence, WireText(detail)});
    count(&BeltServerStats::errors_sent);
  };
  // A connection that ends before it authenticated is a failed handshake for the throttle.
  auto end_session = [&](OffReason reason, const std::string& why, bool motors_already_off = false) {
    if (!session) return;
    log(session->peer, "connection closed (" + why + ")");
    if (!session->ready()) {
      throttle_.RecordFailure(session->address, Clock::now());
      count(&BeltServerStats::handshake_failures);
    }
    session.reset();
    if (!motors_already_off) MotorsOff(reason);
    motors_on = false;
  };
  auto deadline_of = [this](const Session& s) {
    return s.ready() ? s.last_valid_at + options_.heartbeat_timeout
                     : s.accepted_at + options_.handshake_timeout;
  };

  auto handle_message = [&](Session& s, const protocol::Message& m) {
    using protocol::MessageType;
    if (!s.ready()) {
      const protocol::ServerHandshake::Step step = s.handshake.OnMessage(m);
      if (step.wrong_mac) count(&BeltServerStats::auth_failures);
      if (const auto* e = std::get_if<protocol::Error>(&step.reply)) {
        reject(s, e->code, e->rejected_sequence, e->text);
        s.closing = true;
      } else {
        s.Send(step.reply);
      }
      if (!step.log.empty()) log(s.peer, step.log);
      return;
    }
    const MessageType type = protocol::TypeOf(m.payload);
    if (const auto* c = std::get_if<protocol::Command>(&m.payload)) {
      const size_t n = c->command.motors.size();
      const bool size_ok = c->command.kind == BeltCommand::Kind::kCue
                               ? n == static_cast<size_t>(motor_count)
                               : n == 0 || n == static_cast<size_t>(motor_count);
      if (!size_ok) {
        MotorsOff(OffReason::kRejectedFrame);  // before the reply: an Error means motors are off
        motors_on = false;
        reject(s, ErrorCode::kOutOfRange, m.sequence,
               "command has " + std::to_string(n) + " motors, the belt has " +
                   std::to_string(motor_count));
        return;
      }
      const std::vector<MotorState> states = protocol::MotorStatesFor(c->command, motor_count);
      driver_.Apply(states);
      motors_on = false;
      for (const MotorState& st : states) motors_on = motors_on || st.intensity > 0.0;
      count(&BeltServerStats::commands_applied);
      s.Send(protocol::Ack{m.sequence});
    } else if (type == MessageType::kAllOff) {
      MotorsOff(OffReason::kAllOffMessage);
      motors_on = false;
      s.Send(protocol::Ack{m.sequence});
    } else if (type == MessageType::kHeartbeat) {
      s.Send(protocol::Ack{m.sequence});
    } else {
      MotorsOff(OffReason::kRejectedFrame);
      motors_on = false;
      reject(s, ErrorCode::kUnexpectedMessage, m.sequence,
             "message type " + std::to_string(static_cast<int>(type)) +
                 " is not expected from a client in session");
    }
  };

  auto read_client = [&](Session& s) {
    uint8_t buf[4096];
    const ssize_t n = ::recv(s.fd, buf, sizeof(buf), 0);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) return;
    if (n <= 0) {
      const DecodeResult tail = s.reader.AtEndOfStream();
      if (tail.status == DecodeResult::Status::kError && tail.error == ErrorCode::kTruncated) {
        log(s.peer, "truncated frame at end of stream: " + tail.detail);
      }
      end_session(OffReason::kDisconnected, n == 0 ? "client disconnected" : std::strerror(errno));
      return;
    }
    s.reader.Append({buf, static_cast<size_t>(n)});
    while (!s.closing) {
      const DecodeResult r = s.reader.Next();
      if (r.status == DecodeResult::Status::kNeedMore) break;
      if (r.status == DecodeResult::Status::kMessage) {
        s.last_valid_at = Clock::now();
        {
          std::lock_guard<std::mutex> lock(stats_mutex_);
          stats_.last_valid_frame_at = s.last_valid_at;
        }
        handle_message(s, r.message);
        continue;
      }
      if (s.ready()) {
        MotorsOff(OffReason::kRejectedFrame);
        motors_on = false;
      }
      reject(s, r.error, r.sequence, r.detail);
      if (!r.in_step || !s.ready()) s.closing = true;
    }
  };

  // A new connection: refused without any handshake work when its address is throttled or the
  // belt is busy, else the session (with a fresh server nonce).
  auto accept_client = [&] {
    sockaddr_in peer_addr{};
    socklen_t len = sizeof(peer_addr);
    const int fd = ::accept4(listen_fd_, reinterpret_cast<sockaddr*>(&peer_addr), &len, SOCK_CLOEXEC);
    if (fd < 0) return;
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    const timeval send_timeout{0, 100 * 1000};
    ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &send_timeout, sizeof(send_timeout));
    const std::string address = AddressName(peer_addr);
    const std::string peer = address + ":" + std::to_string(ntohs(peer_addr.sin_port));
    const Clock::time_point now = Clock::now();
    if (!throttle_.Allows(address, now)) {
      count(&BeltServerStats::handshakes_throttled);
      ++throttle_unlogged;
      if (now - throttle_logged_at >= 1s) {
        log(peer, "refused: too_many_attempts: " +
                      std::to_string(options_.handshake_throttle.max_failures) +
                      " failed handshakes from " + address + " within " +
                      std::to_string(options_.handshake_throttle.window.count()) + " ms (" +
                      std::to_string(throttle_unlogged) + " refused since the last such line)");
        throttle_logged_at = now;
        throttle_unlogged = 0;
      }
      SendFrame(fd, {1, protocol::Error{ErrorCode::kTooManyAttempts, 0,
                                        "too many failed handshakes from this address; try later"}});
      CloseGracefully(fd);
      return;
    }
    if (session) {
      log(peer, "refused: busy with " + session->peer);
      SendFrame(fd, {1, protocol::Error{ErrorCode::kBusy, 0, "belt busy: another client is connected"}});
      CloseGracefully(fd);
      count(&BeltServerStats::clients_refused_busy);
      return;
    }
    session = std::make_unique<Session>(
        fd, peer_addr,
        protocol::ServerHandshake(options_.secret, static_cast<uint8_t>(motor_count),
                                  static_cast<uint16_t>(options_.heartbeat_timeout.count()),
                                  protocol::RandomNonce()));
    log(peer, "connected");
    count(&BeltServerStats::connections_accepted);
  };

  while (!stop_.load()) {
    int timeout_ms = -1;
    if (session) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline_of(*session) - Clock::now());
      timeout_ms = static_cast<int>(std::max<int64_t>(0, left.count()));
    }
    pollfd fds[3] = {{wake_fd_, POLLIN, 0}, {listen_fd_, POLLIN, 0}, {-1, POLLIN, 0}};
    if (session) fds[2].fd = session->fd;
    const int ready = ::poll(fds, 3, timeout_ms);
    if (ready < 0 && errno != EINTR) {
      throw wf::EnvironmentError(std::string("belt server: poll failed: ") + std::strerror(errno));
    }
    if (stop_.load()) break;

    if (session && (fds[2].revents & (POLLIN | POLLHUP | POLLERR))) {
      read_client(*session);
      if (session && session->closing) end_session(OffReason::kRejectedFrame,
                                                    "after an error reply or a failed send");
    }

    // Frames already received count even if this thread was starved past the deadline: read them
    // first, then judge the deadline they leave.
    if (session && Clock::now() >= deadline_of(*session)) {
      if (session->ready()) {
        const std::string why = "no frame for " +
                                std::to_string(options_.heartbeat_timeout.count()) +
                                " ms: motors off";
        MotorsOff(OffReason::kHeartbeatLost);
        log(session->peer, "heartbeat lost" + std::string(motors_on ? " while motors ran" : ""));
        session->Send(protocol::Error{ErrorCode::kHeartbeatLost, 0, why});
        end_session(OffReason::kHeartbeatLost, "heartbeat lost", true);
      } else {
        session->Send(protocol::Error{ErrorCode::kHandshakeTimeout, 0,
                                      "handshake not finished within " +
                                          std::to_string(options_.handshake_timeout.count()) + " ms"});
        end_session(OffReason::kDisconnected, "handshake timeout");
      }
      continue;
    }

    if (fds[1].revents & POLLIN) accept_client();
  }
  if (session) log(session->peer, "connection closed (server stopping)");
  session.reset();
  MotorsOff(OffReason::kShutdown);
}

}  // namespace belt_model
