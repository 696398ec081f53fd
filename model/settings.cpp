#include "model/settings.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "model/validation.hpp"

namespace sjacert {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr SettingRange kAny{};
constexpr SettingRange kPositive{0.0, kInf, true, true};
constexpr SettingRange kNonNegative{0.0, kInf, false, true};
constexpr SettingRange kAtLeastOne{1.0, kInf, false, true};
constexpr SettingRange kFraction{0.0, 1.0, true, false};      // (0, 1]
constexpr SettingRange kDeviation{0.0, 1.0, false, true};     // [0, 1)
constexpr SettingRange kCount{1.0, 1e7, false, false};        // cases: [1, 10^7]
constexpr SettingRange kSeed{0.0, 9223372036854775807.0, false, false};

using T = SettingType;

// clang-format off
constexpr SettingDescription kSettings[] = {
  {"scenario.name", T::String, "", "\"unnamed\"", kAny, "", "", "the scenario's name in reports and file names"},
  {"scenario.description", T::String, "", "\"\"", kAny, "", "", "one line describing the aircraft and the study"},
  {"scenario.state_units", T::String, "", "\"state units\"", kAny, "", "", "the unit of the states x, used in figure labels"},
  {"scenario.notes", T::StringList, "", "none", kAny, "", "", "known caveats of the model's source; every report repeats them as warnings"},

  {"plant.A", T::Matrix, "n×n", "required", kAny, "", "", "state matrix of x' = A x + B u + f(t); its size sets the number of states n"},
  {"plant.B", T::Matrix, "n×m", "required", kAny, "", "", "input matrix; its columns set the number of SJA arrays m"},
  {"plant.B_hat", T::Matrix, "n×m", "B", kAny, "", "", "the controller's estimate of B, inverted by the allocation (must have rank n)"},

  {"sja.theta1_hat", T::Vector, "m", "required", kPositive, "", "V·deg", "estimate of theta1 per array, used by the robust inverse"},
  {"sja.theta2_hat", T::Vector, "m", "required", kPositive, "", "deg", "estimate of theta2 per array, used by the robust inverse"},
  {"sja.theta1", T::Vector, "m", "theta1_hat", kPositive, "", "V·deg", "true theta1 per array in simulations"},
  {"sja.theta2", T::Vector, "m", "theta2_hat", kPositive, "", "deg", "true theta2 per array in simulations"},
  {"sja.u_limit", T::VectorOrNumber, "m", "none (not checked)", kPositive, "", "deg", "physical limit of |u| per array; simulations report their peaks against it"},
  {"sja.v_limit", T::VectorOrNumber, "m", "none (not checked)", kPositive, "", "V", "physical limit of the voltage v per array; simulations report their peaks against it"},

  {"reference.A_m", T::Matrix, "n×n", "required", kAny, "", "", "state matrix of the reference model x_m' = A_m x_m + B_m delta(t)"},
  {"reference.B_m", T::Vector, "n", "required", kAny, "", "", "input vector of the reference model"},
  {"reference.input.kind", T::Choice, "", "\"sine\"", kAny, "\"sine\", \"step\", \"zero\"", "", "the reference command delta(t)"},
  {"reference.input.amplitude", T::Number, "", "1.0", kAny, "", "", "amplitude of delta(t)"},
  {"reference.input.frequency", T::Number, "", "1.0", kAny, "", "rad/s", "angular frequency of a sine command"},
  {"reference.input.phase", T::Number, "", "0.0", kAny, "", "rad", "phase of a sine command"},
  {"reference.input.step_time", T::Number, "", "0.0", kAny, "", "s", "time of a step command"},

  {"gust.enabled", T::Boolean, "", "true (false without a [gust] table)", kAny, "", "", "whether the 1-cosine gust disturbance acts"},
  {"gust.U_ds", T::Number, "", "required when enabled", kAny, "", "m/s", "design gust velocity"},
  {"gust.H", T::Number, "", "required when enabled", kPositive, "", "m", "gust gradient distance"},
  {"gust.V0", T::Number, "", "required when enabled", kPositive, "", "m/s", "airspeed"},
  {"gust.onset", T::Number, "", "0.0", kAny, "", "s", "time the gust starts"},
  {"gust.direction", T::Vector, "n", "required when enabled", kAny, "", "", "how the gust enters each state equation"},

  {"gains.k_s", T::VectorOrNumber, "n", "required", kPositive, "", "", "proportional gain per state (the diagonal of k_s)"},
  {"gains.beta", T::VectorOrNumber, "n", "required", kNonNegative, "", "", "gain of the sign term per state (the diagonal of beta)"},
  {"gains.gamma", T::Number, "", "required", kPositive, "", "", "integral gain"},

  {"controller.epsilon_sat", T::Number, "", "1.0", kPositive, "", "deg", "guard margin of the inverse: u_d stays this far below theta2_hat"},
  {"controller.mu1_sign", T::Choice, "", "\"convergent\"", kAny, "\"convergent\", \"paper\"", "", "sign of the integrated sign term; with \"paper\" nothing is certified"},
  {"controller.allocation", T::Matrix, "m×n", "the pseudoinverse of B_hat", kAny, "", "", "allocation K of u_d = K(mu0 - mu1); `sjacert design` finds one"},
  {"controller.state_order", T::IntegerList, "n", "the identity (not written)", kAny, "", "", "the state order the certificate is stated in (a permutation of 0..n-1)"},
  {"controller.sample_period", T::Number, "", "0.0 (continuous; not written)", kNonNegative, "", "s", "sample period of the flight computer: x sampled, the command held between samples"},
  {"controller.delay", T::Number, "", "0.0 (no delay; not written)", kNonNegative, "", "s", "transport delay from a sample to the arrays"},

  {"uncertainty.theta1_deviation", T::VectorOrNumber, "m", "0.0", kDeviation, "", "", "relative half-width of the theta1 box: [1 - d, 1 + d] times theta1_hat"},
  {"uncertainty.theta2_deviation", T::VectorOrNumber, "m", "0.0", kDeviation, "", "", "relative half-width of the theta2 box"},
  {"uncertainty.theta1_deviation_minus", T::VectorOrNumber, "m", "absent", kDeviation, "", "", "asymmetric box: relative deviation below theta1_hat (with _plus)"},
  {"uncertainty.theta1_deviation_plus", T::VectorOrNumber, "m", "absent", kNonNegative, "", "", "asymmetric box: relative deviation above theta1_hat (with _minus)"},
  {"uncertainty.theta2_deviation_minus", T::VectorOrNumber, "m", "absent", kDeviation, "", "", "asymmetric box: relative deviation below theta2_hat (with _plus)"},
  {"uncertainty.theta2_deviation_plus", T::VectorOrNumber, "m", "absent", kNonNegative, "", "", "asymmetric box: relative deviation above theta2_hat (with _minus)"},
  {"uncertainty.source", T::String, "", "none", kAny, "", "", "where the box came from (e.g. an identification); printed by certify"},

  {"initial.x0", T::Vector, "n", "zeros", kAny, "", "", "initial plant state"},
  {"initial.xm0", T::Vector, "n", "zeros", kAny, "", "", "initial reference state"},

  {"simulation.horizon", T::Number, "", "20.0", kPositive, "", "s", "length of every simulation"},
  {"simulation.integrator", T::Choice, "", "\"rk4\"", kAny, "\"rk4\", \"dp54\", \"exponential\", \"auto\"", "", "fixed-step RK4, adaptive Dormand-Prince 5(4), the exponential integrator for stiff (high-gain) loops, or auto (RK4 where its step is stable, else exponential)"},
  {"simulation.step", T::Number, "", "0.001", kPositive, "", "s", "RK4 step; initial step of dp54"},
  {"simulation.abs_tol", T::Number, "", "1e-08", kPositive, "", "", "absolute tolerance of dp54"},
  {"simulation.rel_tol", T::Number, "", "1e-06", kPositive, "", "", "relative tolerance of dp54"},
  {"simulation.min_step", T::Number, "", "1e-07", kPositive, "", "s", "smallest dp54 step (a smaller one is forced and counted)"},
  {"simulation.record_interval", T::Number, "", "0.01", kPositive, "", "s", "spacing of the recorded time series"},
  {"simulation.divergence_bound", T::Number, "", "1000000.0", kPositive, "", "", "a state beyond this magnitude counts as divergence"},
  {"simulation.max_steps", T::Integer, "", "10000000", kAtLeastOne, "", "", "step budget of one integration"},

  {"montecarlo.cases", T::Integer, "", "20", kCount, "", "", "cases of a Monte Carlo study"},
  {"montecarlo.seed", T::Integer, "", "1", kSeed, "", "", "seed of the study (case k uses stream (seed, k))"},
  {"montecarlo.tail_fraction", T::Number, "", "0.1", kFraction, "", "", "the last fraction of the horizon the convergence criterion looks at"},
  {"montecarlo.converged_tolerance", T::Number, "", "0.01", kPositive, "", "", "a case converges when max ‖e‖ over the tail is below this"},

  {"region.rho_f", T::Vector, "", "[0.0]", kNonNegative, "", "", "coefficients of the polynomial rho_f bounding the disturbance's state dependence"},
  {"region.directions", T::Integer, "", "16", SettingRange{1.0, 100000.0, false, false}, "", "", "basin search directions (the axes first, then random ones)"},
  {"region.seed", T::Integer, "", "1", kSeed, "", "", "seed of the random directions and box samples"},
  {"region.relative_tolerance", T::Number, "", "0.02", SettingRange{0.0, 0.5, true, false}, "", "", "basin bisection stops when (upper - lower) <= this * upper"},
  {"region.initial_radius", T::Number, "", "0.1", kPositive, "", "", "first ‖e(0)‖ tried along a direction (state units)"},
  {"region.max_radius", T::Number, "", "1000.0", kPositive, "", "", "search limit of the basin along a direction (at least initial_radius)"},
  {"region.box_samples", T::Integer, "", "256", SettingRange{0.0, 1e8, false, false}, "", "", "uniform parameter points beside the box's vertices"},
  {"region.max_run_steps", T::Integer, "", "40000", kAtLeastOne, "", "", "step budget of one basin simulation"},

  {"optimize.k_s_bounds", T::Pair, "", "absent (bound_factor around each start gain)", kAny, "", "", "[min, max] of every k_s entry searched"},
  {"optimize.beta_bounds", T::Pair, "", "absent (bound_factor around each start gain)", kAny, "", "", "[min, max] of every beta entry searched"},
  {"optimize.gamma_bounds", T::Pair, "", "absent (bound_factor around the start)", kAny, "", "", "[min, max] of gamma"},
  {"optimize.bound_factor", T::Number, "", "100.0", kAtLeastOne, "", "", "without explicit bounds, each gain is searched within this factor of its start"},
  {"optimize.scale", T::Choice, "", "\"log\"", kAny, "\"log\", \"linear\"", "", "scale on which the gains are searched"},
  {"optimize.vary_epsilon_sat", T::Boolean, "", "false", kAny, "", "", "also search the guard margin"},
  {"optimize.epsilon_sat_bounds", T::Pair, "", "[0.1, 5.0]", kAny, "", "deg", "[min, max] of the guard margin when it is searched"},
  {"optimize.vary_allocation", T::Boolean, "", "false", kAny, "", "", "also search the allocation in the null space of B_hat"},
  {"optimize.allocation_bound", T::Number, "", "2.0", kPositive, "", "", "bound on the null-space coordinates of the allocation"},
  {"optimize.quantile", T::Number, "", "0.9", kFraction, "", "", "quantile of the training cases the cost uses (1: the worst case)"},
  {"optimize.weight_tracking", T::Number, "", "1.0", kNonNegative, "", "", "weight of the tracking error in the cost"},
  {"optimize.weight_peak_u", T::Number, "", "0.1", kNonNegative, "", "", "weight of the peak virtual deflection ‖u‖∞"},
  {"optimize.weight_peak_v", T::Number, "", "0.1", kNonNegative, "", "", "weight of the peak voltage v"},
  {"optimize.weight_clipped", T::Number, "", "1.0", kNonNegative, "", "", "weight of the fraction of the horizon the guard clipped"},
  {"optimize.failure_cost", T::Number, "", "1000.0", kPositive, "", "", "cost of a diverged case (in units of the start's tracking)"},
  {"optimize.unconverged_cost", T::Number, "", "10.0", kNonNegative, "", "", "cost added for a case that misses the convergence criterion"},
  {"optimize.keep_certificate", T::Boolean, "", "true", kAny, "", "", "keep every certificate condition the start satisfies as a constraint"},
  {"optimize.v_max", T::Number, "", "absent", kPositive, "", "V", "constraint on the peak voltage of every training case"},
  {"optimize.require_convergence", T::Boolean, "", "false", kAny, "", "", "every training case must converge"},
  {"optimize.ks_condition", T::Choice, "", "\"off\"", kAny, "\"off\", \"paper\", \"w\"", "", "impose the k_s condition: none, (46), or W positive definite"},
  {"optimize.beta_condition", T::Choice, "", "\"off\"", kAny, "\"off\", \"with_gust\", \"without_gust\"", "", "impose the beta bound, with or without the gust's zeta"},
  {"optimize.certificate_points", T::Choice, "", "\"nominal\"", kAny, "\"nominal\", \"corners\"", "", "where the imposed conditions are checked: theta_hat or the box's corners"},
  {"optimize.min_p_star", T::Number, "", "absent", SettingRange{0.0, 0.95, true, false}, "", "", "constraint: the certified box half-width p* at least this"},
  {"optimize.train_cases", T::Integer, "", "32", kCount, "", "", "training cases of the cost"},
  {"optimize.train_seed", T::Integer, "", "1", kSeed, "", "", "seed of the training cases"},
  {"optimize.train_deviation", T::Number, "", "absent (the box)", kDeviation, "", "", "relative deviation the training cases are drawn from"},
  {"optimize.validate_cases", T::Integer, "", "128", kCount, "", "", "held-out validation cases"},
  {"optimize.validate_seed", T::Integer, "", "2", kSeed, "", "", "seed of the validation cases (must differ from train_seed)"},
  {"optimize.validate_deviation", T::Number, "", "absent (the box)", kDeviation, "", "", "relative deviation the validation cases are drawn from"},
};
// clang-format on

std::string bound_text(double v) { return format_value(v); }

}  // namespace

