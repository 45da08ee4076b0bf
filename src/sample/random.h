// Random numbers whose values are the same with every standard library: mt19937 (its
// output sequence is fixed by the standard) and our own uniform/normal on top of it,
// plus counter-based hashing for per-pixel noise that does not depend on thread order.
#pragma once
#include <cmath>
#include <cstdint>
#include <random>

namespace facerig::sample {

/// splitmix64 finaliser: a well-mixed 64-bit hash of x.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Hash of several integers (order matters).
inline std::uint64_t hash_of(std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0,
                             std::uint64_t d = 0) {
  return mix64(mix64(mix64(mix64(a) ^ b) ^ c) ^ d);
}

/// A double in [0, 1) from the top 53 bits of a hash.
inline double unit_of(std::uint64_t h) { return double(h >> 11) * 0x1.0p-53; }

/// Standard normal from a hash (Box-Muller on two derived uniforms).
inline double normal_of(std::uint64_t h) {
  const double u1 = 1.0 - unit_of(mix64(h ^ 0x5851F42D4C957F2Dull));  // (0, 1]
  const double u2 = unit_of(mix64(h ^ 0x14057B7EF767814Full));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

/// Sequential random numbers from mt19937 with portable distributions.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(static_cast<std::uint32_t>(mix64(seed) >> 32)) {}
  /// Uniform in [0, 1), 53 bits (genrand_res53).
  double uniform() {
    const auto a = static_cast<std::uint32_t>(g_() >> 5), b = static_cast<std::uint32_t>(g_() >> 6);
    return (double(a) * 67108864.0 + double(b)) * (1.0 / 9007199254740992.0);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Box-Muller; the second value is dropped to keep it stateless).
  double normal() {
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }
  /// nominal * (1 + rel * U(-1, 1)): a feature size jittered by up to +-rel.
  double jitter(double nominal, double rel) { return nominal * (1.0 + rel * uniform(-1, 1)); }

 private:
  std::mt19937 g_;
};

}  // namespace facerig::sample
