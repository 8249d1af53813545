// Authentication of belt clients: a shared secret proven by HMAC-SHA256 over fresh nonces.
//
// The secret never travels. The server sends a random nonce; the client answers with
// HMAC-SHA256(secret, "wayfinder-belt-auth-v1" || server_nonce || client_nonce); the server compares
// in constant time. What this does and does not protect against is in docs/belt_protocol.md
// ("Threat model"): it keeps other hosts on the network from driving the belt; it does not encrypt
// and does not protect a session against an attacker who can rewrite TCP traffic.
// Thread-safety: free functions without shared state.
#pragma once

#include <array>
#include <filesystem>
#include <string>

#include "belt_model/belt_protocol.h"

namespace belt_model::protocol {

inline constexpr size_t kMinSecretBytes = 16;

using Nonce = std::array<uint8_t, kNonceBytes>;
using Mac = std::array<uint8_t, kMacBytes>;

// From the kernel's CSPRNG (getrandom(2)): nonces must be unpredictable, so this is the one place
// that does not take a seeded generator. Throws wf::EnvironmentError if the kernel cannot supply it.
Nonce RandomNonce();

Mac AuthMac(const std::string& secret, const Nonce& server_nonce, const Nonce& client_nonce);

// Constant-time comparison (nettle's memeql_sec): the time taken does not depend on where they differ.
bool MacsEqual(const Mac& a, const Mac& b);

// Reads a secret file: its bytes less one trailing newline ("\n" or "\r\n"). Throws wf::InputError
// naming the file when it cannot be read, is shorter than kMinSecretBytes, or is readable or writable
// by group or others (chmod 600 it, as for an ssh key).
std::string ReadSecretFile(const std::filesystem::path& path);

}  // namespace belt_model::protocol
