#pragma once
/// The one random-number scheme of sjacert: stream (seed, index).
///
/// Every sampled study (Monte Carlo cases, the envelope sampler, training and validation sets)
/// draws item `index` of a study with seed `seed` from RandomStream(seed, index) and nothing
/// else, so an item is a pure function of (seed, index): results do not depend on the thread
/// count or the order of work, and any item can be recomputed alone.
///
/// Engine: std::mt19937_64 seeded by std::seed_seq{seed_lo, seed_hi, index_lo, index_hi}
/// (32-bit halves); both are fully specified by the C++ standard, so the numbers are the same
/// with every standard library.  uniform01() uses the top 53 bits (std::uniform_real_distribution
/// is implementation-defined).  Construction costs about 15 µs (the seed sequence fills the
/// 312-word state); studies with many cheap items use one stream per block of items.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace sjacert {

class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::uint64_t index);

  /// Uniform on [0, 1), from the top 53 bits of one draw.
  double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform on [−1, 1): 2·uniform01() − 1.
  double uniform_symmetric() { return 2.0 * uniform01() - 1.0; }
  /// Standard normal by the Box–Muller transform of two uniforms U1, U2 on [0, 1):
  /// z = sqrt(−2 ln(1 − U1)) cos(2π U2).  1 − U1 lies in (0, 1], so the logarithm is finite;
  /// the sine partner is not kept, so every call consumes exactly two draws.
  double standard_normal() {
    const double u1 = uniform01(), u2 = uniform01();
    return std::sqrt(-2.0 * std::log1p(-u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  std::uint64_t next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace sjacert
