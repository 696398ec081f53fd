#include "analysis/certificate/parameter_point.hpp"

#include <cmath>

#include <fmt/format.h>

#include "model/input_error.hpp"

namespace sjacert {

SjaParameters nominal_point(const Scenario& scenario) { return scenario.theta_hat; }

SjaParameters point_from_deviation(const Scenario& scenario, const Eigen::VectorXd& deviation,
                                   const std::string& where) {
  const Eigen::Index m = scenario.m();
  if (deviation.size() != m)
    throw InputError::option(where, fmt::format(": expected {} entries (one per SJA array), got {}", m,
                                                deviation.size()));
  for (Eigen::Index j = 0; j < m; ++j) {
    if (!std::isfinite(deviation(j)))
      throw InputError::option(where, fmt::format(": entry {} is not finite", j + 1));
    if (deviation(j) <= -1.0)
      throw InputError::option(where, fmt::format(": entry {} is {:g}, a deviation of -100 % or less would make "
                                                  "theta* non-positive (need > -1)",
                                                  j + 1, deviation(j)));
  }
  SjaParameters p;
  p.theta1 = scenario.theta_hat.theta1.array() * (1.0 + deviation.array());
  p.theta2 = scenario.theta_hat.theta2.array() * (1.0 + deviation.array());
  for (Eigen::Index j = 0; j < m; ++j)
    if (!std::isfinite(p.theta1(j)) || !std::isfinite(p.theta2(j)))
      throw InputError::option(where, fmt::format(": entry {} is {:g}: theta_hat*(1 + d) overflows", j + 1, deviation(j)));
  return p;
}

namespace {
void check_positive(const Eigen::VectorXd& v, Eigen::Index m, const std::string& where) {
  if (v.size() != m)
    throw InputError(where, fmt::format("expected {} entries (one per SJA array), got {}", m, v.size()));
  for (Eigen::Index j = 0; j < m; ++j)
    if (!(std::isfinite(v(j)) && v(j) > 0.0))
      throw InputError(where, fmt::format("entry {} is {:g}; SJA parameters must be positive", j + 1, v(j)));
}
}  // namespace

void validate_point(const Scenario& scenario, const SjaParameters& theta_star,
                    const std::string& where_theta1, const std::string& where_theta2) {
  check_positive(theta_star.theta1, scenario.m(), where_theta1);
  check_positive(theta_star.theta2, scenario.m(), where_theta2);
}

Eigen::VectorXd parameter_ratios(const Scenario& scenario, const SjaParameters& theta_star) {
  return theta_star.theta1.cwiseQuotient(scenario.theta_hat.theta1);
}

Eigen::MatrixXd omega_matrix(const Scenario& scenario, const SjaParameters& theta_star) {
  return scenario.B * parameter_ratios(scenario, theta_star).asDiagonal();
}

}  // namespace sjacert
