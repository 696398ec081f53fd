#pragma once
/// Scenario fixtures for tests: the embedded presets, modified in code.

#include <string>

#include "model/scenario.hpp"
#include "model/scenario_io.hpp"

namespace sjacert::testing {

/// The bantam preset with the given μ1 sign and horizon.
inline Scenario bantam(Mu1Sign sign = Mu1Sign::Convergent, double horizon = 20.0) {
  Scenario s = load_preset("bantam");
  s.controller.mu1_sign = sign;
  s.simulation.horizon = horizon;
  return s;
}

/// A 1-state, 1-array loop with an unstable plant and gains too small to stabilize it:
/// a trajectory that must be reported as diverged.
inline Scenario unstable_scalar() {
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
  return parse_scenario(text, "unstable.toml");
}

}  // namespace sjacert::testing
