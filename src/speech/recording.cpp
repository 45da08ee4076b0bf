#include "speech/recording.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "speech/dtw.h"
#include "speech/mfcc.h"

namespace facerig::speech {

namespace {

// Seconds of a sound above its noise floor: frames within 35 dB of its loudest (and above -60 dBFS).
double speech_seconds(const Audio& a, const FeatureOptions& fo) {
  const std::vector<float> e = frame_energy_db(a.samples, a.sample_rate, fo);
  if (e.empty()) return 0;
  const float top = *std::max_element(e.begin(), e.end());
  const auto voiced = std::count_if(e.begin(), e.end(), [&](float v) { return v > top - 35 && v > -60; });
  return double(voiced) * fo.hop_s;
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

Warp warp_between(const Audio& a, const Audio& b, double* path_cost) {
  const FeatureOptions fo;
  const Eigen::MatrixXf A = mfcc(a.samples, a.sample_rate, fo), B = mfcc(b.samples, b.sample_rate, fo);
  if (A.rows() < 2 || B.rows() < 2) throw Error("speech: a sound shorter than two 10 ms frames cannot be aligned");
  const DtwPath path = dtw(A, B);
  if (path_cost) *path_cost = path.cost;
  // Per frame of a, the first and last frame of b the path pairs it with.
  std::vector<int> first(std::size_t(A.rows()), int(B.rows())), last(std::size_t(A.rows()), -1);
  for (const auto& [i, j] : path.steps) {
    first[std::size_t(i)] = std::min(first[std::size_t(i)], j);
    last[std::size_t(i)] = std::max(last[std::size_t(i)], j);
  }
  // Frame f spans positions [f, f + 1); the boundary before a's frame i lies midway between the
  // end of b's frames paired with i - 1 and the start of those paired with i (exact when they
  // abut; the middle of a shared frame otherwise).
  Warp w;
  w.hop_s = fo.hop_s;
  w.offset_s = (fo.window_s - fo.hop_s) / 2;
  w.boundary.resize(std::size_t(A.rows()) + 1);
  w.boundary.front() = 0;
  w.boundary.back() = double(B.rows());
  for (std::size_t i = 1; i < std::size_t(A.rows()); ++i) w.boundary[i] = (double(last[i - 1]) + 1 + double(first[i])) / 2;
  for (std::size_t i = 1; i < w.boundary.size(); ++i) w.boundary[i] = std::max(w.boundary[i], w.boundary[i - 1]);
  return w;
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
  out.speech_seconds = speech_seconds(rec, fo);
  out.synthetic_seconds = speech_seconds(syn, fo);
  const double ratio = out.synthetic_seconds / std::max(1e-3, out.speech_seconds);
  if (ratio > o.length_ratio || ratio < 1 / o.length_ratio)
    throw Error(source + ": the transcript takes about " + seconds(out.synthetic_seconds) + " to say, the recording holds " +
                seconds(out.speech_seconds) + " of speech: is it this recording's transcript?");

  const Warp warp = warp_between(syn, rec, &out.path_cost);
  out.speech.sample_rate = recording.sample_rate;
  out.speech.samples = to_pcm16(recording);
  out.speech.language = language;
  const double end = out.speech.duration();
  for (const auto& p : out.synthetic.phonemes) out.speech.phonemes.push_back({p.phoneme, std::clamp(warp(p.time), 0.0, end)});
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace facerig::speech
