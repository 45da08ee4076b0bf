#include "speech/recording.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "core/error.h"
#include "speech/dtw.h"
#include "speech/mfcc.h"

namespace facerig::speech {

namespace {

// The frames of a sound that hold speech: above its noise floor (the 10th percentile of its
// frame energies, `e` in dB as frame_energy_db gives them) by 6 dB, within 40 dB of its
// loudest, and above -60 dBFS.
std::vector<bool> voiced_frames(const std::vector<float>& e) {
  std::vector<bool> v(e.size(), false);
  if (e.empty()) return v;
  std::vector<float> sorted = e;
  std::sort(sorted.begin(), sorted.end());
  const float floor = sorted[sorted.size() / 10], top = sorted.back();
  const float threshold = std::max({floor + 6.0f, top - 40.0f, -60.0f});
  for (std::size_t f = 0; f < e.size(); ++f) v[f] = e[f] > threshold;
  return v;
}

double speech_seconds(const std::vector<bool>& voiced, const FeatureOptions& fo) {
  return double(std::count(voiced.begin(), voiced.end(), true)) * fo.hop_s;
}

// The first and last frame of speech (two voiced frames in a row start it, two end it);
// the whole sound where there is none.
std::pair<int, int> speech_span(const std::vector<bool>& v, int frames) {
  const int n = std::min(frames, int(v.size()));
  int first = -1, last = -1;
  for (int f = 0; f + 1 < n; ++f)
    if (v[std::size_t(f)] && v[std::size_t(f) + 1]) {
      first = f;
      break;
    }
  for (int f = n - 1; f > 0; --f)
    if (v[std::size_t(f)] && v[std::size_t(f) - 1]) {
      last = f;
      break;
    }
  if (first < 0 || last - first < 2) return {0, frames - 1};
  return {first, last};
}

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", s);
  return b;
}

}  // namespace

double Warp::operator()(double t) const {
  if (boundary.size() < 2) return t;
  const double p = std::clamp((t - offset_s) / hop_s, 0.0, double(boundary.size() - 1));
  const auto i = std::size_t(std::floor(p));
  const double f = p - double(i), b0 = boundary[i], b1 = boundary[std::min(i + 1, boundary.size() - 1)];
  return (b0 + f * (b1 - b0)) * hop_s + offset_s;
}

