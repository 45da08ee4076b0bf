#include "speech/tts.h"

#include <espeak-ng/speak_lib.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <mutex>

#include "core/error.h"
#include "core/files.h"
#include "speech/closures.h"

namespace facerig::speech {

namespace {

std::mutex espeak_mutex;
int espeak_rate = 0;

struct Collect {
  Speech* speech;
};

int on_synth(short* wav, int n, espeak_EVENT* events) {
  if (!events) return 0;
  auto* c = static_cast<Collect*>(events->user_data);
  if (!c) return 0;
  if (wav && n > 0) c->speech->samples.insert(c->speech->samples.end(), wav, wav + n);
  for (espeak_EVENT* e = events; e->type != espeakEVENT_LIST_TERMINATED; ++e)
    if (e->type == espeakEVENT_PHONEME) {
      char name[9] = {0};
      std::memcpy(name, e->id.string, 8);
      c->speech->phonemes.push_back({name, e->audio_position / 1000.0});
    } else if (e->type == espeakEVENT_WORD) {
      c->speech->word_starts.push_back(e->audio_position / 1000.0);
    }
  return 0;  // continue
}

}  // namespace

Speech synthesise(const std::string& text, const std::string& language, const SynthesisOptions& o) {
  bool blank = true;
  for (unsigned char ch : text) blank = blank && (std::isspace(ch) != 0);
  if (blank) throw Error("speech: the text is empty");
  const std::lock_guard lock(espeak_mutex);
  if (espeak_rate <= 0) {
    espeak_rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr,
                                    espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_DONT_EXIT);
    if (espeak_rate <= 0) throw Error("speech: espeak-ng does not start (is espeak-ng-data installed? tools/setup.sh installs it)");
    espeak_SetSynthCallback(on_synth);
  }
  const std::string voice = o.variant.empty() ? language : language + "+" + o.variant;
  if (espeak_SetVoiceByName(voice.c_str()) != EE_OK)
    throw Error("speech: espeak-ng has no voice \"" + voice + "\" (try en-us, pt-br or pt)");
  // (Set every time: espeak-ng keeps them between calls.)
  espeak_SetParameter(espeakRATE, std::clamp(o.rate, 80, 450), 0);
  espeak_SetParameter(espeakPITCH, std::clamp(o.pitch, 0, 100), 0);
  Speech s;
  s.sample_rate = espeak_rate;
  s.language = language;
  Collect c{&s};
  const espeak_ERROR err = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0, espeakCHARS_UTF8, nullptr, &c);
  if (err != EE_OK) throw Error("speech: espeak-ng could not synthesise the text (error " + std::to_string(int(err)) + ")");
  espeak_Synchronize();
  if (s.samples.empty()) throw Error("speech: espeak-ng produced no audio for the text");
  // Events can be reported a little past the audio's end: keep them inside it.
  const double end = s.duration();
  for (auto& p : s.phonemes) p.time = std::clamp(p.time, 0.0, end);
  std::stable_sort(s.phonemes.begin(), s.phonemes.end(), [](const auto& a, const auto& b) { return a.time < b.time; });
  // Its stops come at their release: moved to where the lips close.
  move_stops_to_closures(s);
  return s;
}

void write_wav(const std::filesystem::path& path, const Speech& s) {
  std::string b;
  auto u32 = [&](std::uint32_t v) { b.append(reinterpret_cast<const char*>(&v), 4); };
  auto u16 = [&](std::uint16_t v) { b.append(reinterpret_cast<const char*>(&v), 2); };
  const auto data = std::uint32_t(s.samples.size() * 2);
  b += "RIFF";
  u32(36 + data);
  b += "WAVEfmt ";
  u32(16);
  u16(1);  // PCM
  u16(1);  // mono
  u32(std::uint32_t(s.sample_rate));
  u32(std::uint32_t(s.sample_rate) * 2);
  u16(2);
  u16(16);
  b += "data";
  u32(data);
  b.append(reinterpret_cast<const char*>(s.samples.data()), data);
  write_file_atomically(path, b);
}

}  // namespace facerig::speech
