#include "analysis/certificate/zeta.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "analysis/certificate/disturbance_model.hpp"

namespace sjacert {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Relative and absolute (in units of the centre's norm) round-up of a block radius: the
/// computed distances and the bound ‖M c‖ + σ r carry relative rounding errors of a few 2⁻⁵³;
/// 1e-12 covers them with a wide margin, so pruning never drops a block that holds the max.
constexpr double kRadiusRoundUp = 1e-12;
/// Headroom on σ ≥ ‖M‖₂: the eigenvalue solvers' relative error is ~1e-15 for symmetric M.
constexpr double kEigenvalueHeadroom = 1e-9;
/// Relative round-up of the Frobenius norm (the cap of σ) and of the Lipschitz constants.
constexpr double kNormRoundUp = 1e-12;

/// Centre (mean) and radius (largest distance of a member to the centre, rounded up) of the
/// ranges of `size` consecutive columns of V.
void ranges(const Eigen::MatrixXd& V, Eigen::Index size, Eigen::MatrixXd& centres, Eigen::VectorXd& radii) {
  const Eigen::Index K = V.cols(), nb = (K + size - 1) / size;
  centres.resize(V.rows(), nb);
  radii.resize(nb);
  for (Eigen::Index b = 0; b < nb; ++b) {
    const Eigen::Index k0 = b * size, len = std::min(size, K - k0);
    centres.col(b) = V.middleCols(k0, len).rowwise().mean();
    double r = 0.0;
    for (Eigen::Index k = k0; k < k0 + len; ++k) r = std::max(r, (V.col(k) - centres.col(b)).norm());
    radii(b) = r * (1.0 + kRadiusRoundUp) + kRadiusRoundUp * centres.col(b).norm();
  }
}

ZetaSignal make_signal(const Eigen::MatrixXd& V, const Eigen::MatrixXd& P, double tau, double chord,
                       double interpolation) {
  ZetaSignal s;
  s.samples = V;
  s.samples_by_row = V;
  s.norms = V.colwise().norm().transpose();
  ranges(V, kZetaBlockSamples, s.block_centres, s.block_radii);
  ranges(V, kZetaBlockSamples * kZetaBlocksPerGroup, s.group_centres, s.group_radii);
  s.periodic = P;
  s.tail_bound = tau;
  s.chord_error = chord;
  s.interpolation_bound = interpolation;
  double vmax = 0.0;
  for (Eigen::Index k = 0; k < V.cols(); ++k) vmax = std::max(vmax, V.col(k).norm());
  const double p2 = P.size() ? Eigen::JacobiSVD<Eigen::MatrixXd>(P).singularValues()(0) : 0.0;
  s.lipschitz =
      std::max(vmax * (1.0 + kZetaRoundingAllowance) + interpolation, p2 + tau) * (1.0 + kNormRoundUp) +
      std::numeric_limits<double>::min();
  return s;
}

/// An upper bound of ‖M‖₂ = max |λ| for a symmetric M: the closed-form 3×3 eigenvalues when
/// n = 3, the iterative solver otherwise, with headroom; capped by ‖M‖_F ≥ ‖M‖₂.
double symmetric_norm2_bound(const Eigen::MatrixXd& M, double norm_F, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>& eig) {
  double lmax = 0.0;
  if (M.rows() == 3) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> e3;
    e3.computeDirect(Eigen::Matrix3d(M), Eigen::EigenvaluesOnly);
    lmax = std::max(std::abs(e3.eigenvalues()(0)), std::abs(e3.eigenvalues()(2)));
  } else if (M.rows() > 0) {
    eig.compute(M, Eigen::EigenvaluesOnly);
    lmax = eig.eigenvalues().cwiseAbs().maxCoeff();
  }
  return std::min(lmax * (1.0 + kEigenvalueHeadroom) + 1e-300, norm_F * (1.0 + kNormRoundUp));
}

}  // namespace

ZetaBlocks::ZetaBlocks(const DisturbanceSamples& s)
    : status(s.status),
      t(s.t),
      final_level(s.final_level),
      Nd(make_signal(s.Nd, s.Nd_periodic, s.tail_bound_Nd, s.chord_error_Nd, s.interpolation_bound_Nd)),
      Nd_dot(make_signal(s.Nd_dot, s.Nd_dot_periodic, s.tail_bound_Nd_dot, s.chord_error_Nd_dot,
                         s.interpolation_bound_Nd_dot)) {}