std::string SettingRange::text() const {
  const bool has_lo = lo > -kInf, has_hi = hi < kInf;
  if (has_lo && has_hi)
    return fmt::format("{}{}, {}{}", lo_open ? "(" : "[", bound_text(lo), bound_text(hi), hi_open ? ")" : "]");
  if (has_lo) return fmt::format("{} {}", lo_open ? ">" : ">=", bound_text(lo));
  if (has_hi) return fmt::format("{} {}", hi_open ? "<" : "<=", bound_text(hi));
  return "";
}

std::pair<std::int64_t, std::int64_t> SettingRange::integer_bounds() const {
  constexpr auto kMin = std::numeric_limits<std::int64_t>::min(), kMax = std::numeric_limits<std::int64_t>::max();
  std::int64_t first = kMin, second = kMax;
  if (lo > -kInf) {
    const double c = std::ceil(lo);
    first = c <= -9.2e18 ? kMin : static_cast<std::int64_t>(c) + (lo_open && c == lo ? 1 : 0);
  }
  // 2^63 − 1 is not a double: a bound at 9.22e18 or above is the largest integer.
  if (hi < 9.2e18) {
    const double f = std::floor(hi);
    second = static_cast<std::int64_t>(f) - (hi_open && f == hi ? 1 : 0);
  }
  return {first, second};
}

