// libFuzzer target for the belt server's handshake (protocol::ServerHandshake, belt_auth.h): the
// input is what a client sends, after a first byte that picks the server (with or without a secret)
// and whether the harness repairs each Auth's MAC to the right one (so the accepting path is fuzzed
// too). The bytes go through FrameReader and into the handshake as the server feeds it: message
// after message until the handshake is done or the stream breaks.
//
// Properties checked besides "no crash, no UB" (ASan, UBSan):
//  - with a secret, the handshake becomes Authenticated only on an Auth, right after the Challenge,
//    whose MAC is HMAC-SHA256(secret, "wayfinder-belt-auth-v1" || server nonce || the answered Hello's
//    client nonce), computed here with nettle independently of AuthMac; and always on that MAC;
//  - without a secret, only on a version 1 Hello, answered by a Challenge that asks for no auth;
//  - every message moves the handshake on, and the reply fits: Challenge (with the server's motor
//    count, heartbeat timeout and nonce), Ack of the Auth's sequence, or Error of the message's
//    sequence with a handshake error code; wrong_mac exactly for auth_failed;
//  - every reply encodes (EncodeFrame would throw on a text the wire cannot carry).
#include <nettle/hmac.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "belt_model/belt_auth.h"
#include "belt_model/belt_protocol.h"
#include "fuzz/belt_handshake/handshake_fuzz_fixture.h"
#include "fuzz/fuzz_check.h"

namespace {

using namespace belt_model::protocol;
using namespace belt_handshake_fuzz;
using State = ServerHandshake::State;

using fuzz::Check;

// The MAC as docs/belt_protocol.md defines it, straight from nettle.
Mac SpecMac(const Nonce& client_nonce) {
  static constexpr char kContext[] = "wayfinder-belt-auth-v1";
  const Nonce server = ServerNonce();
  hmac_sha256_ctx ctx;
  hmac_sha256_set_key(&ctx, kSecret.size(), reinterpret_cast<const uint8_t*>(kSecret.data()));
  hmac_sha256_update(&ctx, sizeof(kContext) - 1, reinterpret_cast<const uint8_t*>(kContext));
  hmac_sha256_update(&ctx, server.size(), server.data());
  hmac_sha256_update(&ctx, client_nonce.size(), client_nonce.data());
  Mac mac{};
  hmac_sha256_digest(&ctx, mac.size(), mac.data());
  return mac;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const bool with_secret = (data[0] & kFlagSecret) != 0;
  const bool repair_mac = (data[0] & kFlagRightMac) != 0;
  ServerHandshake handshake(with_secret ? kSecret : std::string_view(), kMotorCount,
                            kHeartbeatTimeoutMs, ServerNonce());
  FrameReader reader;
  reader.Append({data + 1, size - 1});
  std::optional<Nonce> answered_nonce;  // of the Hello the Challenge answered

  while (!handshake.done()) {
    const DecodeResult r = reader.Next();
    // The server replies to a broken frame with an Error and closes: the handshake sees no more.
    if (r.status != DecodeResult::Status::kMessage) break;
    Message m = r.message;
    auto* auth = std::get_if<Auth>(&m.payload);
    if (auth && repair_mac && answered_nonce) auth->mac = SpecMac(*answered_nonce);
    const bool right_mac = auth && answered_nonce && auth->mac == SpecMac(*answered_nonce);
    const auto* hello = std::get_if<Hello>(&m.payload);
    const bool hello_v1 = hello && hello->client_version == kVersion;

    const State before = handshake.state();
    const ServerHandshake::Step step = handshake.OnMessage(m);
    try {
      EncodeFrame({1, step.reply});
    } catch (...) {
      Check(false, "the reply encodes");
    }
    const auto* challenge = std::get_if<Challenge>(&step.reply);
    if (challenge) {
      Check(challenge->motor_count == kMotorCount, "challenge motor count");
      Check(challenge->heartbeat_timeout_ms == kHeartbeatTimeoutMs, "challenge heartbeat timeout");
      Check(challenge->server_nonce == ServerNonce(), "challenge nonce");
      Check(challenge->auth_required == with_secret, "challenge asks for auth exactly with a secret");
    }
    switch (handshake.state()) {
      case State::kAwaitHello:
        Check(false, "every message moves the handshake on");
        break;
      case State::kAwaitAuth:
        Check(with_secret && before == State::kAwaitHello && hello_v1 && challenge,
              "awaiting auth only after a version 1 hello, with a secret");
        answered_nonce = hello->client_nonce;
        break;
      case State::kAuthenticated:
        if (with_secret) {
          Check(before == State::kAwaitAuth && right_mac, "authenticated only with the right MAC");
          const auto* ack = std::get_if<Ack>(&step.reply);
          Check(ack && ack->acked_sequence == m.sequence, "the right MAC is acked");
        } else {
          Check(before == State::kAwaitHello && hello_v1 && challenge, "no secret: a v1 hello opens");
        }
        Check(!step.wrong_mac, "no wrong_mac on success");
        break;
      case State::kFailed: {
        Check(!right_mac, "the right MAC is never refused");
        const auto* e = std::get_if<Error>(&step.reply);
        Check(e && e->rejected_sequence == m.sequence, "a failure answers with an Error of its sequence");
        Check(e->code == ErrorCode::kNotAuthenticated || e->code == ErrorCode::kUnsupportedVersion ||
                  e->code == ErrorCode::kAuthFailed,
              "a handshake error code");
        Check(step.wrong_mac == (e->code == ErrorCode::kAuthFailed), "wrong_mac exactly for auth_failed");
        Check(step.wrong_mac == (auth != nullptr && before == State::kAwaitAuth),
              "auth_failed only for an Auth after the challenge");
        break;
      }
    }
  }
  return 0;
}