ZetaEvaluator::ZetaEvaluator(const ZetaBlocks& blocks)
    : blocks_(&blocks),
      eig_(blocks.Nd.samples.rows()),
      MP_(blocks.Nd.samples.rows(), 2),
      MB_(blocks.Nd.samples.rows(), kZetaBlockSamples),
      MC_(blocks.Nd.samples.rows(), kZetaBlocksPerGroup),
      MG_(blocks.Nd.samples.rows(),
          std::max<Eigen::Index>(1, std::max(blocks.Nd.group_radii.size(), blocks.Nd_dot.group_radii.size()))),
      q_(kZetaBlockSamples),
      block_bound_(kZetaBlocksPerGroup),
      group_bound_(MG_.cols()) {}

void ZetaEvaluator::prepare(const Eigen::MatrixXd& M) {
  assert(M.rows() == blocks_->Nd.samples.rows() && M.cols() == M.rows());
  norm_F_ = M.norm();
  sigma_ = symmetric_norm2_bound(M, norm_F_, eig_);
  if (M.rows() == 3) M3_ = M;
}

/// ‖M v_k‖² for the samples k0 .. k0 + len − 1 into q_.  The products for n = 3 are the
/// fixed-size 3×3 kernel (the paper's size); every ζ goes through this one function.
template <int N>
void ZetaEvaluator::block_squared_norms(const ZetaSignal& signal, const Eigen::MatrixXd& M, Eigen::Index k0,
                                        Eigen::Index len) {
  if constexpr (N == 3) {
    // (M3_ * v).squaredNorm() with Eigen's own operations in Eigen's order (so the same bits,
    // tested against it): rows 0 and 1 of the product from the left (one SSE packet), row 2 as
    // x0 + (x1 + x2) (its unrolled sum), then (a² + b²) + c².  The samples by row make the
    // loop one over contiguous arrays, which the compiler vectorizes across samples.
    const Eigen::Index K = signal.samples_by_row.cols();
    const double* x = signal.samples_by_row.data() + k0;
    const double* y = x + K;
    const double* z = y + K;
    const double m00 = M3_(0, 0), m01 = M3_(0, 1), m02 = M3_(0, 2);
    const double m10 = M3_(1, 0), m11 = M3_(1, 1), m12 = M3_(1, 2);
    const double m20 = M3_(2, 0), m21 = M3_(2, 1), m22 = M3_(2, 2);
    double* q = q_.data();
    for (Eigen::Index j = 0; j < len; ++j) {
      const double a = (m00 * x[j] + m01 * y[j]) + m02 * z[j];
      const double b = (m10 * x[j] + m11 * y[j]) + m12 * z[j];
      const double c = m20 * x[j] + (m21 * y[j] + m22 * z[j]);
      q[j] = (a * a + b * b) + c * c;
    }
  } else {
    MB_.leftCols(len).noalias() = M.lazyProduct(signal.samples.middleCols(k0, len));
    q_.head(len) = MB_.leftCols(len).colwise().squaredNorm();
  }
}

/// M times the centres c0 .. c0 + count − 1 into the first columns of `out`: coefficient-based
/// (n×n times n×(a few), where the blocked matrix product's packing costs more than the
/// arithmetic), fixed-size for n = 3.
void ZetaEvaluator::centre_products(const Eigen::MatrixXd& M, const Eigen::MatrixXd& centres, Eigen::Index c0,
                                    Eigen::Index count, Eigen::MatrixXd& out) const {
  if (M.rows() == 3) {
    const Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>> C(centres.data(), 3, centres.cols());
    Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic>> O(out.data(), 3, out.cols());
    for (Eigen::Index j = 0; j < count; ++j) O.col(j).noalias() = M3_ * C.col(c0 + j);
  } else {
    out.leftCols(count).noalias() = M.lazyProduct(centres.middleCols(c0, count));
  }
}

