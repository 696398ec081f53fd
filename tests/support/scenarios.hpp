#pragma once
/// Scenario fixtures for tests: the embedded presets, modified in code.

#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "analysis/simulation/simulation.hpp"
#include "model/configuration.hpp"
#include "model/scenario.hpp"
#include "model/scenario_io.hpp"

namespace sjacert::testing {

/// The bantam preset with the given μ1 sign.
inline Scenario bantam(Mu1Sign sign = Mu1Sign::Convergent) {
  Scenario s = load_preset("bantam");
  s.controller.mu1_sign = sign;
  return s;
}

/// Default simulation options with another horizon.
inline SimulationOptions simulation_for(double horizon) {
  SimulationOptions o;
  o.settings.horizon = horizon;
  return o;
}

/// A 1-state, 1-array loop with an unstable plant and gains too small to stabilize it:
/// a trajectory that must be reported as diverged (its [simulation] section sets a 10 s
/// horizon and a divergence bound of 1e4).
inline Configuration unstable_scalar() {
  const std::string text = R"(
[scenario]
name = "unstable"
[plant]
A = [[8.0]]
B = [[0.01]]
[sja]
theta1_hat = [10.0]
theta2_hat = [5.0]
[reference]
A_m = [[-1.0]]
B_m = [1.0]
[gains]
k_s = [0.01]
beta = [0.0]
gamma = 0.1
[initial]
x0 = [1.0]
[simulation]
horizon = 10.0
divergence_bound = 1e4
)";
  return parse_configuration(text, "unstable.toml");
}

/// A 1-state, 1-array loop whose closed loop is a linear second-order system (tests of the gain
/// optimization): plant ẋ = b·u with b = 1 (A = 0), exact SJA estimates and no deviation (so
/// u = u_d = μ0/b), no gust, zero reference (x_m ≡ 0, e = x), β = 0.  With k = k_s + 1,
/// μ0 = −k(e − e(0) + γ∫e) gives ẍ + k ẋ + kγ x = 0, x(0) = x0, ẋ(0) = 0.  The guard (6)
/// never clips: |u_d| = |ẋ| ≤ γ|x0| = 1 < θ̂2 − ε_sat.  [optimize] searches k_s alone (β and γ
/// fixed by zero-width bounds, linear scale) with every weight but tracking and effort zero.
inline Configuration scalar_second_order() {
  const std::string text = R"(
[scenario]
name = "scalar"
[plant]
A = [[0.0]]
B = [[1.0]]
[sja]
theta1_hat = [10.0]
theta2_hat = [10.0]
[reference]
A_m = [[-1.0]]
B_m = [0.0]
input = { kind = "zero" }
[gains]
k_s = [1.0]
beta = [0.0]
gamma = 1.0
[controller]
epsilon_sat = 1.0
[uncertainty]
theta1_deviation = 0.0
theta2_deviation = 0.0
[initial]
x0 = [-1.0]
[simulation]
horizon = 20.0
[optimize]
k_s_bounds = [0.1, 20.0]
beta_bounds = [0.0, 0.0]
gamma_bounds = [1.0, 1.0]
scale = "linear"
weight_tracking = 1.0
weight_peak_u = 1.0
weight_peak_v = 0.0
weight_clipped = 0.0
train_cases = 2
validate_cases = 3
)";
  return parse_configuration(text, "scalar.toml");
}

/// A 2-state, 4-array loop (other n and m than the paper's) that the controller tracks.
inline Scenario small_2x4() {
  const std::string text = R"(
[scenario]
name = "small"
[plant]
A = [[-1.0, 0.5], [0.0, -2.0]]
B = [[1.0, 0.0, 0.5, 0.2], [0.0, 1.0, -0.5, 0.1]]
[sja]
theta1_hat = [10, 11, 12, 13]
theta2_hat = [5, 5, 5, 5]
[reference]
A_m = [[-2.0, 0.0], [0.0, -3.0]]
B_m = [1.0, 1.0]
input = { kind = "sine", amplitude = 1.0, frequency = 0.5 }
[gains]
k_s = 1.5
beta = [0.5, 0.5]
gamma = 1.0
[uncertainty]
theta1_deviation = 0.3
theta2_deviation = 0.3
[initial]
x0 = [0.5, -0.5]
)";
  return parse_scenario(text, "small.toml");
}

/// A stable n-state loop with m arrays, a gust and a sine reference, its entries drawn from a
/// generator seeded by (n, m): any shape the batched kernel may be asked to run.
inline Scenario shaped_loop(int n, int m) {
  std::mt19937_64 gen(static_cast<std::uint64_t>(100 * n + m));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto row = [](const std::vector<double>& v) {
    std::string t = "[";
    for (std::size_t k = 0; k < v.size(); ++k) t += (k ? ", " : "") + fmt::format("{}", v[k]);
    return t + "]";
  };
  auto matrix = [&](int r, int c, auto entry) {
    std::string t = "[";
    for (int i = 0; i < r; ++i) {
      std::vector<double> v;
      for (int j = 0; j < c; ++j) v.push_back(entry(i, j));
      t += (i ? ", " : "") + row(v);
    }
    return t + "]";
  };
  auto vec = [&](int k, auto entry) {
    std::vector<double> v;
    for (int j = 0; j < k; ++j) v.push_back(entry(j));
    return row(v);
  };
  const std::string A = matrix(n, n, [&](int i, int j) { return i == j ? -2.0 - i : 0.2 * u(gen); });
  const std::string B = matrix(n, m, [&](int i, int j) { return (j % n == i ? 1.0 : 0.0) + 0.3 * u(gen); });
  const std::string Am = matrix(n, n, [&](int i, int j) { return i == j ? -2.5 - 0.5 * i : 0.0; });
  const std::string text = fmt::format(R"(
[scenario]
name = "shaped-{n}x{m}"
[plant]
A = {A}
B = {B}
[sja]
theta1_hat = {t1}
theta2_hat = {t2}
[reference]
A_m = {Am}
B_m = {bm}
input = {{ kind = "sine", amplitude = 1.0, frequency = 0.7 }}
[gust]
enabled = true
U_ds = 5.0
H = 10.0
V0 = 20.0
onset = 0.5
direction = {g}
[gains]
k_s = 1.0
beta = {beta}
gamma = 0.5
[uncertainty]
theta1_deviation = 0.3
theta2_deviation = 0.3
[initial]
x0 = {x0}
)",
                                       fmt::arg("n", n), fmt::arg("m", m), fmt::arg("A", A), fmt::arg("B", B),
                                       fmt::arg("Am", Am), fmt::arg("t1", vec(m, [](int j) { return j < 20 ? 20.0 - j : 0.8 - 0.02 * (j - 20); })),
                                       fmt::arg("t2", vec(m, [](int j) { return 9.0 - 0.25 * j; })),
                                       fmt::arg("bm", vec(n, [](int i) { return 1.0 - 0.2 * i; })),
                                       fmt::arg("g", vec(n, [&](int) { return u(gen); })),
                                       fmt::arg("beta", vec(n, [](int) { return 0.4; })),
                                       fmt::arg("x0", vec(n, [&](int) { return 0.3 * u(gen); })));
  return parse_scenario(text, fmt::format("shaped-{}x{}.toml", n, m));
}

}  // namespace sjacert::testing
