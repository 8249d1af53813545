#include "belt_model/belt_auth.h"

#include <nettle/hmac.h>
#include <nettle/memops.h>
#include <sys/random.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/error.h"

namespace belt_model::protocol {
namespace {

constexpr char kAuthContext[] = "wayfinder-belt-auth-v1";

}  // namespace

Nonce RandomNonce() {
  Nonce n{};
  size_t filled = 0;
  while (filled < n.size()) {
    const ssize_t got = getrandom(n.data() + filled, n.size() - filled, 0);
    if (got < 0) {
      if (errno == EINTR) continue;
      throw wf::EnvironmentError(std::string("getrandom failed: ") + std::strerror(errno));
    }
    filled += static_cast<size_t>(got);
  }
  return n;
}

Mac AuthMac(std::string_view secret, const Nonce& server_nonce, const Nonce& client_nonce) {
  hmac_sha256_ctx ctx;
  hmac_sha256_set_key(&ctx, secret.size(), reinterpret_cast<const uint8_t*>(secret.data()));
  hmac_sha256_update(&ctx, sizeof(kAuthContext) - 1,
                     reinterpret_cast<const uint8_t*>(kAuthContext));
  hmac_sha256_update(&ctx, server_nonce.size(), server_nonce.data());
  hmac_sha256_update(&ctx, client_nonce.size(), client_nonce.data());
  Mac mac{};
  hmac_sha256_digest(&ctx, mac.size(), mac.data());
  return mac;
}

bool MacsEqual(const Mac& a, const Mac& b) { return memeql_sec(a.data(), b.data(), a.size()) != 0; }

std::string ReadSecretFile(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::is_regular_file(st)) {
    throw wf::InputError("secret file " + path.string() + ": cannot read it (" +
                         (ec ? ec.message() : std::string("not a regular file")) + ")");
  }
  const fs::perms group_other = fs::perms::group_all | fs::perms::others_all;
  if ((st.permissions() & group_other) != fs::perms::none) {
    throw wf::InputError("secret file " + path.string() +
                         ": readable or writable by group or others; run chmod 600 on it");
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  if (!in && !in.eof()) throw wf::InputError("secret file " + path.string() + ": cannot read it");
  std::string secret = ss.str();
  if (secret.ends_with("\r\n")) {
    secret.resize(secret.size() - 2);
  } else if (secret.ends_with('\n')) {
    secret.pop_back();
  }
  if (secret.size() < kMinSecretBytes) {
    throw wf::InputError("secret file " + path.string() + ": secret has " +
                         std::to_string(secret.size()) + " bytes, must have at least " +
                         std::to_string(kMinSecretBytes) +
                         " (e.g. head -c 32 /dev/urandom | base64 > FILE)");
  }
  return secret;
}

ServerHandshake::ServerHandshake(std::string_view secret, uint8_t motor_count,
                                 uint16_t heartbeat_timeout_ms, const Nonce& server_nonce)
    : secret_(secret),
      motor_count_(motor_count),
      heartbeat_timeout_ms_(heartbeat_timeout_ms),
      server_nonce_(server_nonce) {}

ServerHandshake::Step ServerHandshake::Fail(ErrorCode code, uint32_t sequence, std::string text) {
  state_ = State::kFailed;
  Step step;
  step.reply = Error{code, sequence, std::move(text)};
  return step;
}

ServerHandshake::Step ServerHandshake::OnMessage(const Message& message) {
  WF_DEMAND(!done());
  if (state_ == State::kAwaitHello) {
    const auto* hello = std::get_if<Hello>(&message.payload);
    if (!hello) return Fail(ErrorCode::kNotAuthenticated, message.sequence, "send hello first");
    if (hello->client_version != kVersion) {
      return Fail(ErrorCode::kUnsupportedVersion, message.sequence,
                  "client speaks version " + std::to_string(hello->client_version) +
                      ", server speaks " + std::to_string(kVersion));
    }
    client_nonce_ = hello->client_nonce;
    Challenge c;
    c.motor_count = motor_count_;
    c.auth_required = !secret_.empty();
    c.heartbeat_timeout_ms = heartbeat_timeout_ms_;
    c.server_nonce = server_nonce_;
    Step step;
    step.reply = c;
    if (secret_.empty()) {
      state_ = State::kAuthenticated;
      step.log = "session open (no authentication: loopback)";
    } else {
      state_ = State::kAwaitAuth;
    }
    return step;
  }
  // kAwaitAuth
  const auto* auth = std::get_if<Auth>(&message.payload);
  if (!auth) return Fail(ErrorCode::kNotAuthenticated, message.sequence, "authenticate first");
  if (!MacsEqual(auth->mac, AuthMac(secret_, server_nonce_, client_nonce_))) {
    Step step = Fail(ErrorCode::kAuthFailed, message.sequence, "wrong secret");
    step.wrong_mac = true;
    return step;
  }
  state_ = State::kAuthenticated;
  Step step;
  step.reply = Ack{message.sequence};
  step.log = "session open (authenticated)";
  return step;
}

void HandshakeThrottleOptions::Validate() const {
  if (max_failures < 1 || max_failures > 1000) {
    throw wf::InputError("handshake_throttle.max_failures = " + std::to_string(max_failures) +
                         ": must be in [1, 1000]");
  }
  if (window < std::chrono::milliseconds(100) || window > std::chrono::milliseconds(60000)) {
    throw wf::InputError("handshake_throttle.window = " + std::to_string(window.count()) +
                         " ms: must be in [100, 60000]");
  }
  if (max_addresses < 1 || max_addresses > 1000000) {
    throw wf::InputError("handshake_throttle.max_addresses = " + std::to_string(max_addresses) +
                         ": must be in [1, 1000000]");
  }
}

HandshakeThrottle::HandshakeThrottle(const HandshakeThrottleOptions& options) : options_(options) {
  options_.Validate();
}

// Drops the failures that have left the window ending at `now`.
void HandshakeThrottle::Forget(std::deque<Clock::time_point>& times, Clock::time_point now) const {
  while (!times.empty() && now - times.front() >= options_.window) times.pop_front();
}

bool HandshakeThrottle::Allows(const std::string& address, Clock::time_point now) {
  const auto it = failures_.find(address);
  if (it == failures_.end()) return true;
  Forget(it->second, now);
  if (it->second.empty()) {
    failures_.erase(it);
    return true;
  }
  return it->second.size() < static_cast<size_t>(options_.max_failures);
}

void HandshakeThrottle::RecordFailure(const std::string& address, Clock::time_point now) {
  if (!failures_.contains(address) && failures_.size() >= options_.max_addresses) {
    // Full: first forget every address whose failures have all left the window; if none has, the
    // one whose last failure is oldest.
    for (auto it = failures_.begin(); it != failures_.end();) {
      Forget(it->second, now);
      it = it->second.empty() ? failures_.erase(it) : std::next(it);
    }
    if (failures_.size() >= options_.max_addresses) {
      failures_.erase(std::min_element(failures_.begin(), failures_.end(), [](const auto& a,
                                                                             const auto& b) {
        return a.second.back() < b.second.back();
      }));
    }
  }
  std::deque<Clock::time_point>& times = failures_[address];
  Forget(times, now);
  times.push_back(now);
  // Only the newest max_failures matter for Allows().
  while (times.size() > static_cast<size_t>(options_.max_failures)) times.pop_front();
}

}  // namespace belt_model::protocol
