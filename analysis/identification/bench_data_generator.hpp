#pragma once
/// Synthetic bench data from the scenario's true θ (for examples and tests): what a bench test
/// of each SJA array would record, with Gaussian noise and optional gross errors.
///
/// Array j gets `points` voltages chosen so that the true deflections are evenly spaced over the
/// range of the SJA curve figure (Fig. 2): from u = −θ2 (v = θ1/(2θ2)) to the guard's ceiling
/// u = θ2 − ε_sat (v = θ1/ε_sat), with θ the true parameters.  Then
///     u_i = θ2 − θ1/v_i + σ_u z_i,    v recorded as v_i + σ_v z'_i,
/// z, z' standard normal (RandomStream::standard_normal, Box–Muller).  A fraction of the samples,
/// round(outlier_fraction · points) of them at positions drawn without replacement, read
/// u_i + outlier_offset·θ2 instead: a one-sided gross error, as from a biased sensor reading.
/// Array j draws from RandomStream(seed, j) only, so one array's data do not depend on another's
/// or on the number of arrays.

#include <cstdint>

#include "model/bench_data.hpp"
#include "model/scenario.hpp"

namespace sjacert {

struct BenchDataOptions {
  std::uint64_t seed = 1;
  int points = 20;                ///< samples per array, at least kMinBenchSamples
  double noise = 0.1;             ///< σ_u of the deflection, deg
  double voltage_noise = 0.0;     ///< σ_v of the recorded voltage (units of v)
  double outlier_fraction = 0.0;  ///< in [0, 1)
  double outlier_offset = 0.5;    ///< gross error, as a fraction of the array's θ2

  /// Throws InputError naming the field (points, noise, voltage_noise, outlier_fraction,
  /// outlier_offset).
  void validate() const;
};

/// The data set; its source reads "bench-data seed S".  Throws InputError for invalid options
/// (validate()) and when a noisy voltage would be non-positive (naming voltage_noise).
BenchData generate_bench_data(const Scenario& scenario, const BenchDataOptions& options = {});

}  // namespace sjacert
