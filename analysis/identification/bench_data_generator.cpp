#include "analysis/identification/bench_data_generator.hpp"

#include <cmath>
#include <numeric>

#include <fmt/format.h>

#include "model/input_error.hpp"
#include "model/validation.hpp"
#include "model/sja_actuator.hpp"
#include "solvers/random_stream.hpp"

namespace sjacert {

void BenchDataOptions::validate() const {
  if (points < kMinBenchSamples)
    fail_constraint("", "points", std::to_string(points), fmt::format("must be at least {}", kMinBenchSamples));
  require_non_negative("", "noise", noise);
  require_non_negative("", "voltage_noise", voltage_noise);
  if (!(outlier_fraction >= 0.0 && outlier_fraction < 1.0))
    fail_constraint("", "outlier_fraction", outlier_fraction, "must lie in [0, 1) (a fraction, 0.1 = 10 %)");
  if (!std::isfinite(outlier_offset))
    fail_constraint("", "outlier_offset", outlier_offset, "must be finite");
}

BenchData generate_bench_data(const Scenario& sc, const BenchDataOptions& o) {
  o.validate();

  BenchData data;
  data.source = fmt::format("bench-data seed {}", o.seed);
  const int m = sc.m();
  data.arrays.resize(static_cast<std::size_t>(m));
  const int outliers = static_cast<int>(std::lround(o.outlier_fraction * o.points));
  for (int j = 0; j < m; ++j) {
    const double th1 = sc.theta_true.theta1(j), th2 = sc.theta_true.theta2(j);
    const double u_low = -th2, u_high = th2 - sc.controller.epsilon_sat;
    RandomStream rng(o.seed, static_cast<std::uint64_t>(j));
    auto& samples = data.arrays[static_cast<std::size_t>(j)];
    for (int i = 0; i < o.points; ++i) {
      const double u_true = u_low + (u_high - u_low) * i / (o.points - 1);
      const double v_true = th1 / (th2 - u_true);
      const double zu = rng.standard_normal(), zv = rng.standard_normal();
      BenchSample s;
      s.u = sja_deflection(th1, th2, v_true) + o.noise * zu;
      s.v = v_true + o.voltage_noise * zv;
      if (!(s.v > 0.0))
        fail_constraint("", "voltage_noise", o.voltage_noise,
                        fmt::format("is too large: array {} drew a non-positive voltage", j + 1));
      samples.push_back(s);
    }
    // Outlier positions: the first `outliers` entries of a partial Fisher–Yates shuffle.
    std::vector<int> order(static_cast<std::size_t>(o.points));
    std::iota(order.begin(), order.end(), 0);
    for (int k = 0; k < outliers; ++k) {
      const int pick = k + static_cast<int>(rng.uniform01() * (o.points - k));
      std::swap(order[static_cast<std::size_t>(k)], order[static_cast<std::size_t>(pick)]);
      samples[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])].u += o.outlier_offset * th2;
    }
  }
  return data;
}

}  // namespace sjacert
