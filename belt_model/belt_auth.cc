#include "belt_model/belt_auth.h"

#include <nettle/hmac.h>
#include <nettle/memops.h>
#include <sys/random.h>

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

Mac AuthMac(const std::string& secret, const Nonce& server_nonce, const Nonce& client_nonce) {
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
  if (!secret.empty() && secret.back() == '\n') secret.pop_back();
  if (!secret.empty() && secret.back() == '\r') secret.pop_back();
  if (secret.size() < kMinSecretBytes) {
    throw wf::InputError("secret file " + path.string() + ": secret has " +
                         std::to_string(secret.size()) + " bytes, must have at least " +
                         std::to_string(kMinSecretBytes) +
                         " (e.g. head -c 32 /dev/urandom | base64 > FILE)");
  }
  return secret;
}

}  // namespace belt_model::protocol
