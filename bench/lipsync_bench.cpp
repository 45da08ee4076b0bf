// Lip sync to a recorded voice (speech/recording.h): how well the phoneme boundaries land, and
// how fast, on recordings whose true boundaries are known.
//
// The "recordings" are espeak-ng speaking each sentence in other voices than the one the
// alignment uses (the variants f3, m3 and klatt: other formants, another synthesis method),
// changed in tempo (140 and 210 words a minute against 175: -20 %, +20 %) and pitch, with room
// reverberation (an exponentially decaying noise response, RT60 0.3 s) and noise at 20 dB SNR.
// The truth is that voice's own phoneme events; the error of a boundary is the distance
// between the aligned time and the true one. A voice of another synthesiser (festival, flite)
// would be a harder test; they were not installed here. No recording of a real person is used.
//
// Run: build/bench/lipsync_bench            (the accuracy table, then the speed benchmarks)
//      build/bench/lipsync_bench --table-only
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "speech/audio.h"
#include "speech/recording.h"
#include "speech/tts.h"

using namespace facerig;

namespace {

const std::vector<std::string> kEnglish = {
    "The birch canoe slid on the smooth planks.",
    "Glue the sheet to the dark blue background.",
    "It's easy to tell the depth of a well.",
    "These days a chicken leg is a rare dish.",
    "Rice is often served in round bowls.",
    "The juice of lemons makes fine punch.",
    "Please bring me the map before we leave the boat.",
    "My mother baked a big apple pie for the party.",
};
const std::vector<std::string> kPortuguese = {
    "O menino comeu a maçã verde na praia.",
    "A professora abriu a janela da sala de aula.",
    "Meu pai bebe café preto todas as manhãs.",
    "Amanhã vamos passear de barco no rio.",
    "O cachorro dormiu perto da porta de madeira.",
    "Ela comprou pão, manteiga e bolo na padaria.",
    "Por favor, mande a mensagem para a minha mãe.",
    "Bom dia, tudo bem com você?",
};

struct Condition {
  std::string name;
  speech::SynthesisOptions voice;
  bool noisy = false;
};

std::vector<Condition> conditions() {
  std::vector<Condition> c;
  for (const char* v : {"f3", "m3", "klatt"})
    for (int rate : {140, 210})
      for (bool noisy : {false, true}) {
        speech::SynthesisOptions o;
        o.variant = v;
        o.rate = rate;
        o.pitch = rate == 140 ? 35 : 65;
        c.push_back({std::string(v) + (rate == 140 ? " slow low" : " fast high") + (noisy ? " +reverb +noise 20 dB" : ""), o, noisy});
      }
  return c;
}

// Room reverberation (RT60 0.3 s, 30 % wet) then noise at `snr_db` below the speech's power.
speech::Audio degrade(const speech::Audio& clean, double snr_db, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0, 1);
  const int n_ir = int(0.3 * clean.sample_rate);
  std::vector<float> ir(static_cast<std::size_t>(n_ir));
  for (int i = 0; i < n_ir; ++i) ir[std::size_t(i)] = g(rng) * float(std::pow(10.0, -3.0 * i / n_ir));  // -60 dB at RT60
  double irn = 0;
  for (float v : ir) irn += double(v) * v;
  for (float& v : ir) v = float(v / std::sqrt(irn));
  speech::Audio out = clean;
  // Sparse convolution (every 8th tap, scaled) keeps this quick; reverberation is a smear.
  for (std::size_t i = 0; i < clean.samples.size(); ++i) {
    double wet = 0;
    for (int k = 0; k < n_ir && k <= int(i); k += 8) wet += double(ir[std::size_t(k)]) * clean.samples[i - std::size_t(k)];
    out.samples[i] = float(clean.samples[i] + 0.3 * std::sqrt(8.0) * wet);
  }
  double power = 0;
  for (float v : clean.samples) power += double(v) * v;
  power /= double(std::max<std::size_t>(1, clean.samples.size()));
  const double sigma = std::sqrt(power / std::pow(10.0, snr_db / 10));
  for (float& v : out.samples) v += float(sigma * g(rng));
  return out;
}

struct Result {
  std::vector<double> errors_ms;
  std::vector<double> bilabial_ms;  // the onsets of p, b, m: where the lips must close
  double audio_s = 0, align_ms = 0;
  int skipped = 0;
};

