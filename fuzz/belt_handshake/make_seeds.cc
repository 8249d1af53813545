// Writes the seed corpus for belt_handshake_fuzz: the byte streams a client sends, as the real client
// (NetworkBelt) encodes them, each after the flags byte: a full session with the right MAC (then a
// command and a heartbeat), wrong MACs, a replayed MAC for another nonce, wrong versions, frames out
// of order, and broken frames. Usage: make_seeds DIR
#include <cstdint>
#include <string>
#include <vector>

#include "belt_model/belt_auth.h"
#include "belt_model/belt_protocol.h"
#include "fuzz/belt_handshake/handshake_fuzz_fixture.h"
#include "fuzz/seed_writer.h"

using namespace belt_model;
using namespace belt_model::protocol;
using namespace belt_handshake_fuzz;

int main(int argc, char** argv) {
  fuzz::SeedWriter seeds(argc, argv);
  auto write = [&](uint8_t flags, const std::vector<Payload>& frames, bool truncate_last = false) {
    std::vector<uint8_t> bytes = {flags};
    uint32_t sequence = 1;
    for (const Payload& p : frames) {
      const std::vector<uint8_t> f = EncodeFrame({sequence++, p});
      bytes.insert(bytes.end(), f.begin(), f.end());
    }
    if (truncate_last) bytes.resize(bytes.size() - 3);
    seeds.Write(bytes);
  };

  Hello hello;
  for (size_t i = 0; i < hello.client_nonce.size(); ++i) hello.client_nonce[i] = static_cast<uint8_t>(i * 7);
  Hello other = hello;
  other.client_nonce[0] ^= 1;
  Hello v2 = hello;
  v2.client_version = 2;
  const Auth right{AuthMac(kSecret, ServerNonce(), hello.client_nonce)};
  Auth wrong = right;
  wrong.mac[31] ^= 0x80;
  const Auth zero{};
  BeltCommand cue{BeltCommand::Kind::kCue, {}};
  for (int i = 0; i < kMotorCount; ++i) cue.motors.push_back({i == 2 ? 1.0 : 0.0, Pulse::kSteady});

  for (uint8_t flags = 0; flags < 4; ++flags) {
    write(flags, {hello, right, Command{cue}, Heartbeat{}, AllOff{}});
    write(flags, {hello});
    write(flags, {hello, wrong});
    write(flags, {hello, zero});
    write(flags, {other, right});  // a MAC recorded for another connection's nonce
    write(flags, {v2, right});
    write(flags, {Command{cue}});
    write(flags, {right, hello});
    write(flags, {hello, hello, right});
    write(flags, {hello, Heartbeat{}});
    write(flags, {hello, right}, true);
  }
  const std::vector<uint8_t> garbage = {kFlagSecret, 'G', 'E', 'T', ' ', '/', ' ', 'H', 'T', 'T', 'P'};
  seeds.Write(garbage);
  return seeds.Finish();
}
