// Writes the seed corpus for belt_protocol_fuzz: one valid frame of every message type, a few
// sessions (several frames back to back) and typical broken frames. Usage: make_seeds DIR
#include <cstdint>
#include <span>
#include <vector>

#include "belt_model/belt_protocol.h"
#include "fuzz/seed_writer.h"

using namespace belt_model;
using namespace belt_model::protocol;

int main(int argc, char** argv) {
  fuzz::SeedWriter seeds(argc, argv);

  Hello hello;
  hello.client_nonce.fill(0x5a);
  Challenge challenge;
  challenge.motor_count = 6;
  challenge.auth_required = true;
  challenge.heartbeat_timeout_ms = 400;
  challenge.server_nonce.fill(0xa5);
  Auth auth;
  auth.mac.fill(0x33);
  std::vector<MotorState> six;
  for (int i = 0; i < 6; ++i) six.push_back({i / 5.0, static_cast<Pulse>(i % 4)});
  const std::vector<Message> messages = {
      {1, hello},
      {2, challenge},
      {3, auth},
      {4, Command{{BeltCommand::Kind::kCue, six}}},
      {5, Command{{BeltCommand::Kind::kStop, {}}}},
      {6, Command{{BeltCommand::Kind::kTurnAround, {}}}},
      {7, Command{{BeltCommand::Kind::kOff, {}}}},
      {8, Command{{BeltCommand::Kind::kCue, std::vector<MotorState>(kMaxMotors, {1.0, Pulse::kFast})}}},
      {9, AllOff{}},
      {10, Heartbeat{}},
      {11, Ack{10}},
      {12, Error{ErrorCode::kOutOfRange, 4, "motors[0].intensity = 2: must be in [0, 1]"}},
  };
  std::vector<uint8_t> session;
  for (const Message& m : messages) {
    const std::vector<uint8_t> f = EncodeFrame(m);
    seeds.Write(f);
    session.insert(session.end(), f.begin(), f.end());
    std::vector<uint8_t> bad_crc = f;
    bad_crc.back() ^= 0x01;
    seeds.Write(bad_crc);
    seeds.Write(std::span(f).first(f.size() - 3));  // truncated
  }
  seeds.Write(session);
  std::vector<uint8_t> oversized = EncodeFrame({1, Heartbeat{}});
  oversized[10] = 0x01;
  oversized[11] = 0x01;
  seeds.Write(oversized);
  std::vector<uint8_t> version = EncodeFrame({1, Heartbeat{}});
  version[4] = 2;
  seeds.Write(version);
  seeds.Write("GET / HTTP/1.1");
  return seeds.Finish();
}