ZetaEvaluator::Scan ZetaEvaluator::scan(const ZetaSignal& signal, const Eigen::MatrixXd& M, double floor, Track track) {
  Scan r;
  const Eigen::Index K = signal.samples.cols();
  if (K == 0) return r;
  const Eigen::Index B = kZetaBlockSamples, G = kZetaBlocksPerGroup;
  const Eigen::Index nb = signal.block_radii.size(), ng = signal.group_radii.size();
  // A range can hold a sample above the running max only if its bound reaches it.
  auto threshold = [&] { return std::max(std::sqrt(r.max_squared), floor); };
  auto scan_block = [&](Eigen::Index b) {
    const Eigen::Index k0 = b * B, len = std::min(B, K - k0);
    if (M.rows() == 3) block_squared_norms<3>(signal, M, k0, len);
    else block_squared_norms<Eigen::Dynamic>(signal, M, k0, len);
    r.visited += static_cast<long>(len);
    if (track == Track::ValueOnly) {
      r.max_squared = std::max(r.max_squared, q_.head(len).maxCoeff());
      return;
    }
    for (Eigen::Index j = 0; j < len; ++j) {
      const Eigen::Index k = k0 + j;
      const double q = q_(j);
      // Ties: the larger ‖v‖, then the earlier sample.
      const bool better = q > r.max_squared ||
                          (q == r.max_squared && (r.arg < 0 || signal.norms(k) > signal.norms(r.arg) ||
                                                  (signal.norms(k) == signal.norms(r.arg) && k < r.arg)));
      if (better) {
        r.max_squared = q;
        r.arg = k;
      }
    }
  };
  auto scan_group = [&](Eigen::Index g) {
    const Eigen::Index b0 = g * G, nbg = std::min(G, nb - b0);
    centre_products(M, signal.block_centres, b0, nbg, MC_);
    for (Eigen::Index i = 0; i < nbg; ++i) block_bound_(i) = MC_.col(i).norm() + sigma_ * signal.block_radii(b0 + i);
    // The block with the largest bound first, so that the running max is high early.
    Eigen::Index top = 0;
    block_bound_.head(nbg).maxCoeff(&top);
    for (Eigen::Index t = -1; t < nbg; ++t) {
      const Eigen::Index i = t < 0 ? top : t;
      if (t >= 0 && i == top) continue;
      if (block_bound_(i) < threshold()) continue;
      scan_block(b0 + i);
    }
  };
  centre_products(M, signal.group_centres, 0, ng, MG_);
  Eigen::Index first = -1;
  double best_bound = -1.0;
  for (Eigen::Index g = 0; g < ng; ++g) {
    group_bound_(g) = MG_.col(g).norm() + sigma_ * signal.group_radii(g);
    if (group_bound_(g) > best_bound) {
      best_bound = group_bound_(g);
      first = g;
    }
  }
  if (first >= 0) scan_group(first);
  for (Eigen::Index g = 0; g < ng; ++g)
    if (g != first && group_bound_(g) >= threshold()) scan_group(g);
  return r;
}

double ZetaEvaluator::periodic_amplitude(const ZetaSignal& signal, const Eigen::MatrixXd& M) {
  MP_.noalias() = M * signal.periodic;
  return sinusoid_amplitude(MP_);
}

ZetaEvaluator::Values ZetaEvaluator::operator()(const Eigen::MatrixXd& S_inv) {
  Values v;
  if (blocks_->status != DisturbanceStatus::Bounded) {
    v.zeta_Nd1 = v.zeta_Nd1_dot = kInf;
    return v;
  }
  prepare(S_inv);
  v.zeta_Nd1 = zeta_plus(blocks_->Nd, S_inv, 0.0, v.zeta_Nd1_lower, v.visited);
  v.zeta_Nd1_dot = zeta_plus(blocks_->Nd_dot, S_inv, 0.0, v.zeta_Nd1_dot_lower, v.visited);
  return v;
}

