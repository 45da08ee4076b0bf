// Spectral features of speech for alignment: mel-frequency cepstral coefficients (Davis and
// Mermelstein 1980) with log energy and their deltas, normalised per utterance (cepstral mean
// and variance normalisation), so that two voices saying the same words look alike.
#pragma once
#include <Eigen/Core>
#include <vector>

namespace facerig::speech {

struct FeatureOptions {
  double window_s = 0.025;  // Hamming window
  double hop_s = 0.010;     // one frame per 10 ms
  int filters = 26;         // triangular mel filters, 80 Hz to 7.6 kHz (or Nyquist)
  /// Cepstra c1..cN (c0 replaced by the log energy). Few: the higher cepstra carry the
  /// speaker's fine spectral detail, not the phoneme (bench/lipsync_bench, boundary errors):
  /// - espeak-ng's default voice aligned to its female variant f3: 95th percentile 99-135 ms
  ///   with 12 cepstra, 24-41 ms with 8, 22-34 ms with 6;
  /// - aligned to festival's voices (another synthesiser): median 52 ms with 8, 37 ms with 4
  ///   (p95 218 -> 168 ms), and the espeak-ng table improves too (p95 23.5 -> 19.5 ms)
  ///   (both measured before recording.cpp's warp began at the speech onset).
  int coefficients = 4;
  /// Forward masking (after Strope and Alwan 1997, "A model of dynamic auditory perception and
  /// its application to robust word recognition"): from each mel band's energy the band's own
  /// energy of `masking_delay_s` ago and before, fading with time constant `masking_tau_s`, is
  /// taken away `forward_masking` times (0: off), keeping at least a tenth (-10 dB). What the
  /// past predicts fades, what begins stands out: a sound's onset keeps its energy, its steady
  /// part and a room's tail after it lie up to 10 dB lower. Onsets are what two voices saying the
  /// same words share and what a room's reverberation leaves alone. The log energy is the bands'
  /// sum then. bench/lipsync_bench against festival: median 21.2 -> 14.9 ms (with reverberation
  /// and noise 19-32 -> 12-23 ms, and 14-29 -> 6-19 ms late), p95 77.5 -> 74.3 ms; the espeak-ng
  /// tables unchanged. docs/speech.md.
  double forward_masking = 1;
  double masking_tau_s = 0.045;
  double masking_delay_s = 0.05;
  bool deltas = true;       // append first differences (over +-2 frames)
  bool normalise = true;    // per-utterance mean 0, variance 1 per column
};

/// #frames by d features of mono `samples` at `sample_rate` Hz (d = 1 + coefficients, twice
/// that with deltas); frame f covers [f hop, f hop + window). Fewer samples than one window:
/// no rows.
Eigen::MatrixXf mfcc(const std::vector<float>& samples, int sample_rate, const FeatureOptions& options = {});

/// Per frame, the log energy in dB (10 log10 of the mean square), as mfcc frames them.
std::vector<float> frame_energy_db(const std::vector<float>& samples, int sample_rate, const FeatureOptions& options = {});

}  // namespace facerig::speech
