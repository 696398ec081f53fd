#pragma once
/// Student t distribution: the CDF and the quantile used for confidence intervals of
/// least-squares estimates (θ̂ ± t_{(1+L)/2, ν}·se).
///
/// Implemented here because none of the toolkit's dependencies provides it (Eigen, Ceres,
/// NLopt do not; Boost.Math is not a dependency).  The CDF goes through the regularized
/// incomplete beta function, F(t) = 1 − ½ I_{ν/(ν+t²)}(ν/2, ½) for t ≥ 0, evaluated by the
/// continued fraction of Numerical Recipes §6.4 (modified Lentz), with 1 − x passed exactly and
/// ln[Γ(a+b)/Γ(a)] from its asymptotic series for large a; the tail is accurate to about 1e-10
/// relative for ν ≤ 1e6 (tested against the normal limit with its 1/ν correction), degrading
/// like ν·ε beyond (2e-8 at ν = 1e9, where the continued fraction loses digits).  The quantile solves
/// P(T > t) = min(p, 1 − p) by bracketing and bisection on the monotone tail down to the spacing
/// of doubles, so its accuracy is that of the tail.

namespace sjacert {

/// Regularized incomplete beta function I_x(a, b), a, b > 0, 0 ≤ x ≤ 1.
double regularized_incomplete_beta(double a, double b, double x);

/// P(T ≤ t) for T ~ Student t with ν > 0 degrees of freedom.
double student_t_cdf(double t, double dof);

/// The p-quantile of Student t with ν > 0 degrees of freedom, 0 < p < 1.
double student_t_quantile(double p, double dof);

}  // namespace sjacert