std::pair<std::int64_t, std::int64_t> integer_setting_bounds(std::string_view key) {
  const SettingDescription* s = find_setting(key);
  if (!s || s->type != SettingType::Integer)
    throw std::logic_error(fmt::format("{} is not a described integer setting", key));
  return s->range.integer_bounds();
}

std::span<const SettingDescription> settings() { return kSettings; }

const SettingDescription* find_setting(std::string_view key) {
  for (const SettingDescription& s : kSettings)
    if (s.key == key) return &s;
  return nullptr;
}

std::string type_text(const SettingDescription& s) {
  const auto shaped = [&](const char* what) {
    return s.shape.empty() ? std::string(what) : fmt::format("{} ({})", what, s.shape);
  };
  switch (s.type) {
    case T::String: return "string";
    case T::StringList: return "list of strings";
    case T::Boolean: return "boolean";
    case T::Integer: return "integer";
    case T::Number: return "number";
    case T::Choice: return fmt::format("one of {}", s.choices);
    case T::Vector: return shaped("vector");
    case T::VectorOrNumber: return shaped("vector or one number");
    case T::Matrix: return shaped("matrix");
    case T::InlineTable: return "table";
    case T::Pair: return "[min, max]";
    case T::IntegerList: return shaped("list of integers");
  }
  return "";
}

std::string settings_table_markdown() {
  std::string o = "| key | type | default | range | unit | meaning |\n|---|---|---|---|---|---|\n";
  for (const SettingDescription& s : kSettings) {
    std::string range = s.range.text();
    if (range.empty() && (s.type == T::Number || s.type == T::Vector || s.type == T::VectorOrNumber ||
                          s.type == T::Matrix))
      range = "finite";
    o += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", s.key, type_text(s), s.default_value, range, s.unit,
                     s.doc);
  }
  return o;
}

}  // namespace sjacert
