#pragma once
/// Internal to analysis/optimization (not installed): the coordinates of the gain search.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <fmt/format.h>

#include "analysis/box/design.hpp"
#include "analysis/optimization/gain_optimization.hpp"
#include "model/allocation.hpp"
#include "model/input_error.hpp"
#include "model/validation.hpp"

namespace sjacert::gain_search {

// The search coordinates: [k_s (n), β (n), γ, (ε_sat), (Z ((m−n)·n), column-major)].

class Variables {
 public:
  Variables(const Scenario& s, const OptimizeSettings& o) : o_(o), n_(s.n()) {
    K0_ = allocation_matrix(s);
    if (o.vary_allocation) {
      N_ = null_space_basis(s.B_hat);
      z_scale_ = o.allocation_bound * std::max(1e-300, K0_.cwiseAbs().maxCoeff());
    }
    const int d = size();
    lo_.resize(d);
    hi_.resize(d);
    int k = 0;
    auto positive = [&](const std::optional<GainBounds>& given, const char* key, const std::string& name,
                        double start) {
      VariableRange r;
      r.name = name;
      r.start = start;
      if (given) {
        r.min = given->min;
        r.max = given->max;
        r.source = fmt::format("optimize.{}", key);
      } else {
        r.min = start / o.bound_factor;
        r.max = start * o.bound_factor;
        r.source = fmt::format("start/{0:g} .. start*{0:g} (optimize.bound_factor)", o.bound_factor);
      }
      // A fixed entry (zero width, e.g. a start of 0 with relative bounds) is not searched: its
      // coordinate is the constant 0 (log 0 would not be a finite side).
      lo_(k) = r.fixed() ? 0.0 : to_search(r.min);
      hi_(k) = r.fixed() ? 0.0 : to_search(r.max);
      ranges_.push_back(std::move(r));
      names_.push_back(o.scale == GainScale::Log ? "log(" + name + ")" : name);
      ++k;
    };
    for (int i = 0; i < n_; ++i) positive(o.k_s, "k_s_bounds", fmt::format("k_s[{}]", i + 1), s.gains.k_s(i));
    for (int i = 0; i < n_; ++i) positive(o.beta, "beta_bounds", fmt::format("beta[{}]", i + 1), s.gains.beta(i));
    positive(o.gamma, "gamma_bounds", "gamma", s.gains.gamma);
    if (o.vary_epsilon_sat) positive(o.epsilon_sat, "epsilon_sat_bounds", "epsilon_sat", s.controller.epsilon_sat);
    for (Eigen::Index c = 0; c < n_; ++c)
      for (Eigen::Index r = 0; r < N_.cols(); ++r) {
        lo_(k) = -z_scale_;
        hi_(k) = z_scale_;
        names_.push_back(fmt::format("Z[{},{}]", r + 1, c + 1));
        ++k;
      }
  }

  int size() const {
    return 2 * n_ + 1 + (o_.vary_epsilon_sat ? 1 : 0) + static_cast<int>(N_.cols()) * n_;
  }
  const Eigen::VectorXd& lower() const { return lo_; }
  const Eigen::VectorXd& upper() const { return hi_; }
  const std::vector<std::string>& names() const { return names_; }
  const std::vector<VariableRange>& ranges() const { return ranges_; }

  /// The tuning of the scenario as given (Z = 0 when the allocation is searched).
  Tuning start(const Scenario& s) const {
    Tuning t = scenario_tuning(s);
    if (N_.cols() > 0) t.Z = Eigen::MatrixXd::Zero(N_.cols(), n_);
    return t;
  }

  /// Search coordinates of a tuning, clamped to the box.
  Eigen::VectorXd encode(const Tuning& t) const {
    Eigen::VectorXd x(size());
    int k = 0;
    const std::vector<double> v = positive_values(t);
    for (double g : v) {
      x(k) = ranges_[static_cast<std::size_t>(k)].fixed() ? 0.0 : to_search(g);
      ++k;
    }
    for (Eigen::Index c = 0; c < t.Z.cols(); ++c)
      for (Eigen::Index r = 0; r < t.Z.rows(); ++r) x(k++) = t.Z(r, c);
    return x.cwiseMax(lo_).cwiseMin(hi_);
  }

  /// Names of the coordinates where the tuning lies outside the box (encode clamps them).
  std::vector<std::string> outside(const Tuning& t) const {
    std::vector<std::string> out;
    const std::vector<double> v = positive_values(t);
    for (std::size_t j = 0; j < v.size(); ++j)
      if (!(v[j] >= ranges_[j].min && v[j] <= ranges_[j].max)) out.push_back(names_[j]);
    return out;
  }

  /// The tuning at search point x.  A coordinate equal to `exact_x` maps back to `exact`'s
  /// value bit for bit (exp(log g) need not be g), so the start point is the start tuning.
  Tuning decode(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::VectorXd& exact_x, const Tuning& exact) const {
    Tuning t = exact;
    int k = 0;
    // Only where `exact` lies inside the box (its encoding was not clamped).
    // On a bound, the bound itself (exp(log b) need not be b).
    auto value = [&](double given) {
      const VariableRange& b = ranges_[static_cast<std::size_t>(k)];
      const double v = b.fixed()                                       ? b.min
                       : x(k) == exact_x(k) && to_search(given) == x(k) ? given
                       : x(k) == lo_(k)                                ? b.min
                       : x(k) == hi_(k)                                ? b.max
                                                                       : from_search(x(k));
      ++k;
      return v;
    };
    for (int i = 0; i < n_; ++i) t.gains.k_s(i) = value(exact.gains.k_s(i));
    for (int i = 0; i < n_; ++i) t.gains.beta(i) = value(exact.gains.beta(i));
    t.gains.gamma = value(exact.gains.gamma);
    if (o_.vary_epsilon_sat) t.epsilon_sat = value(exact.epsilon_sat);
    if (N_.cols() > 0) {
      for (Eigen::Index c = 0; c < n_; ++c)
        for (Eigen::Index r = 0; r < N_.cols(); ++r) t.Z(r, c) = x(k++);
      t.K = K0_ + N_ * t.Z;
    }
    return t;
  }

 private:
  double to_search(double v) const { return o_.scale == GainScale::Log ? std::log(v) : v; }
  double from_search(double x) const { return o_.scale == GainScale::Log ? std::exp(x) : x; }

  /// k_s, β, γ (and ε_sat) of a tuning, in coordinate order.
  std::vector<double> positive_values(const Tuning& t) const {
    std::vector<double> v(t.gains.k_s.data(), t.gains.k_s.data() + n_);
    v.insert(v.end(), t.gains.beta.data(), t.gains.beta.data() + n_);
    v.push_back(t.gains.gamma);
    if (o_.vary_epsilon_sat) v.push_back(t.epsilon_sat);
    return v;
  }

  const OptimizeSettings& o_;
  int n_;
  Eigen::MatrixXd K0_, N_;
  double z_scale_ = 0.0;
  Eigen::VectorXd lo_, hi_;
  std::vector<VariableRange> ranges_;  ///< of the positive coordinates, in their own units
  std::vector<std::string> names_;
};

inline bool same_tuning(const Tuning& a, const Tuning& b) {
  return a.gains.k_s == b.gains.k_s && a.gains.beta == b.gains.beta && a.gains.gamma == b.gains.gamma &&
         a.epsilon_sat == b.epsilon_sat && a.K == b.K;
}

}  // namespace sjacert::gain_search
