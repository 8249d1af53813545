#include "scenarios/espeak_speech.h"

#include <cstdio>
#include <cstring>

#include <espeak-ng/speak_lib.h>

#include "common/atomic_file.h"

namespace scenarios {
namespace {

// espeak-ng hands synthesised audio to one process-wide callback.
std::vector<short>* g_samples = nullptr;

int Collect(short* wav, int n, espeak_EVENT*) {
  if (wav && n > 0 && g_samples) g_samples->insert(g_samples->end(), wav, wav + n);
  return 0;
}

void Put32(std::string& s, uint32_t v) { for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff)); }
void Put16(std::string& s, uint16_t v) { for (int i = 0; i < 2; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff)); }

}  // namespace

std::string WavBytes(const std::vector<short>& samples, int rate) {
  std::string s = "RIFF";
  const uint32_t data = static_cast<uint32_t>(samples.size() * 2);
  Put32(s, 36 + data);
  s += "WAVEfmt ";
  Put32(s, 16);
  Put16(s, 1);  // PCM
  Put16(s, 1);  // mono
  Put32(s, rate);
  Put32(s, rate * 2);
  Put16(s, 2);
  Put16(s, 16);
  s += "data";
  Put32(s, data);
  for (short v : samples) Put16(s, static_cast<uint16_t>(v));
  return s;
}

EspeakSpeech::EspeakSpeech(const std::filesystem::path& dir, bool synthesise) : dir_(dir) {
  if (!synthesise) return;
  wf::EnsureWritableDirectory(dir_);
  const int rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr, espeakINITIALIZE_DONT_EXIT);
  if (rate <= 0) {
    error_ = "espeak-ng could not start (is espeak-ng-data installed?)";
    return;
  }
  sample_rate_hz_ = rate;
  espeak_SetSynthCallback(Collect);
  if (espeak_SetVoiceByName("en") != EE_OK) {
    error_ = "espeak-ng has no English voice";
    return;
  }
  ready_ = true;
}

EspeakSpeech::~EspeakSpeech() {
  if (ready_) espeak_Terminate();
}

void EspeakSpeech::Say(const std::string& text, std::chrono::nanoseconds now) {
  SpokenMessage m{now, text, {}, 0.0};
  if (ready_) {
    std::vector<short> samples;
    g_samples = &samples;
    const espeak_ERROR err = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0,
                                          espeakCHARS_UTF8, nullptr, nullptr);
    espeak_Synchronize();
    g_samples = nullptr;
    if (err == EE_OK && !samples.empty()) {
      char name[32];
      std::snprintf(name, sizeof(name), "voice_%03zu.wav", messages_.size());
      m.wav = dir_ / name;
      m.duration_s = static_cast<double>(samples.size()) / sample_rate_hz_;
      wf::WriteFileAtomically(m.wav, WavBytes(samples, sample_rate_hz_));
    }
  }
  messages_.push_back(std::move(m));
}

}  // namespace scenarios