double ZetaEvaluator::zeta_plus(const ZetaSignal& signal, const Eigen::MatrixXd& M, double floor, double& lower,
                                long& visited, bool* above_floor) {
  constexpr double up = 1.0 + kZetaRoundingAllowance, down = 1.0 - kZetaRoundingAllowance;
  // The tail is part of ζ⁺ anyway: samples whose bound stays below it need not be scanned.
  // (Below that floor the scan's max may be short of the sampled max, but ζ⁺ is the tail's
  // value either way: s·up + interpolation ≤ tl·up for every s ≤ tl − interpolation.)
  const double amplitude = periodic_amplitude(signal, M);
  const double tl = amplitude + norm_F_ * signal.tail_bound;
  const double interpolation = sigma_ * signal.interpolation_bound;
  const Scan s = scan(signal, M, std::max({0.0, tl - interpolation, floor}), Track::ValueOnly);
  visited = std::max(visited, s.visited);
  const double sampled = std::sqrt(s.max_squared);
  if (above_floor) *above_floor = sampled > floor;
  lower = std::max(sampled, amplitude) * down;
  return std::max(sampled * up + interpolation, tl * up);
}

double ZetaEvaluator::sampled_bound(const ZetaSignal& signal, const Eigen::MatrixXd& M) {
  const Eigen::Index ng = signal.group_radii.size();
  if (ng == 0) return 0.0;
  centre_products(M, signal.group_centres, 0, ng, MG_);
  double bound = 0.0;
  for (Eigen::Index g = 0; g < ng; ++g) bound = std::max(bound, MG_.col(g).norm() + sigma_ * signal.group_radii(g));
  return bound;
}

double ZetaEvaluator::beta_required_above(const Eigen::MatrixXd& S_inv, double gamma, double epsilon,
                                          double relevant_above, long& visited, bool& exact) {
  exact = true;
  if (blocks_->status != DisturbanceStatus::Bounded) return beta_required(kInf, kInf, gamma, epsilon);
  if (!(epsilon > 0.0) || !(gamma > 0.0)) return beta_required(0.0, 0.0, gamma, epsilon);
  prepare(S_inv);
  constexpr double up = 1.0 + kZetaRoundingAllowance;
  const bool prune = relevant_above > 0.0 && std::isfinite(relevant_above);
  double lower = 0.0;
  // First ζ_Nd1, against the most ζ⁺_Ṅd1 can be (its groups' bounds, or its tail): β > T needs
  // ζ⁺_Nd1 > T ε − U/γ, so a scan floor F below that (as for ζ_Ṅd1 below) either finds ζ_Nd1
  // exactly or shows that β ≤ T; then ζ_Ṅd1 is not scanned at all and its tail value, no larger
  // than its ζ⁺, stands in for it.
  double floor1 = 0.0, z2_low = 0.0, Z1 = 0.0;
  if (prune) {
    const ZetaSignal& d = blocks_->Nd_dot;
    const double amplitude = periodic_amplitude(d, S_inv);
    const double tl = amplitude + norm_F_ * d.tail_bound;
    z2_low = tl * up;
    const double U = std::max(sampled_bound(d, S_inv) * up + sigma_ * d.interpolation_bound, z2_low) * (1.0 + 1e-9);
    Z1 = relevant_above * epsilon * (1.0 - 1e-9) - U / gamma;
    if (Z1 > 0.0 && std::isfinite(Z1))
      floor1 = std::max(0.0, (Z1 - sigma_ * blocks_->Nd.interpolation_bound) / up * (1.0 - 1e-9));
  }
  bool above1 = true;
  const double z1 = zeta_plus(blocks_->Nd, S_inv, floor1, lower, visited, &above1);
  // With the sampled max at most F, ζ⁺_Nd1 ≤ max(F·up + interpolation, tail·up), whose first
  // term is below Z1: so ζ⁺_Nd1 < Z1 exactly when the tail's term is, i.e. when z1 (the
  // larger of the scan's term and the tail's) is.  Otherwise the tail's term is ζ⁺_Nd1 itself.
  if (floor1 > 0.0 && !above1 && z1 < Z1) {
    exact = false;
    return beta_required(z1, z2_low, gamma, epsilon);
  }
  // β > T needs ζ⁺_Ṅd1 > (T ε − ζ⁺_Nd1) γ =: Z, and ζ⁺_Ṅd1 = max(s·up + interpolation, tail·up)
  // with s the sampled max; so a scan floor F with F·up + interpolation < Z leaves every point
  // with s ≤ F below T (its β is then computed from a max no larger than s, so no larger than
  // its own), while every point with s > F is scanned exactly.  The margins of 1e-9 absorb the
  // rounding of Z and of β's own evaluation.
  double floor = 0.0;
  if (prune && std::isfinite(z1)) {
    const double Z = (relevant_above * epsilon * (1.0 - 1e-9) - z1) * gamma;
    const double interpolation = sigma_ * blocks_->Nd_dot.interpolation_bound;
    if (Z > 0.0 && std::isfinite(Z)) floor = std::max(0.0, (Z - interpolation) / up * (1.0 - 1e-9));
  }
  bool above = true;
  const double z2 = zeta_plus(blocks_->Nd_dot, S_inv, floor, lower, visited, &above);
  exact = floor == 0.0 || above;
  return beta_required(z1, z2, gamma, epsilon);
}