namespace {

// Frame positions and times (the Warp's convention): frame f spans positions [f, f + 1), the
// hop-wide share of time centred on its window, so position p is the time p hop + this offset.
double frame_offset_s(const FeatureOptions& fo) { return (fo.window_s - fo.hop_s) / 2; }

// Pauses the speaker makes between words and the synthetic voice does not (festival's voices
// pause before "map" in "bring me the map": 135-200 ms of silence that the warp had paired with
// the nearest quiet frames of the synthetic voice, its m's murmur, so both m's of the phrase were
// 150-230 ms off). At the last two frames before each of a's words (a's span starting at frame
// a0, na frames) the path may stay across a silence of b (its span from b0, nb frames) at that
// silence's own distance from b's quiet: a pause at least `min_pause` frames long (a stop's
// closure is shorter). Measured in docs/speech.md (against festival, before the forward masking:
// p95 115 -> 78 ms; 80, 78 and 89 ms with 80, 120 and 200 ms as the shortest pause).
DtwPauses word_pauses(const std::vector<double>& a_word_starts, int min_pause, int a0, int na, const Eigen::MatrixXf& B,
                      const std::vector<bool>& voiced_b, int b0, int nb, const FeatureOptions& fo) {
  DtwPauses pauses;
  if (a_word_starts.empty() || min_pause <= 0) return pauses;
  pauses.a_may_pause.assign(std::size_t(na), false);
  for (double t : a_word_starts) {
    const int f = int(std::lround((t - frame_offset_s(fo)) / fo.hop_s)) - a0;  // the word's first frame in the span
    for (int k = f - 2; k < f; ++k)
      if (k >= 0 && k < na) pauses.a_may_pause[std::size_t(k)] = true;
  }
  Eigen::RowVectorXf quiet = Eigen::RowVectorXf::Zero(B.cols());
  int n_quiet = 0;
  for (int j = 0; j < int(B.rows()); ++j)
    if (!voiced_b[std::size_t(j)]) quiet += B.row(j), ++n_quiet;
  pauses.b_pause_cost.assign(std::size_t(nb), std::numeric_limits<float>::infinity());
  if (n_quiet == 0) return pauses;
  quiet /= float(n_quiet);
  for (int j = 0; j < nb;) {
    int k = j;
    while (k < nb && !voiced_b[std::size_t(b0 + k)]) ++k;
    if (k - j >= min_pause)
      for (int q = j; q < k; ++q) pauses.b_pause_cost[std::size_t(q)] = (B.row(b0 + q) - quiet).norm();
    j = std::max(k, j + 1);
  }
  return pauses;
}

// warp_between with the sounds' voiced frames (voiced_frames) already known.
Warp warp_voiced(const Audio& a, const Audio& b, const std::vector<bool>& voiced_a, const std::vector<bool>& voiced_b,
                 double* path_cost, const std::vector<double>& a_word_starts = {}, int min_pause = 0, int max_run = 0) {
  const FeatureOptions fo;
  const Eigen::MatrixXf A = mfcc(a.samples, a.sample_rate, fo), B = mfcc(b.samples, b.sample_rate, fo);
  if (A.rows() < 2 || B.rows() < 2) throw Error("speech: a sound shorter than two 10 ms frames cannot be aligned");
  // The warp runs from speech onset to speech end in both: the silence before and after is
  // not warped but shifted. (A leading pause the synthetic voice lacks was otherwise one long
  // stretch of the warp inside the first stop's closure, itself silent: against festival's
  // voices, utterance-initial p and m landed 190 ms early.)
  const auto [a0, a1] = speech_span(voiced_a, int(A.rows()));
  const auto [b0, b1] = speech_span(voiced_b, int(B.rows()));
  const int na = a1 - a0 + 1, nb = b1 - b0 + 1;
  const DtwPauses pauses = word_pauses(a_word_starts, min_pause, a0, na, B, voiced_b, b0, nb, fo);
  DtwOptions dto;
  dto.max_run = max_run;
  DtwPath path;
  try {
    path = dtw(A.middleRows(a0, na), B.middleRows(b0, nb), dto, pauses);
  } catch (const Error&) {
    if (max_run == 0) throw;
    path = dtw(A.middleRows(a0, na), B.middleRows(b0, nb), {}, pauses);  // tempos too far apart for the limit
  }
  if (path_cost) *path_cost = path.cost;
  // Per frame of a's span, the first and last frame of b's span the path pairs it with.
  std::vector<int> first(static_cast<std::size_t>(na), nb), last(static_cast<std::size_t>(na), -1);
  for (const auto& [i, j] : path.steps) {
    first[std::size_t(i)] = std::min(first[std::size_t(i)], j);
    last[std::size_t(i)] = std::max(last[std::size_t(i)], j);
  }
  // Frame f spans positions [f, f + 1); the boundary before a's frame i lies midway between the
  // end of b's frames paired with i - 1 and the start of those paired with i (exact when they
  // abut; the middle of a shared frame otherwise). Outside the spans: shifted by the onset
  // (before) or the end (after).
  Warp w;
  w.hop_s = fo.hop_s;
  w.offset_s = frame_offset_s(fo);
  w.boundary.resize(std::size_t(A.rows()) + 1);
  for (int i = 0; i <= int(A.rows()); ++i) {
    double p;
    if (i <= a0) p = double(b0) - double(a0 - i);
    else if (i > a1) p = double(b1 + 1) + double(i - a1 - 1);
    else p = double(b0) + (double(last[std::size_t(i - a0 - 1)]) + 1 + double(i - a0 < na ? first[std::size_t(i - a0)] : nb)) / 2;
    w.boundary[std::size_t(i)] = std::clamp(p, 0.0, double(B.rows()));
  }
  for (std::size_t i = 1; i < w.boundary.size(); ++i) w.boundary[i] = std::max(w.boundary[i], w.boundary[i - 1]);
  return w;
}

// The synthetic sound with the recording's noise: white noise added to bring its noise floor
// (the 2nd percentile of its 10 ms frame energies, scaled by the two sounds' mean power) up to
// the recording's, when the recording's is over 6 dB higher. A clean voice aligned to a noisy
// one pairs its silent closures with noise the features read as sound; with the noise matched
// (the "matched condition" of noisy speech recognition) they pair alike. bench/lipsync_bench:
// against festival's voices with reverberation and 20 dB noise the median went 25-41 -> 24-33
// ms per condition, all 12 conditions 22.5 -> 22.1 ms median, p95 137.7 -> 117.7 ms, p/b/m
// within 40 ms 199 -> 215 of 288; against espeak-ng's voices 4.0 / 26.5 -> 3.8 / 24.0 ms
// (English) and 3.8 / 20.5 -> 3.7 / 18.0 ms (Portuguese). (Matching the reverberation too, at
// the bench's own RT60, did not help: 214 of 288.)
Audio with_noise_of(const Audio& syn, const std::vector<float>& syn_energy_db, const Audio& rec,
                    const std::vector<float>& rec_energy_db) {
  Audio out = syn;
  auto mean_power = [](const std::vector<float>& x) {
    double p = 0;
    for (float v : x) p += double(v) * v;
    return p / double(std::max<std::size_t>(1, x.size()));
  };
  auto floor_of = [](std::vector<float> e) {
    if (e.empty()) return 0.0;
    std::nth_element(e.begin(), e.begin() + long(e.size() / 50), e.end());
    return std::pow(10.0, e[e.size() / 50] / 10.0);
  };
  const double rec_floor = floor_of(rec_energy_db) * mean_power(syn.samples) / std::max(1e-20, mean_power(rec.samples));
  const double syn_floor = floor_of(syn_energy_db);
  if (rec_floor < 4 * syn_floor) return out;  // the recording is no noisier than the synthetic sound
  std::mt19937 rng(7);
  std::normal_distribution<float> g(0, 1);
  const double sigma = std::sqrt(rec_floor - syn_floor);
  for (float& v : out.samples) v += float(sigma * g(rng));
  return out;
}

}  // namespace

