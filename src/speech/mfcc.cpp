#include "speech/mfcc.h"

#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

namespace facerig::speech {

namespace {

double mel(double hz) { return 2595.0 * std::log10(1.0 + hz / 700.0); }
double hz(double m) { return 700.0 * (std::pow(10.0, m / 2595.0) - 1.0); }

struct Framing {
  int window = 0, hop = 0, frames = 0;
};

Framing framing(std::size_t n, int rate, const FeatureOptions& o) {
  Framing f;
  f.window = std::max(1, int(std::lround(o.window_s * rate)));
  f.hop = std::max(1, int(std::lround(o.hop_s * rate)));
  f.frames = n < std::size_t(f.window) ? 0 : int((n - std::size_t(f.window)) / std::size_t(f.hop)) + 1;
  return f;
}

}  // namespace

std::vector<float> frame_energy_db(const std::vector<float>& samples, int rate, const FeatureOptions& o) {
  const Framing fr = framing(samples.size(), rate, o);
  std::vector<float> e(std::size_t(fr.frames));
  for (int f = 0; f < fr.frames; ++f) {
    double s = 0;
    for (int i = 0; i < fr.window; ++i) {
      const double x = samples[std::size_t(f * fr.hop + i)];
      s += x * x;
    }
    e[std::size_t(f)] = float(10.0 * std::log10(s / fr.window + 1e-10));
  }
  return e;
}

Eigen::MatrixXf mfcc(const std::vector<float>& samples, int rate, const FeatureOptions& o) {
  const Framing fr = framing(samples.size(), rate, o);
  int nfft = 1;
  while (nfft < fr.window) nfft *= 2;
  const int bins = nfft / 2 + 1;
  // The mel filter bank: triangles evenly spaced on the mel scale.
  const double lo = mel(80.0), hi = mel(std::min(7600.0, rate / 2.0));
  std::vector<double> edges(std::size_t(o.filters) + 2);
  for (std::size_t i = 0; i < edges.size(); ++i) edges[i] = hz(lo + (hi - lo) * double(i) / double(o.filters + 1)) * nfft / rate;
  Eigen::MatrixXf bank = Eigen::MatrixXf::Zero(o.filters, bins);
  for (int m = 0; m < o.filters; ++m)
    for (int k = 0; k < bins; ++k) {
      const double a = edges[std::size_t(m)], c = edges[std::size_t(m) + 1], b = edges[std::size_t(m) + 2];
      const double w = k < c ? (k - a) / (c - a) : (b - k) / (b - c);
      if (w > 0) bank(m, k) = float(w);
    }
  // DCT-II rows 1..coefficients.
  Eigen::MatrixXf dct(o.coefficients, o.filters);
  for (int c = 0; c < o.coefficients; ++c)
    for (int m = 0; m < o.filters; ++m)
      dct(c, m) = float(std::cos(std::numbers::pi * (c + 1) * (m + 0.5) / o.filters) * std::sqrt(2.0 / o.filters));
  std::vector<float> hamming(std::size_t(fr.window));
  for (int i = 0; i < fr.window; ++i) hamming[std::size_t(i)] = float(0.54 - 0.46 * std::cos(2 * std::numbers::pi * i / std::max(1, fr.window - 1)));

  const int base = 1 + o.coefficients;
  Eigen::MatrixXf X(fr.frames, o.deltas ? 2 * base : base);
  const bool masking = o.forward_masking > 0;
  // The log energy: the masked bands' sum with forward masking, else the frame's own.
  const std::vector<float> energy = masking ? std::vector<float>() : frame_energy_db(samples, rate, o);
  Eigen::FFT<float> fft;
  std::vector<float> buf(static_cast<std::size_t>(nfft));
  std::vector<std::complex<float>> spec;
  Eigen::VectorXf power(bins);
  // Forward masking per band: mask(f) = sum over k >= delay of fade^k band(f - k), kept
  // recursively (mask(f) = fade mask(f - 1) + fade^delay band(f - delay)); the last `delay`
  // frames' bands in a ring.
  const int delay = std::max(1, int(std::lround(o.masking_delay_s / o.hop_s)));
  const float fade = float(std::exp(-o.hop_s / std::max(1e-3, o.masking_tau_s)));
  const float fade_delay = std::pow(fade, float(delay));
  Eigen::MatrixXf recent = Eigen::MatrixXf::Zero(o.filters, masking ? delay : 0);
  Eigen::VectorXf mask = Eigen::VectorXf::Zero(o.filters);
  for (int f = 0; f < fr.frames; ++f) {
    std::fill(buf.begin(), buf.end(), 0.0f);
    // Pre-emphasis (0.97) then the window.
    for (int i = 0; i < fr.window; ++i) {
      const std::size_t at = std::size_t(f * fr.hop + i);
      const float prev = at > 0 ? samples[at - 1] : 0.0f;
      buf[std::size_t(i)] = (samples[at] - 0.97f * prev) * hamming[std::size_t(i)];
    }
    fft.fwd(spec, buf);
    for (int k = 0; k < bins; ++k) power(k) = std::norm(spec[std::size_t(k)]);
    Eigen::VectorXf band = bank * power;
    if (masking) {
      mask *= fade;
      mask += fade_delay * recent.col(f % delay);  // band(f - delay), zeros before the start
      recent.col(f % delay) = band;
      band = (band - float(o.forward_masking) * mask).cwiseMax(0.1f * band);
    }
    const Eigen::VectorXf logmel = (band.array() + 1e-10f).log();
    X(f, 0) = masking ? float(10.0 * std::log10(double(band.sum()) + 1e-10)) : energy[std::size_t(f)];
    X.row(f).segment(1, o.coefficients) = (dct * logmel).transpose();
  }
  if (o.deltas && fr.frames > 0) {
    // d_t = sum_{k=1,2} k (c_{t+k} - c_{t-k}) / (2 (1 + 4)), ends clamped.
    for (int f = 0; f < fr.frames; ++f) {
      Eigen::RowVectorXf d = Eigen::RowVectorXf::Zero(base);
      for (int k = 1; k <= 2; ++k) {
        const int a = std::min(fr.frames - 1, f + k), b = std::max(0, f - k);
        d += float(k) * (X.row(a).head(base) - X.row(b).head(base));
      }
      X.row(f).tail(base) = d / 10.0f;
    }
  }
  if (o.normalise && fr.frames > 1) {
    const Eigen::RowVectorXf mean = X.colwise().mean();
    X.rowwise() -= mean;
    const Eigen::RowVectorXf sd = (X.array().square().colwise().sum() / float(fr.frames)).sqrt().max(1e-6f);
    X.array().rowwise() /= sd.array();
  }
  return X;
}

}  // namespace facerig::speech