ZetaBound ZetaEvaluator::report_one(const ZetaSignal& signal, const Eigen::MatrixXd& S_inv) {
  ZetaBound z;
  const Eigen::Index n = S_inv.rows();
  const ZetaBlocks& b = *blocks_;
  if (b.status != DisturbanceStatus::Bounded) {
    z.value = z.lower = z.sampled = z.tail = z.interpolation = kInf;
    z.per_component = Eigen::VectorXd::Constant(n, kInf);
    return z;
  }
  const bool any = signal.samples.cols() > 0;
  // The sampled max itself (not only where it exceeds the tail): no floor.
  const Scan s = scan(signal, S_inv, 0.0, Track::Argmax);
  z.sampled = any ? std::sqrt(s.max_squared) : 0.0;
  z.attained_at = any ? b.t(s.arg) : 0.0;
  z.steady_state_amplitude = periodic_amplitude(signal, S_inv);
  z.tail = z.steady_state_amplitude + norm_F_ * signal.tail_bound;
  z.interpolation = sigma_ * signal.interpolation_bound;
  constexpr double up = 1.0 + kZetaRoundingAllowance, down = 1.0 - kZetaRoundingAllowance;
  z.value = std::max(z.sampled * up + z.interpolation, z.tail * up);
  z.lower = std::max(z.sampled, z.steady_state_amplitude) * down;
  z.tail_dominates = z.tail * up > z.sampled * up + z.interpolation;
  z.sampling_error_estimate = norm_F_ * signal.chord_error;
  // Per component, and the max before the final refinement level: every sample.
  const Eigen::MatrixXd Y = S_inv * signal.samples;
  z.per_component = Eigen::VectorXd::Zero(n);
  double coarse = 0.0;
  for (Eigen::Index k = 0; k < Y.cols(); ++k) {
    z.per_component = z.per_component.cwiseMax(Y.col(k).cwiseAbs());
    if (!b.final_level[static_cast<std::size_t>(k)]) coarse = std::max(coarse, Y.col(k).norm());
  }
  z.last_refinement_change = z.sampled - coarse;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double amp_i = std::hypot(MP_(i, 0), MP_(i, 1));
    const double row = S_inv.row(i).norm();
    z.per_component(i) = std::max(z.per_component(i) * (1.0 + kZetaRoundingAllowance) + row * signal.interpolation_bound,
                                  amp_i + row * signal.tail_bound);
  }
  return z;
}

ZetaBounds ZetaEvaluator::report(const Eigen::MatrixXd& S_inv) {
  if (blocks_->status == DisturbanceStatus::Bounded) prepare(S_inv);
  ZetaBounds z;
  z.Nd1 = report_one(blocks_->Nd, S_inv);
  z.Nd1_dot = report_one(blocks_->Nd_dot, S_inv);
  return z;
}

ZetaBounds zeta_bounds(const ZetaBlocks& blocks, const Eigen::MatrixXd& S_inv) {
  return ZetaEvaluator(blocks).report(S_inv);
}

ZetaBounds zeta_bounds(const DisturbanceSamples& samples, const Eigen::MatrixXd& S_inv) {
  return zeta_bounds(ZetaBlocks(samples), S_inv);
}

double beta_required(double zeta_Nd1, double zeta_Nd1_dot, double gamma, double epsilon) {
  if (!(epsilon > 0.0) || !(gamma > 0.0)) return kInf;
  return beta_required_formula(zeta_Nd1, zeta_Nd1_dot, gamma, epsilon);
}

}  // namespace sjacert