Warp warp_between(const Audio& a, const Audio& b, double* path_cost) {
  const FeatureOptions fo;
  return warp_voiced(a, b, voiced_frames(frame_energy_db(a.samples, a.sample_rate, fo)),
                     voiced_frames(frame_energy_db(b.samples, b.sample_rate, fo)), path_cost);
}

AlignedRecording align_recording(const Audio& recording, const std::string& text, const std::string& language,
                                 const std::string& source, const RecordingOptions& o, const SynthesisOptions& voice) {
  const auto t0 = std::chrono::steady_clock::now();
  if (recording.duration() < 0.2) throw Error(source + ": the recording is " + seconds(recording.duration()) + " long: too short to align");
  if (recording.duration() > o.max_seconds)
    throw Error(source + ": the recording is " + seconds(recording.duration()) + " long; split it into lines of at most " +
                seconds(o.max_seconds) + " (the alignment's memory grows with the square of the length)");
  const Audio rec = resample(recording, o.feature_rate);
  const FeatureOptions fo;
  const std::vector<float> e = frame_energy_db(rec.samples, rec.sample_rate, fo);
  const float loudest = e.empty() ? -200.0f : *std::max_element(e.begin(), e.end());
  if (loudest < o.silence_dbfs)
    throw Error(source + ": the recording is silent (its loudest moment is " + std::to_string(int(std::lround(loudest))) + " dBFS)");

  AlignedRecording out;
  out.synthetic = synthesise(text, language, voice);
  const Audio syn = resample(from_pcm16(out.synthetic.samples, out.synthetic.sample_rate), o.feature_rate);
  // Each sound's frame energies once: for the silence check above, the lengths and the warp.
  const std::vector<bool> voiced_rec = voiced_frames(e);
  const std::vector<float> e_syn = frame_energy_db(syn.samples, syn.sample_rate, fo);
  const std::vector<bool> voiced_syn = voiced_frames(e_syn);
  out.speech_seconds = speech_seconds(voiced_rec, fo);
  out.synthetic_seconds = speech_seconds(voiced_syn, fo);
  const double ratio = out.synthetic_seconds / std::max(1e-3, out.speech_seconds);
  if (ratio > o.length_ratio || ratio < 1 / o.length_ratio)
    throw Error(source + ": the transcript takes about " + seconds(out.synthetic_seconds) + " to say, the recording holds " +
                seconds(out.speech_seconds) + " of speech: is it this recording's transcript?");

  // The warp between the synthetic sound, with the recording's noise, and the recording (each
  // sound's speech span from its own clean frames).
  const Warp warp = warp_voiced(with_noise_of(syn, e_syn, rec, e), rec, voiced_syn, voiced_rec, &out.path_cost,
                                out.synthetic.word_starts, int(std::lround(o.min_pause_s / fo.hop_s)), o.warp_max_run);
  out.speech.sample_rate = recording.sample_rate;
  out.speech.samples = to_pcm16(recording);
  out.speech.language = language;
  const double end = out.speech.duration();
  for (const auto& p : out.synthetic.phonemes) out.speech.phonemes.push_back({p.phoneme, std::clamp(warp(p.time), 0.0, end)});
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace facerig::speech
