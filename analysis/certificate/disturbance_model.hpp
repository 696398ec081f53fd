#pragma once
/// The exact reference trajectory x_m(t) of (7) from x_m(0) = scenario.xm0 and the disturbance
/// terms of (12) on it (docs/paper-notes.md §3):
///     N_d = A ẋ_m − ẍ_m + ḟ(t),   Ṅ_d = A ẍ_m − x⃛_m + f̈(t),
/// with the gust (4), which depends on t only (ḟ(x_m, t) = ḟ(t)).
///
/// Closed form.  x_m(t) = x_p(t) + e^{A_m t}(x_m(0) − x_p(0)) with the sinusoidal steady state
/// x_p(t) = Im[(jωI − A_m)⁻¹ B_m a e^{j(ωt+φ)}] (or the constant −A_m⁻¹B_m a after a step);
/// the derivatives follow from the model, the gust's in closed form (model/gust.hpp).  After the
/// last discontinuity (events_end()), N_d(t) = N_p(t) + C_N x_tr(t) and Ṅ_d(t) = Ṅ_p(t) +
/// C_Ṅ x_tr(t) with the periodic parts N_p(t) = n_s sin ωt + n_c cos ωt (the two columns of
/// Np()), the transient x_tr = x_m − x_p and C_N = (A − A_m)A_m, C_Ṅ = C_N A_m.

#include <Eigen/Dense>

#include "model/scenario.hpp"
#include "solvers/matrix_exponential.hpp"

namespace sjacert {

/// The amplitude of the sinusoid t ↦ P·[sin ωt; cos ωt] for an n×2 matrix P: its exact sup
/// over t of the Euclidean norm, σ_max(P) (closed form of the 2×2 Gram matrix PᵀP).
double sinusoid_amplitude(const Eigen::Ref<const Eigen::MatrixXd>& P);

/// A piece [a, b] of the time axis on which N_d and Ṅ_d are smooth; the discontinuities (gust
/// onset and end, a step of δ) are segment ends, so each segment's formulas give the one-sided
/// limits there.
struct DisturbanceSegment {
  double a = 0.0, b = 0.0;
  bool after_step = false;  ///< the reference input has stepped
  bool in_gust = false;     ///< the gust acts on [a, b]
};

class DisturbanceModel {
 public:
  /// The scenario's reference model, input, plant A and gust (scenario.gust.enabled decides
  /// whether the gust is included).
  explicit DisturbanceModel(const Scenario& scenario);

  double omega() const { return omega_; }                ///< rad/s of the periodic part
  const Eigen::MatrixXd& Np() const { return Np_; }      ///< n×2: N_p = col0 sin ωt + col1 cos ωt
  const Eigen::MatrixXd& Ndp() const { return Ndp_; }    ///< n×2, the same for Ṅ_d
  bool gust() const { return gust_ && end_ > 0.0; }
  double onset() const { return onset_; }
  double gust_end() const { return end_; }
  double gust_duration_s() const { return end_ - onset_; }
  bool has_step() const { return has_step_ && step_time_ > 0.0; }
  double step_time() const { return step_time_; }
  /// The last discontinuity (gust end, step), s; 0 when there is none.
  double events_end() const;
  const Eigen::MatrixXd& C_N() const { return C_N_; }    ///< (A − A_m) A_m
  const Eigen::MatrixXd& C_dN() const { return C_dN_; }  ///< C_N A_m

  /// The transient x_m − x_p at a time t ≥ events_end().
  Eigen::VectorXd final_transient(double t) const;
  /// The transient x_tr = x_m − x_p at t with the formulas of `segment` (which contains t), x_p
  /// the steady state of the segment's input (the sinusoid, the constant after a step, zero
  /// before it or without input).  On the segment N_d = N_p + C_N x_tr + ḟ and Ṅ_d = Ṅ_p +
  /// C_Ṅ x_tr + f̈, with ẋ_tr = A_m x_tr.
  Eigen::VectorXd transient(double t, const DisturbanceSegment& segment) const;
  /// Bounds of the gust's time derivatives on a segment where it acts: sup_t ‖f⁽ᵏ⁾(t)‖ =
  /// ‖g‖·a·wᵏ for f = g·a·(1 − cos w(t − onset)); 0 when the gust is off.
  double gust_derivative_bound(int k) const;

  /// [N_d; Ṅ_d] (size 2n) at t, with the formulas of `segment` (which contains t).
  Eigen::VectorXd evaluate(double t, const DisturbanceSegment& segment) const;

 private:
  Eigen::MatrixXd A_, A_m_;
  Eigen::VectorXd B_m_;
  ReferenceInput input_;
  Eigen::Index n_;
  MatrixExponential prop_;
  double omega_ = 0.0;
  Eigen::VectorXcd xp_hat_;
  Eigen::MatrixXd Np_, Ndp_;
  Eigen::VectorXd transient0_, final_x0_, x_ss_;
  double final_t0_ = 0.0, step_time_ = 0.0;
  bool has_step_ = false;
  bool gust_ = false;
  Eigen::VectorXd g_;
  double onset_ = 0.0, end_ = 0.0, a_ = 0.0, w_ = 0.0;
  Eigen::MatrixXd C_N_, C_dN_;
};

}  // namespace sjacert
