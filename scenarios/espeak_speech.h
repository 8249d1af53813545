// navstack::SpeechSink that synthesises every message with espeak-ng (Debian's libespeak-ng) into a
// WAV file (16-bit mono PCM) in a folder: voice_000.wav, voice_001.wav, ... and keeps the list.
//
// espeak-ng has process-wide state: use one EspeakSpeech per process at a time (runs in parallel are
// separate processes). When espeak-ng cannot start (no voice data), messages are still recorded, with
// an empty wav path, and `error()` says why.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "navstack/speech.h"

namespace scenarios {

struct SpokenMessage {
  std::chrono::nanoseconds time{0};
  std::string text;
  std::filesystem::path wav;  // empty when not synthesised
  double duration_s = 0.0;
};

class EspeakSpeech : public navstack::SpeechSink {
 public:
  // `dir` is created; `synthesise` false records the text only.
  EspeakSpeech(const std::filesystem::path& dir, bool synthesise);
  ~EspeakSpeech() override;
  void Say(const std::string& text, std::chrono::nanoseconds now) override;
  const std::vector<SpokenMessage>& messages() const { return messages_; }
  const std::string& error() const { return error_; }

 private:
  std::filesystem::path dir_;
  bool ready_ = false;
  int sample_rate_hz_ = 22050;
  std::string error_;
  std::vector<SpokenMessage> messages_;
};

// A RIFF/WAVE file of 16-bit mono samples.
std::string WavBytes(const std::vector<short>& samples, int sample_rate_hz);

}  // namespace scenarios
