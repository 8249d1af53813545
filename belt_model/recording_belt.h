// A fake Belt for tests: records every command and heartbeat with its time. Validation is the base
// class's (a bad command throws and is not recorded). Not thread-safe.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "belt_model/belt.h"

namespace belt_model {

class RecordingBelt : public Belt {
 public:
  struct Entry {
    BeltCommand command;
    std::chrono::nanoseconds time{0};
  };

  explicit RecordingBelt(int motor_count = 6) : motor_count_(motor_count) {}

  int motor_count() const override { return motor_count_; }
  std::string name() const override { return "recording belt"; }

  const std::vector<Entry>& commands() const { return commands_; }
  const std::vector<std::chrono::nanoseconds>& heartbeats() const { return heartbeats_; }
  // The last command sent, or kOff when none was.
  BeltCommand last() const { return commands_.empty() ? BeltCommand{} : commands_.back().command; }
  // Number of recorded commands that differ from the one before them.
  long changes() const;
  void Clear() {
    commands_.clear();
    heartbeats_.clear();
  }

 private:
  void DoSend(const BeltCommand& command, std::chrono::nanoseconds now) override {
    commands_.push_back({command, now});
  }
  void DoHeartbeat(std::chrono::nanoseconds now) override { heartbeats_.push_back(now); }

  int motor_count_;
  std::vector<Entry> commands_;
  std::vector<std::chrono::nanoseconds> heartbeats_;
};

}  // namespace belt_model
