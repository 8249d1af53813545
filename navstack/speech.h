// Where the stack's spoken messages go: espeak-ng WAV files in a run folder (scenarios/espeak_speech.h),
// a speaker on the rig, or a recording fake in tests.
#pragma once

#include <chrono>
#include <string>

namespace navstack {

class SpeechSink {
 public:
  virtual ~SpeechSink() = default;
  // Speaks `text` at `now` (the caller's clock). Must not block the loop for long. Not thread-safe.
  virtual void Say(const std::string& text, std::chrono::nanoseconds now) = 0;
};

}  // namespace navstack
