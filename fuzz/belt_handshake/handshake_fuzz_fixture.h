// What belt_handshake_fuzz and its seed writer share: the server's secret and the fixed server nonce
// that stand in for RandomNonce(), so that seeds can carry a MAC the server accepts.
#pragma once

#include <string_view>

#include "belt_model/belt_auth.h"

namespace belt_handshake_fuzz {

inline constexpr std::string_view kSecret = "fuzz-belt-secret-0123456789";
inline constexpr uint8_t kMotorCount = 6;
inline constexpr uint16_t kHeartbeatTimeoutMs = 400;

inline belt_model::protocol::Nonce ServerNonce() {
  belt_model::protocol::Nonce n;
  for (size_t i = 0; i < n.size(); ++i) n[i] = static_cast<uint8_t>(0xa0 + i);
  return n;
}

// The input's first byte: which server, and whether the harness repairs the client's MACs.
inline constexpr uint8_t kFlagSecret = 1;     // the server has kSecret (else: loopback, no auth)
inline constexpr uint8_t kFlagRightMac = 2;   // replace each Auth's MAC by the right one

}  // namespace belt_handshake_fuzz
