#pragma once
/// Student t distribution: the CDF and the quantile used for confidence intervals of
/// least-squares estimates (θ̂ ± t_{(1+L)/2, ν}·se).
///
/// Implemented here because none of the toolkit's dependencies provides it (Eigen, Ceres,
/// NLopt do not; Boost.Math is not a dependency).  The CDF goes through the regularized
/// incomplete beta function, F(t) = 1 − ½ I_{ν/(ν+t²)}(ν/2, ½) for t ≥ 0, evaluated by the
/// continued fraction of Numerical Recipes §6.4 (modified Lentz), accurate to about 1e-14.  The
/// quantile solves F(t) = p by bracketing and bisection on the monotone CDF down to the spacing
/// of doubles, so its accuracy is that of the CDF.

namespace sjacert {

/// Regularized incomplete beta function I_x(a, b), a, b > 0, 0 ≤ x ≤ 1.
double regularized_incomplete_beta(double a, double b, double x);

/// P(T ≤ t) for T ~ Student t with ν > 0 degrees of freedom.
double student_t_cdf(double t, double dof);

/// The p-quantile of Student t with ν > 0 degrees of freedom, 0 < p < 1.
double student_t_quantile(double p, double dof);

}  // namespace sjacert
