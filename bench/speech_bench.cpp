// Speech without the video: espeak-ng synthesis, cues and the weight tracks of a paragraph,
// as seconds of speech per second of compute (aim: at least 50 times realtime).
// Run: build/bench/speech_bench
#include <benchmark/benchmark.h>

#include "speech/tts.h"
#include "speech/visemes.h"

using namespace facerig;

namespace {

const char* kEnglish =
    "The seed system's speech application lets a user type a phrase and watch the face say it. "
    "Viseme shapes come from an artificial head, and their displacements make real faces speak.";
const char* kPortuguese =
    "O sistema permite que o usuário digite uma frase e veja o rosto dizê-la. As formas dos visemas "
    "vêm de uma cabeça artificial, e seus deslocamentos fazem rostos reais falarem.";

void run(benchmark::State& state, const char* text, const char* lang) {
  double audio = 0;
  for (auto _ : state) {
    const speech::Speech s = speech::synthesise(text, lang);
    const auto tracks = speech::motion_tracks(s, speech::cues_of(s));
    benchmark::DoNotOptimize(tracks.frames);
    audio += s.duration();
  }
  state.counters["x_realtime"] = benchmark::Counter(audio, benchmark::Counter::kIsRate);
}

void BM_SpeechEnglish(benchmark::State& state) { run(state, kEnglish, "en-us"); }
void BM_SpeechPortuguese(benchmark::State& state) { run(state, kPortuguese, "pt-br"); }

}  // namespace

BENCHMARK(BM_SpeechEnglish)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SpeechPortuguese)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