// Every phoneme boundary of `text` said by `cond`'s voice, aligned with the default voice.
void measure(const std::string& text, const std::string& lang, const Condition& cond, unsigned seed, Result& r) {
  const speech::Speech truth = speech::synthesise(text, lang, cond.voice);
  speech::Audio rec = speech::from_pcm16(truth.samples, truth.sample_rate);
  if (cond.noisy) rec = degrade(rec, 20, seed);
  const speech::AlignedRecording a = speech::align_recording(rec, text, lang, "bench");
  r.audio_s += rec.duration();
  r.align_ms += a.ms;
  const auto& got = a.speech.phonemes;
  if (got.size() != truth.phonemes.size()) {  // another phoneme sequence: not comparable
    ++r.skipped;
    return;
  }
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (got[i].phoneme != truth.phonemes[i].phoneme) {
      ++r.skipped;
      return;
    }
  }
  for (std::size_t i = 1; i < got.size(); ++i) {
    const double e = 1000 * std::abs(got[i].time - truth.phonemes[i].time);
    r.errors_ms.push_back(e);
    const std::string& p = truth.phonemes[i].phoneme;
    if (p == "p" || p == "b" || p == "m") r.bilabial_ms.push_back(e);
  }
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5))];
}

std::string within(const std::vector<double>& v, double ms) {
  return std::to_string(std::count_if(v.begin(), v.end(), [&](double e) { return e <= ms; })) + "/" + std::to_string(v.size());
}

void table() {
  std::printf("%-6s %-34s %7s %9s %9s %9s %8s %14s\n", "lang", "recording", "bounds", "median", "p95", "mean", "x real", "p/b/m <= 40 ms");
  for (const auto& [lang, sentences] : {std::pair{std::string("en-us"), kEnglish}, std::pair{std::string("pt-br"), kPortuguese}}) {
    Result all;
    for (const Condition& c : conditions()) {
      Result r;
      unsigned seed = 1;
      for (const auto& s : sentences) measure(s, lang, c, seed++, r);
      double mean = 0;
      for (double e : r.errors_ms) mean += e / double(std::max<std::size_t>(1, r.errors_ms.size()));
      std::printf("%-6s %-34s %7zu %6.1f ms %6.1f ms %6.1f ms %7.0fx %9s%s\n", lang.c_str(), c.name.c_str(), r.errors_ms.size(),
                  percentile(r.errors_ms, 0.5), percentile(r.errors_ms, 0.95), mean, r.audio_s / (r.align_ms / 1000),
                  within(r.bilabial_ms, 40).c_str(), r.skipped ? (" (" + std::to_string(r.skipped) + " skipped)").c_str() : "");
      all.errors_ms.insert(all.errors_ms.end(), r.errors_ms.begin(), r.errors_ms.end());
      all.bilabial_ms.insert(all.bilabial_ms.end(), r.bilabial_ms.begin(), r.bilabial_ms.end());
      all.audio_s += r.audio_s;
      all.align_ms += r.align_ms;
    }
    std::printf("%-6s %-34s %7zu %6.1f ms %6.1f ms %9s %7.0fx %9s\n", lang.c_str(), "ALL", all.errors_ms.size(), percentile(all.errors_ms, 0.5),
                percentile(all.errors_ms, 0.95), "", all.audio_s / (all.align_ms / 1000), within(all.bilabial_ms, 40).c_str());
  }
  std::fflush(stdout);
}

// Speed: one sentence (about 3 s) aligned, as seconds of audio per second.
void BM_AlignRecording(benchmark::State& state, const std::string& lang, const std::string& text) {
  speech::SynthesisOptions o;
  o.variant = "f3";
  o.rate = 150;
  const speech::Speech v = speech::synthesise(text, lang, o);
  const speech::Audio rec = degrade(speech::from_pcm16(v.samples, v.sample_rate), 20, 3);
  double audio = 0;
  for (auto _ : state) {
    const auto a = speech::align_recording(rec, text, lang, "bench");
    benchmark::DoNotOptimize(a.speech.phonemes.size());
    audio += rec.duration();
  }
  state.counters["x_realtime"] = benchmark::Counter(audio, benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK_CAPTURE(BM_AlignRecording, english, std::string("en-us"), kEnglish[6])->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_AlignRecording, portuguese, std::string("pt-br"), kPortuguese[6])->Unit(benchmark::kMillisecond)->UseRealTime();

int main(int argc, char** argv) {
  table();
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--table-only") == 0) return 0;
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
