// Lip sync to a recorded voice (speech/recording.h): how well the phoneme boundaries land, and
// how fast, on recordings whose true boundaries are known.
//
// The "recordings" are espeak-ng speaking each sentence in other voices than the one the
// alignment uses (the variants f3, m3 and klatt: other formants, another synthesis method),
// changed in tempo (140 and 210 words a minute against 175: -20 %, +20 %) and pitch, with room
// reverberation (an exponentially decaying noise response, RT60 0.3 s) and noise at 20 dB SNR.
// The truth is that voice's own phoneme events; the error of a boundary is the distance
// between the aligned time and the true one. A second table does the same with festival's
// voices (another synthesiser), where it is installed. No recording of a real person is used.
//
// Run: build/bench/lipsync_bench            (the accuracy table, then the speed benchmarks)
//      build/bench/lipsync_bench --table-only [--festival]   (--festival: festival's voices too)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "core/stats.h"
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

// Festival (another synthesiser, with its own duration model: a diphone voice and an HTS one)
// says each English sentence, at its own tempo and stretched by +-20 %, clean and degraded.
// Its segment times are the truth for the phones whose symbols the two phone sets share and
// that shape the lips: p b m (closures) and f v. The k-th of a kind in festival's sequence is
// compared with the k-th in espeak-ng's; a sentence where their counts differ skips that kind.
// Skipped without festival (apt-get install festival festvox-kallpc16k festvox-us-slt-hts).
struct Segment {
  std::string phone;
  double start = 0;
};

// Festival's rendering of `text` in `voice` at `stretch` into `wav`, and its segments. Kept in
// /tmp/facerig-festival-cache by voice, stretch and text, so a rerun of the table takes
// seconds instead of minutes (festival starts once per sentence).
bool festival_say(const std::string& text, const std::string& voice, double stretch, const std::string& wav, std::vector<Segment>& out) {
  const std::string dir = "/tmp/facerig-festival-cache";
  char key[256];
  std::snprintf(key, sizeof key, "%s/%s-%.2f-%zx", dir.c_str(), voice.c_str(), stretch, std::hash<std::string>{}(text));
  const std::string cached_wav = std::string(key) + ".wav", cached_seg = std::string(key) + ".seg";
  out.clear();
  if (std::FILE* c = std::fopen(cached_seg.c_str(), "r")) {
    char name[64];
    double start = 0;
    while (std::fscanf(c, "%63s %lf", name, &start) == 2) out.push_back({name, start});
    std::fclose(c);
    if (!out.empty() && std::system(("cp '" + cached_wav + "' '" + wav + "'").c_str()) == 0) return true;
    out.clear();
  }
  const std::string scm = wav + ".scm";
  std::FILE* f = std::fopen(scm.c_str(), "w");
  if (!f) return false;
  std::fprintf(f, "(voice_%s)\n(Parameter.set 'Duration_Stretch %.2f)\n(set! utt (Utterance Text \"%s\"))\n(utt.synth utt)\n"
               "(utt.save.wave utt \"%s\" 'riff)\n(mapcar (lambda (s) (format t \"%%s %%f\\n\" (item.name s) (item.feat s \"end\"))) "
               "(utt.relation.items utt 'Segment))\n", voice.c_str(), stretch, text.c_str(), wav.c_str());
  std::fclose(f);
  std::FILE* p = popen(("festival -b '" + scm + "' 2>/dev/null").c_str(), "r");
  if (!p) return false;
  char name[64];
  double end = 0, prev = 0;
  while (std::fscanf(p, "%63s %lf", name, &end) == 2) {
    out.push_back({name, prev});
    prev = end;
  }
  if (pclose(p) != 0 || out.empty()) return false;
  if (std::system(("mkdir -p '" + dir + "' && cp '" + wav + "' '" + cached_wav + "'").c_str()) == 0)
    if (std::FILE* c = std::fopen(cached_seg.c_str(), "w")) {
      for (const auto& s : out) std::fprintf(c, "%s %.6f\n", s.phone.c_str(), s.start);
      std::fclose(c);
    }
  return true;
}

void festival_table() {
  if (std::system("festival --version >/dev/null 2>&1") != 0) {
    std::printf("festival: not installed, its table skipped\n");
    return;
  }
  std::printf("\n%-6s %-44s %7s %9s %9s %14s %11s\n", "lang", "festival recording", "bounds", "median", "p95", "p/b/m <= 40 ms", "median +-");
  const std::vector<std::string> kinds = {"p", "b", "m", "f", "v"};
  std::vector<double> all, all_bilabial;
  const bool quick = std::getenv("FACERIG_LIPSYNC_QUICK") != nullptr;  // one condition per voice
  for (const char* voice : {"kal_diphone", "cmu_us_slt_arctic_hts"})
    for (double stretch : {1.0, 1.2, 0.8})
      for (bool noisy : {false, true}) {
        if (quick && (stretch != 1.0 || noisy)) continue;
        std::vector<double> err, bilabial, signed_ms;
        unsigned seed = 1;
        for (const auto& text : kEnglish) {
          std::vector<Segment> truth;
          const std::string wav = "/tmp/facerig-lipsync-festival.wav";
          if (!festival_say(text, voice, stretch, wav, truth)) continue;
          speech::Audio rec = speech::read_audio(wav);
          if (noisy) rec = degrade(rec, 20, seed++);
          const speech::AlignedRecording a = speech::align_recording(rec, text, "en-us", "festival");
          for (const auto& k : kinds) {
            std::vector<double> t, g;
            for (const auto& s : truth) if (s.phone == k) t.push_back(s.start);
            for (const auto& p : a.speech.phonemes) if (p.phoneme == k) g.push_back(p.time);
            if (t.size() != g.size()) continue;
            for (std::size_t i = 0; i < t.size(); ++i) {
              err.push_back(1000 * std::abs(g[i] - t[i]));
              signed_ms.push_back(1000 * (g[i] - t[i]));
              if (k == "p" || k == "b" || k == "m") bilabial.push_back(err.back());
            }
          }
        }
        char name[96];
        std::snprintf(name, sizeof name, "%s %s%s", voice, stretch == 1.0 ? "as it speaks" : stretch > 1 ? "20 % slower" : "20 % faster",
                      noisy ? " +reverb +noise 20 dB" : "");
        std::printf("%-6s %-44s %7zu %6.1f ms %6.1f ms %14s %+8.1f ms\n", "en-us", name, err.size(), percentile(err, 0.5), percentile(err, 0.95),
                    within(bilabial, 40).c_str(), percentile(signed_ms, 0.5));
        all.insert(all.end(), err.begin(), err.end());
        all_bilabial.insert(all_bilabial.end(), bilabial.begin(), bilabial.end());
      }
  std::printf("%-6s %-44s %7zu %6.1f ms %6.1f ms %14s\n", "en-us", "ALL", all.size(), percentile(all, 0.5), percentile(all, 0.95),
              within(all_bilabial, 40).c_str());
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
  bool festival = false, only = false;
  for (int i = 1; i < argc; ++i) {
    festival = festival || std::strcmp(argv[i], "--festival") == 0;
    only = only || std::strcmp(argv[i], "--table-only") == 0;
  }
  table();
  if (festival) festival_table();  // (about 5 minutes: festival starts once per sentence)
  if (only) return 0;
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
