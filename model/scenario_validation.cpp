#include "model/scenario_validation.hpp"

#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "model/allocation.hpp"
#include "model/input_error.hpp"
#include "model/scenario_io.hpp"
#include "model/validation.hpp"

namespace sjacert {

namespace {

/// Largest magnitude accepted for any number of a scenario (matrices, gains, states, gust).
/// Beyond it the closed loop's sums of products leave double range (or keep no significant
/// digit) for states up to the divergence bound, and the disturbance analysis would sample
/// meaningless signals; no physical model needs it.
constexpr double kMaxMagnitude = kMaxInputMagnitude;
/// The guard margin must survive the subtraction θ̂2 − ε_sat: below this fraction of θ̂2 it is
/// lost in rounding and the inverse (5) divides by zero.
constexpr double kMinRelativeGuardMargin = 1e-12;

std::string indexed(const std::string& key, Eigen::Index i) { return fmt::format("{}[{}]", key, i); }

void require_size(const KeyLocator& where, const std::string& key, Eigen::Index got, Eigen::Index want,
                  const char* what) {
  if (got != want) throw InputError(where(key) + ": " + key, fmt::format("expected {} {}, got {}", want, what, got));
}

void require_finite_entries(const KeyLocator& where, const std::string& key, const Eigen::MatrixXd& M) {
  for (Eigen::Index i = 0; i < M.size(); ++i) {
    const double v = M.data()[i];
    if (!std::isfinite(v)) throw InputError(where(key) + ": " + key, "contains a value that is not finite");
    if (std::abs(v) > kMaxMagnitude)
      throw InputError(where(key) + ": " + key,
                       fmt::format("contains {}, beyond the largest accepted magnitude {}", format_value(v),
                                   format_value(kMaxMagnitude)));
  }
}

void require_magnitude(const KeyLocator& where, const std::string& key, double v) {
  if (std::abs(v) > kMaxMagnitude)
    fail_constraint(where(key), key, v, fmt::format("must not exceed {} in magnitude", format_value(kMaxMagnitude)));
}

enum class Sign { Positive, NonNegative };

void require_entries(const KeyLocator& where, const std::string& key, const Eigen::VectorXd& v, Sign sign) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const std::string k = indexed(key, i);
    if (sign == Sign::Positive) require_positive(where(k), k, v(i));
    else require_non_negative(where(k), k, v(i));
    require_magnitude(where, k, v(i));
  }
}

}  // namespace

