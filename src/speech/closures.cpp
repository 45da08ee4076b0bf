#include "speech/closures.h"

#include <algorithm>
#include <cmath>

#include "speech/audio.h"

namespace facerig::speech {

std::vector<float> closure_energy(const std::vector<float>& samples, int rate, const ClosureOptions& o) {
  const int window = std::max(1, int(std::lround(o.window_s * rate))), hop = std::max(1, int(std::lround(o.hop_s * rate)));
  if (samples.size() < std::size_t(window)) return {};
  const std::size_t frames = (samples.size() - std::size_t(window)) / std::size_t(hop) + 1;
  std::vector<float> e(frames);
  for (std::size_t f = 0; f < frames; ++f) {
    double s = 0;
    for (int i = 0; i < window; ++i) {
      const std::size_t at = f * std::size_t(hop) + std::size_t(i);
      const double x = samples[at] - 0.97 * (at > 0 ? samples[at - 1] : 0.0f);
      s += x * x;
    }
    e[f] = float(10.0 * std::log10(s / window + 1e-10));
  }
  return e;
}

std::optional<Fall> steepest_fall(const std::vector<float>& e, double from, double to, const ClosureOptions& o) {
  const double centre = o.window_s / 2;
  const int half = std::max(1, int(std::lround(o.span_s / 2 / o.hop_s)));
  const int n = int(e.size());
  const int f0 = std::max(half, int(std::ceil((from - centre) / o.hop_s))), f1 = std::min(n - 1 - half, int(std::floor((to - centre) / o.hop_s)));
  std::optional<Fall> best;
  for (int f = f0; f <= f1; ++f) {
    const double fall = double(e[std::size_t(f - half)]) - double(e[std::size_t(f + half)]);
    if (fall >= o.min_fall_db && (!best || fall > best->db)) best = Fall{f * o.hop_s + centre, fall};
  }
  return best;
}

void move_stops_to_closures(Speech& s, const ClosureOptions& o) {
  const std::vector<float> e = closure_energy(from_pcm16(s.samples, s.sample_rate).samples, s.sample_rate, o);
  for (std::size_t i = 0; i < s.phonemes.size(); ++i) {
    auto& p = s.phonemes[i];
    if (p.phoneme != "p" && p.phoneme != "b") continue;
    const double earliest = i > 0 ? s.phonemes[i - 1].time + 0.005 : 0.0;
    if (const auto fall = steepest_fall(e, std::max(earliest, p.time - 0.08), p.time + 0.005, o); fall && fall->time < p.time)
      p.time = fall->time;
    else if (i == 0 || s.phonemes[i - 1].phoneme.starts_with("_"))  // after a pause: the closure is silent
      p.time = std::max(earliest, p.time - o.after_pause_s);
  }
}

}  // namespace facerig::speech
