#include "speech/visemes.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.h"
#include "viseme_table.h"

namespace facerig::speech {

namespace {
const nlohmann::json& table() {
  static const nlohmann::json t = nlohmann::json::parse(kVisemeTableJson);
  return t;
}
}  // namespace

const std::vector<std::string>& viseme_names() {
  static const std::vector<std::string> names = table()["visemes"].get<std::vector<std::string>>();
  return names;
}

std::string viseme_of(const std::string& phoneme, const std::string& voice_in) {
  const auto& t = table();
  std::string voice = voice_in;
  if (t["aliases"].contains(voice)) voice = t["aliases"][voice].get<std::string>();
  if (!t["voices"].contains(voice)) {
    std::string have;
    for (const auto& [k, v] : t["voices"].items()) have += (have.empty() ? "" : ", ") + k;
    throw Error("speech: no viseme table for language \"" + voice_in + "\" (have: " + have + ")");
  }
  const auto& v = t["voices"][voice];
  if (v.contains(phoneme)) return v[phoneme].get<std::string>();
  std::string p = phoneme;
  while (!p.empty() && std::string(":#~&'0123456789,").find(p.back()) != std::string::npos) p.pop_back();
  while (!p.empty() && (p.front() == '\'' || p.front() == ',')) p.erase(p.begin());  // stress marks
  if (!p.empty() && v.contains(p)) return v[p].get<std::string>();
  if (!p.empty() && p[0] == '_') return "sil";
  if (!p.empty() && v.contains(p.substr(0, 1))) return v[p.substr(0, 1)].get<std::string>();
  return v["default"].get<std::string>();
}

std::vector<Cue> cues_of(const Speech& s) {
  std::vector<Cue> cues;
  const double end = s.duration();
  double t = 0;
  for (std::size_t i = 0; i < s.phonemes.size(); ++i) {
    const double start = s.phonemes[i].time;
    const double stop = i + 1 < s.phonemes.size() ? s.phonemes[i + 1].time : end;
    if (stop - start < 1e-3) continue;  // (near) zero-length events add nothing: the previous cue runs on
    if (cues.empty() && start > 0) cues.push_back({0, start, "sil", "_"});
    if (!cues.empty()) cues.back().end = start;  // no gaps
    cues.push_back({start, stop, viseme_of(s.phonemes[i].phoneme, s.language), s.phonemes[i].phoneme});
    t = stop;
  }
  if (cues.empty()) cues.push_back({0, end, "sil", "_"});
  if (t < end) {
    if (cues.back().viseme == "sil")
      cues.back().end = end;
    else
      cues.push_back({t, end, "sil", "_"});
  }
  cues.back().end = end;
  return cues;
}

namespace {
// Cohen-Massaro style dominance: alpha inside the middle half of the cue, then decaying
// exponentially with its distance, faster for the lips' closures.
struct Dominance {
  double alpha, tau;
};
Dominance dominance_of(const std::string& v) {
  if (v == "PP" || v == "FF") return {8.0, 0.025};
  if (v == "sil") return {1.0, 0.06};
  if (v == "aa" || v == "E" || v == "I" || v == "O" || v == "U") return {1.0, 0.07};
  return {1.5, 0.045};
}
}  // namespace

Tracks motion_tracks(const Speech& s, const std::vector<Cue>& cues, const MotionOptions& o) {
  if (!(o.fps > 0 && o.fps <= 240)) throw Error("speech: fps must be above 0 and at most 240");
  Tracks tr;
  tr.fps = o.fps;
  const double duration = s.duration();
  tr.frames = int(std::floor(duration * o.fps + 1e-9)) + 1;
  const auto& names = viseme_names();
  for (const auto& v : names)
    if (v != "sil") tr.weights["viseme_" + v].assign(std::size_t(tr.frames), 0.0);
  for (int f = 0; f < tr.frames; ++f) {
    const double t = f / o.fps;
    double total = 0;
    std::map<std::string, double> sum;
    for (const Cue& c : cues) {
      const Dominance d = dominance_of(c.viseme);
      const double centre = 0.5 * (c.start + c.end), half = 0.25 * (c.end - c.start);
      const double dist = std::max(0.0, std::abs(t - centre) - half);
      if (dist > 12 * d.tau) continue;
      const double w = d.alpha * std::exp(-dist / d.tau);
      total += w;
      sum[c.viseme] += w;
    }
    if (total <= 0) continue;
    for (const auto& [v, w] : sum)
      if (v != "sil") tr.weights["viseme_" + v][std::size_t(f)] = w / total;
  }
  // Lips close fully at every bilabial: the frame nearest its centre and those in its middle.
  auto& pp = tr.weights["viseme_PP"];
  for (const Cue& c : cues) {
    if (c.viseme != "PP") continue;
    const double centre = 0.5 * (c.start + c.end);
    int lo = int(std::ceil((centre - 0.25 * (c.end - c.start)) * o.fps)), hi = int(std::floor((centre + 0.25 * (c.end - c.start)) * o.fps));
    const int nearest = int(std::lround(centre * o.fps));
    lo = std::min(lo, nearest);
    hi = std::max(hi, nearest);
    for (int f = std::max(0, lo); f <= std::min(tr.frames - 1, hi); ++f) {
      for (auto& [name, w] : tr.weights) w[std::size_t(f)] = 0;
      pp[std::size_t(f)] = 1;
    }
  }
  // Blinks: 2-6 s apart (seeded), 80 ms closing, 40 ms shut, 160 ms opening.
  if (o.blink) {
    auto& eyes = tr.weights["eyes_closed"];
    eyes.assign(std::size_t(tr.frames), 0.0);
    std::mt19937 rng(o.seed);
    std::uniform_real_distribution<double> first(0.4, 2.0), gap(2.0, 6.0);
    for (double b = first(rng); b < duration; b += gap(rng))
      for (int f = 0; f < tr.frames; ++f) {
        const double u = f / o.fps - b;
        double w = 0;
        if (u >= 0 && u < 0.08) w = u / 0.08;
        else if (u >= 0.08 && u < 0.12) w = 1;
        else if (u >= 0.12 && u < 0.28) w = 1 - (u - 0.12) / 0.16;
        eyes[std::size_t(f)] = std::max(eyes[std::size_t(f)], w);
      }
  }
  // The expression, held with 0.3 s ramps, eased off while the lips close.
  for (const auto& [name, weight] : o.expression) {
    auto& e = tr.weights[name];
    e.assign(std::size_t(tr.frames), 0.0);
    for (int f = 0; f < tr.frames; ++f) {
      const double t = f / o.fps;
      const double ramp = std::clamp(std::min(t, duration - t) / 0.3, 0.0, 1.0);
      const double r = ramp * ramp * (3 - 2 * ramp);
      e[std::size_t(f)] = weight * r * (1 - 0.6 * pp[std::size_t(f)]);
    }
  }
  return tr;
}

}  // namespace facerig::speech
