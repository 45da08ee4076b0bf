// Text to speech with espeak-ng's C API: the audio and the phonemes as they are spoken.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace facerig::speech {

/// One phoneme event: espeak-ng's mnemonic ("p", "oU", "_:" for a pause) and when it starts.
struct PhonemeEvent {
  std::string phoneme;
  double time = 0;  // seconds from the start of the audio
};

struct Speech {
  std::vector<std::int16_t> samples;  // mono PCM
  int sample_rate = 22050;
  std::vector<PhonemeEvent> phonemes;  // in time order, all within the audio
  std::vector<double> word_starts;     // seconds: where each word begins (espeak-ng's word events)
  std::string language;
  double duration() const { return sample_rate > 0 ? double(samples.size()) / sample_rate : 0; }
};

/// How espeak-ng speaks: its defaults, or another voice (for measuring alignment against a
/// voice other than the one aligned with).
struct SynthesisOptions {
  int rate = 175;       // words per minute (espeak-ng's default)
  int pitch = 50;       // 0 to 100
  std::string variant;  // an espeak-ng voice variant ("f3", "m2", "klatt"...): language+variant
};

/// Synthesises UTF-8 `text` in `language` (an espeak-ng voice: "en-us", "pt-br", "pt", ...).
/// Throws facerig::Error for empty text, an unknown voice (naming it) or a synthesis failure.
/// espeak-ng keeps global state: calls are serialised.
Speech synthesise(const std::string& text, const std::string& language, const SynthesisOptions& options = {});

/// Writes 16-bit mono PCM WAV, atomically.
void write_wav(const std::filesystem::path& path, const Speech& speech);

}  // namespace facerig::speech