void validate_scenario(const Scenario& s, const KeyLocator& where) {
  const Eigen::Index n = s.A.rows();
  if (n == 0 || s.A.cols() != n) throw InputError(where("plant.A") + ": plant.A", "must be a non-empty square matrix");
  require_finite_entries(where, "plant.A", s.A);
  require_size(where, "plant.B", s.B.rows(), n, "rows (one per state)");
  require_finite_entries(where, "plant.B", s.B);
  const Eigen::Index m = s.B.cols();
  require_size(where, "plant.B_hat", s.B_hat.rows(), n, "rows");
  require_size(where, "plant.B_hat", s.B_hat.cols(), m, "columns");
  require_finite_entries(where, "plant.B_hat", s.B_hat);

  const std::pair<const char*, const Eigen::VectorXd*> sja[] = {
      {"sja.theta1_hat", &s.theta_hat.theta1}, {"sja.theta2_hat", &s.theta_hat.theta2},
      {"sja.theta1", &s.theta_true.theta1},    {"sja.theta2", &s.theta_true.theta2}};
  for (const auto& [key, v] : sja) {
    require_size(where, key, v->size(), m, "entries (one per SJA array)");
    require_entries(where, key, *v, Sign::Positive);
  }
  for (const auto& [key, v] : {std::pair{"sja.u_limit", &s.u_limit}, std::pair{"sja.v_limit", &s.v_limit}}) {
    if (v->size() == 0) continue;  // not set
    require_size(where, key, v->size(), m, "entries (one per SJA array)");
    require_finite_entries(where, key, *v);
    require_entries(where, key, *v, Sign::Positive);
  }

  require_positive(where("controller.epsilon_sat"), "controller.epsilon_sat", s.controller.epsilon_sat);
  for (const auto& [key, v] : {std::pair{"controller.sample_period", s.controller.sample_period},
                               std::pair{"controller.delay", s.controller.delay}})
    require_non_negative(where(key), key, v);
  for (Eigen::Index i = 0; i < m; ++i) {
    if (s.controller.epsilon_sat < kMinRelativeGuardMargin * s.theta_hat.theta2(i))
      fail_constraint(where("controller.epsilon_sat"), "controller.epsilon_sat", s.controller.epsilon_sat,
                      fmt::format("is lost in rounding next to sja.theta2_hat[{}] = {} (must be at least {} of it)", i,
                                  format_value(s.theta_hat.theta2(i)), format_value(kMinRelativeGuardMargin)));
    if (!(s.theta_hat.theta2(i) > s.controller.epsilon_sat)) {
      const std::string k = indexed("sja.theta2_hat", i);
      fail_constraint(where(k), k, s.theta_hat.theta2(i),
                      fmt::format("must exceed controller.epsilon_sat = {} (guard (6) would clip u_d below zero)",
                                  format_value(s.controller.epsilon_sat)));
    }
  }

  if (s.reference.A_m.rows() != n || s.reference.A_m.cols() != n)
    throw InputError(where("reference.A_m") + ": reference.A_m", fmt::format("expected an n×n matrix, n = {}", n));
  require_finite_entries(where, "reference.A_m", s.reference.A_m);
  require_size(where, "reference.B_m", s.reference.B_m.size(), n, "entries");
  require_finite_entries(where, "reference.B_m", s.reference.B_m);

  if (s.gust.enabled) {
    require_size(where, "gust.direction", s.gust.direction.size(), n, "entries");
    require_finite_entries(where, "gust.direction", s.gust.direction);
    for (const auto& [key, v] : {std::pair{"gust.U_ds", s.gust.U_ds}, std::pair{"gust.H", s.gust.H},
                                 std::pair{"gust.V0", s.gust.V0}, std::pair{"gust.onset", s.gust.onset}})
      require_magnitude(where, key, v);
  }
  const ReferenceInput& in = s.reference.input;
  for (const auto& [key, v] : {std::pair{"reference.input.amplitude", in.amplitude},
                               std::pair{"reference.input.frequency", in.frequency},
                               std::pair{"reference.input.phase", in.phase},
                               std::pair{"reference.input.step_time", in.step_time}})
    require_magnitude(where, key, v);

  require_size(where, "gains.k_s", s.gains.k_s.size(), n, "entries (one per state)");
  require_entries(where, "gains.k_s", s.gains.k_s, Sign::Positive);
  require_size(where, "gains.beta", s.gains.beta.size(), n, "entries (one per state)");
  require_entries(where, "gains.beta", s.gains.beta, Sign::NonNegative);
  require_positive(where("gains.gamma"), "gains.gamma", s.gains.gamma);
  require_magnitude(where, "gains.gamma", s.gains.gamma);

  if (s.controller.allocation) {
    const Eigen::MatrixXd& K = *s.controller.allocation;
    if (K.rows() != m || K.cols() != n)
      throw InputError(where("controller.allocation") + ": controller.allocation",
                       fmt::format("expected an m×n matrix ({}×{})", m, n));
    require_finite_entries(where, "controller.allocation", K);
  } else if (numerical_rank(s.B_hat) < n) {
    throw InputError(where("plant.B_hat") + ": plant.B_hat",
                     "rank-deficient (rank < n); the pseudoinverse allocation cannot invert it");
  }

  if (s.controller.state_order) {
    // A permutation of the states (model/state_order.hpp): every index once.
    const std::string key = "controller.state_order";
    const std::vector<int>& order = *s.controller.state_order;
    require_size(where, key, static_cast<Eigen::Index>(order.size()), n, "entries (one per state)");
    std::vector<Eigen::Index> first(static_cast<std::size_t>(n), -1);
    for (Eigen::Index i = 0; i < n; ++i) {
      const int k = order[static_cast<std::size_t>(i)];
      const std::string ki = indexed(key, i);
      if (k < 0 || k >= n)
        fail_constraint(where(ki), ki, std::to_string(k), fmt::format("must be a state index in [0, {}]", n - 1));
      Eigen::Index& seen = first[static_cast<std::size_t>(k)];
      if (seen >= 0)
        fail_constraint(where(ki), ki, std::to_string(k),
                        fmt::format("state {} is already at {}[{}]: the order must be a permutation of 0..{}", k, key,
                                    seen, n - 1));
      seen = i;
    }
  }

  const std::pair<std::string, const RelativeBounds*> bounds[] = {{"uncertainty.theta1_deviation", &s.uncertainty.theta1},
                                                                  {"uncertainty.theta2_deviation", &s.uncertainty.theta2}};
  for (const auto& [key, b] : bounds) {
    // An asymmetric box is given by the pair of keys: a message names the one that was written.
    const std::string minus = b->is_symmetric() ? key : key + "_minus";
    const std::string plus = b->is_symmetric() ? key : key + "_plus";
    require_size(where, minus, b->minus.size(), m, "entries (one per SJA array)");
    require_size(where, plus, b->plus.size(), m, "entries (one per SJA array)");
    require_entries(where, minus, b->minus, Sign::NonNegative);
    require_entries(where, plus, b->plus, Sign::NonNegative);
    for (Eigen::Index i = 0; i < m; ++i)
      if (!(b->minus(i) < 1.0))
        fail_constraint(where(indexed(minus, i)), indexed(minus, i), b->minus(i),
                        "a relative deviation below the estimate must be less than 1 (100 %) to keep theta positive");
  }

  require_size(where, "initial.x0", s.x0.size(), n, "entries");
  require_finite_entries(where, "initial.x0", s.x0);
  require_size(where, "initial.xm0", s.xm0.size(), n, "entries");
  require_finite_entries(where, "initial.xm0", s.xm0);
}

void validate_scenario(const Scenario& s) {
  validate_scenario(s, [&](const std::string&) { return s.source; });
}

}  // namespace sjacert
