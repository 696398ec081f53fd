#include "analysis/box/rigorous_bounders.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "analysis/certificate/gain_conditions.hpp"

namespace sjacert {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

bool contains(const Eigen::VectorXd& x, const double* lo, const double* hi) {
  for (Eigen::Index j = 0; j < x.size(); ++j)
    if (!(x(j) >= lo[j] && x(j) <= hi[j])) return false;
  return x.size() > 0;
}

/// Offer the probe as the box's point when it gives a smaller upper bound.
template <class UpperAt>
void offer_probe(const Eigen::VectorXd& probe, const double* lo, const double* hi, UpperAt&& upper_at, BoxBound& out) {
  if (!contains(probe, lo, hi)) return;
  const double u = upper_at(probe.data());
  if (u < out.upper) {
    out.upper = u;
    std::copy(probe.data(), probe.data() + probe.size(), out.point.begin());
  }
}

/// The point value of a quantity from its upper bound u and lower bound l at a point.
double search_value(double l, double u) {
  if (u == -kInf) return -1e300;
  if (!std::isfinite(u) || !std::isfinite(l)) return 1e300;
  return 0.5 * l + 0.5 * u;
}
}  // namespace

DominanceBounder::DominanceBounder(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K)
    : ldu_(B, K), affine_(B, K), m_(static_cast<int>(B.cols())) {
  ldu_.enclose_dominance_pieces(true);
}

void DominanceBounder::operator()(const double* lo, const double* hi, BoxBound& out) {
  // Two enclosures of the same pieces of ε: the centred forms (with gradient enclosures, for
  // monotonicity) and affine arithmetic (solvers/interval_ldu_affine.hpp: it keeps the
  // cancellations of T = L⁻ᵀU that interval arithmetic loses, so on wide boxes it is far
  // tighter).  Each is a valid bound, so the larger lower bound is.
  const LduBoxEnclosure& e = ldu_.enclose(lo, hi, SInverse::Skip);
  const int known = e.pivots == PivotStatus::Positive ? e.n : e.first_bad_pivot + 1;
  const PivotStatus affine = affine_.enclose(lo, hi, e.D.data(), known);
  const std::vector<AffinePiece>& apieces = affine_.pieces();
  // The affine lower bound of the piece (row, negative); +∞ when affine arithmetic rules it out
  // (T's sign proven: another piece of its row is smaller everywhere on the box).
  auto affine_lower = [&](int row, std::uint32_t negative) {
    for (const AffinePiece& a : apieces)
      if (a.row == row && a.negative == negative) return a.value.lo;
    return kInf;
  };
  // Where the box's enclosure leaves room for a smaller value: a second point, the vertex the
  // slope of the weakest piece points to (ε's minimum is mostly at a vertex).
  bool guess = false;
  if (e.pivots == PivotStatus::NotPositive || affine == PivotStatus::NotPositive) {
    out.lower = -kInf;  // a leading minor is proven ≤ 0 on the whole box
  } else if (e.pivots == PivotStatus::Positive) {
    // ε = min(1, min over the pieces f_{i,s}) (IntervalLdu::dominance_pieces): each piece's
    // centred form bounds it, and only the pieces not proven above relevant_below decide
    // monotonicity (BoxBound::relevant_below); the constant 1 is monotone both ways.
    const std::vector<DominancePiece>& pieces = ldu_.dominance_pieces();
    const bool with_affine = affine == PivotStatus::Positive;
    double lower = 1.0;
    const DominancePiece* weakest = nullptr;
    double weakest_lower = kInf;
    for (const DominancePiece& f : pieces) {
      const double l = with_affine ? std::max(f.value.lo, affine_lower(f.row, f.negative)) : f.value.lo;
      lower = std::min(lower, l);
      if (!(l > out.relevant_below) && (!weakest || l < weakest_lower)) {
        weakest = &f;
        weakest_lower = l;
      }
    }
    out.lower = with_affine ? lower : std::max(e.epsilon.lo, lower);  // both bound ε from below on the box
    for (int j = 0; j < m_; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      bool up = true, down = true;
      double magnitude = 0.0;
      for (const DominancePiece& f : pieces) {
        if (f.value.lo > out.relevant_below) continue;
        if (with_affine && affine_lower(f.row, f.negative) > out.relevant_below) continue;
        const Interval& g = f.gradient[uj];
        up = up && g.lo >= 0.0;
        down = down && g.hi <= 0.0;
        magnitude = std::max({magnitude, std::fabs(g.lo), std::fabs(g.hi)});
      }
      out.monotone[uj] = !weakest ? 0 : up ? 1 : down ? -1 : 0;
      out.influence[uj] = (hi[j] - lo[j]) * magnitude;
      if (weakest && lo[j] != hi[j]) {
        const double g = weakest->gradient[uj].mid();
        vertex_[uj] = g > 0.0 ? lo[j] : g < 0.0 ? hi[j] : out.point[uj];
        guess = true;
      } else {
        vertex_[uj] = out.point[uj];
      }
    }
  } else if (affine == PivotStatus::Positive) {
    // The centred forms cannot decide the pivots, affine arithmetic can: its pieces bound ε.
    double lower = 1.0;
    const AffinePiece* weakest = nullptr;
    for (const AffinePiece& a : apieces) {
      lower = std::min(lower, a.value.lo);
      if (!weakest || a.value.lo < weakest->value.lo) weakest = &a;
    }
    out.lower = lower;
    for (int j = 0; j < m_; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      double magnitude = 0.0;
      for (const AffinePiece& a : apieces)
        if (!(a.value.lo > out.relevant_below)) magnitude = std::max(magnitude, std::fabs(a.slope[uj]));
      out.influence[uj] = (hi[j] - lo[j]) * magnitude;
      if (weakest && lo[j] != hi[j]) {
        const double g = weakest->slope[uj];
        vertex_[uj] = g > 0.0 ? lo[j] : g < 0.0 ? hi[j] : out.point[uj];
        guess = true;
      } else {
        vertex_[uj] = out.point[uj];
      }
    }
  } else {
    out.lower = -kInf;
  }
  auto upper_at = [&](const double* x) {
    const LduBoxEnclosure& p = ldu_.enclose(x, x, SInverse::Skip);
    return p.pivots == PivotStatus::Positive ? p.epsilon.hi : p.pivots == PivotStatus::NotPositive ? -kInf : kInf;
  };
  out.upper = upper_at(out.point.data());
  if (guess) {
    const double at_vertex = upper_at(vertex_.data());
    if (at_vertex < out.upper) {
      out.upper = at_vertex;
      std::copy(vertex_.begin(), vertex_.begin() + m_, out.point.begin());
    }
  }
}

MinorBounder::MinorBounder(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K)
    : ldu_(B, K), m_(static_cast<int>(B.cols())) {}

void MinorBounder::operator()(const double* lo, const double* hi, BoxBound& out) {
  const LduBoxEnclosure& e = ldu_.enclose(lo, hi, SInverse::Skip);
  // Every minor is enclosed only when every pivot is accepted; else the minors after the first
  // pivot not accepted are not, and nothing bounds F from below.
  double lower = -kInf;
  if (e.pivots == PivotStatus::Positive) {
    lower = kInf;
    for (int k = 0; k < e.n; ++k) lower = std::min(lower, e.minors[static_cast<std::size_t>(k)].lo);
  }
  out.lower = lower;
  out.upper = upper_at(out.point.data());
}

double MinorBounder::upper_at(const double* x) {
  const LduBoxEnclosure& p = ldu_.enclose(x, x, SInverse::Skip);
  const int valid = p.pivots == PivotStatus::Positive ? p.n : p.first_bad_pivot + 1;
  double upper = kInf;
  for (int k = 0; k < valid; ++k) upper = std::min(upper, p.minors[static_cast<std::size_t>(k)].hi);
  return upper;
}

const LduBoxEnclosure& DominanceBounder::at_point(const Eigen::VectorXd& lambda) { return at_point(lambda.data()); }

const LduBoxEnclosure& DominanceBounder::at_point(const double* lambda) {
  return ldu_.enclose(lambda, lambda, SInverse::Skip);
}

BetaBounder::BetaBounder(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const ZetaBlocks& blocks, double gamma)
    : ldu_(B, K), zeta_(blocks), gamma_(gamma), Mc_(B.rows(), B.rows()) {}

Interval BetaBounder::beta_range(const LduBoxEnclosure& e) {
  const int n = e.n;
  Interval rf2(0.0);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const Interval& s = e.S_inv_at(a, b);
      const double c = s.mid();
      Mc_(a, b) = c;
      const double r = next_up(std::max(s.hi - c, c - s.lo));
      rf2 += sqr(Interval(r));
    }
  const Interval rf = sqrt(rf2);
  const ZetaEvaluator::Values z = zeta_(Mc_);
  // ζ over the box: [ζ⁻(M_c) − Lip‖R‖_F, ζ⁺(M_c) + Lip‖R‖_F], outward rounded, clamped at 0.
  auto range = [&](double lower, double upper, double lipschitz) {
    const Interval spread = rf * Interval(lipschitz);
    return Interval{std::max(0.0, (Interval(lower) - spread).lo), (Interval(upper) + spread).hi};
  };
  const Interval z1 = range(z.zeta_Nd1_lower, z.zeta_Nd1, zeta_.blocks().Nd.lipschitz);
  const Interval z2 = range(z.zeta_Nd1_dot_lower, z.zeta_Nd1_dot, zeta_.blocks().Nd_dot.lipschitz);
  return beta_required_formula(z1, z2, gamma_, e.epsilon);
}

double BetaBounder::upper_at(const double* x) {
  const LduBoxEnclosure& p = ldu_.enclose(x, x, SInverse::Enclose);
  if (p.pivots == PivotStatus::NotPositive) return -kInf;
  if (p.pivots == PivotStatus::Unknown) return kInf;
  if (p.epsilon.hi <= 0.0) return -kInf;  // ε ≤ 0 proven: β_required undefined
  if (p.epsilon.lo <= 0.0) return kInf;
  return -beta_range(p).lo;
}

double BetaBounder::point_value(const double* x) {
  const double u = upper_at(x);
  if (!std::isfinite(u)) return search_value(u, u);
  return search_value(-beta_range(ldu_.enclose(x, x, SInverse::Enclose)).hi, u);
}

void BetaBounder::operator()(const double* lo, const double* hi, BoxBound& out) {
  const LduBoxEnclosure& e = ldu_.enclose(lo, hi, SInverse::Enclose);
  out.lower = (e.pivots == PivotStatus::Positive && e.epsilon.lo > 0.0) ? -beta_range(e).hi : -kInf;
  if (e.pivots == PivotStatus::Positive) std::copy(e.S_inv_smear.begin(), e.S_inv_smear.begin() + e.m, out.influence.begin());
  out.upper = upper_at(out.point.data());
  offer_probe(probe_, lo, hi, [&](const double* x) { return upper_at(x); }, out);
}

namespace {

/// Relative allowance on the floating-point spectral norm and extreme eigenvalue of the centre
/// matrix (backward-stable solvers: relative errors of a few ε_mach·‖C‖): three orders of
/// magnitude of headroom.
constexpr double kSpectralAllowance = 1e-12;

/// Centre and Frobenius norm of the entrywise radius of an interval matrix (rows × cols,
/// row-major), the radius rounded up.
double centre_and_radius(const std::vector<Interval>& X, int rows, int cols, Eigen::MatrixXd& C) {
  C.resize(rows, cols);
  Interval r2(0.0);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) {
      const Interval& x = X[static_cast<std::size_t>(i * cols + j)];
      const double c = x.mid();
      C(i, j) = c;
      r2 += sqr(Interval(next_up(std::max(x.hi - c, c - x.lo))));
    }
  return sqrt(r2).hi;
}

}  // namespace

LyapunovBounder::LyapunovBounder(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const Eigen::MatrixXd& A,
                                 double gamma, const Eigen::VectorXd& k_s, LyapunovMargin margin)
    : ldu_(B, K), which_(margin), n_(static_cast<int>(B.rows())), gamma_(gamma),
      lambda0_(std::min(gamma, 1.0)), lambda_min_ks_(k_s.size() ? k_s.minCoeff() : 0.0) {
  const auto un = static_cast<std::size_t>(n_);
  A_.resize(un * un);
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j) A_[static_cast<std::size_t>(i * n_ + j)] = Interval(A(i, j));
  ks_.resize(un);
  ks1_.resize(un);
  for (int j = 0; j < n_; ++j) {
    ks_[static_cast<std::size_t>(j)] = Interval(k_s(j));
    ks1_[static_cast<std::size_t>(j)] = Interval(k_s(j)) + Interval(1.0);
  }
  M_.resize(un * 2 * un);
  W_.resize(4 * un * un);
}

Interval LyapunovBounder::margin_range(const LduBoxEnclosure& e) {
  const int n = n_;
  ntilde2_entries<Interval>(
      n, gamma_, Interval(1.0), [&](int i, int j) { return A_[static_cast<std::size_t>(i * n + j)]; },
      [&](int i, int j) { return e.S_inv_at(i, j); }, [&](int i, int j) { return e.T_at(i, j); }, ks1_.data(),
      [&](int i, int j, const Interval& v) { M_[static_cast<std::size_t>(i * 2 * n + j)] = v; });
  if (which_ == LyapunovMargin::Paper) {
    const double rf = centre_and_radius(M_, n, 2 * n, C_);
    const double c = C_.jacobiSvd().singularValues()(0);
    const Interval rho2{std::max(0.0, (Interval(c * (1.0 - kSpectralAllowance)) - Interval(rf)).lo),
                        (Interval(c * (1.0 + kSpectralAllowance)) + Interval(rf)).hi};
    if (!(lambda_min_ks_.lo > 0.0)) return Interval(-kInf, -kInf);
    return lambda0_ - sqr(rho2) / (Interval(4.0) * lambda_min_ks_);
  }
  lyapunov_derivative_entries<Interval>(
      n, gamma_, Interval(1.0), Interval(0.5), [&](int i, int j) { return M_[static_cast<std::size_t>(i * 2 * n + j)]; },
      ks_.data(), [&](int i, int j, const Interval& v) { W_[static_cast<std::size_t>(i * 2 * n + j)] = v; });
  const double rf = centre_and_radius(W_, 2 * n, 2 * n, C_);
  const double lmin =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(C_, Eigen::EigenvaluesOnly).eigenvalues()(0);
  const double allowance = kSpectralAllowance * C_.norm();
  return Interval((Interval(lmin) - Interval(allowance) - Interval(rf)).lo,
                  (Interval(lmin) + Interval(allowance) + Interval(rf)).hi);
}

Interval LyapunovBounder::at(const double* x) {
  const LduBoxEnclosure& p = ldu_.enclose(x, x, SInverse::Enclose);
  if (p.pivots == PivotStatus::Positive) return margin_range(p);
  if (p.pivots == PivotStatus::NotPositive) return Interval(-kInf, -kInf);
  return Interval::entire();
}

double LyapunovBounder::point_value(const double* x) {
  const Interval v = at(x);
  return search_value(v.lo, v.hi);
}

bool LyapunovBounder::proven_by_minors(const double* lo, const double* hi, BoxBound& out) {
  const int n = n_;
  auto A = [&](int i, int j) { return ldu_.constant(A_[static_cast<std::size_t>(i * n + j)]); };
  const CentredScalar gamma = ldu_.constant(gamma_), one = ldu_.constant(Interval(1.0));
  std::array<CentredScalar, kMaxIntervalStates> ks1{}, ks{};
  for (int j = 0; j < n; ++j) {
    ks1[static_cast<std::size_t>(j)] = ldu_.constant(ks1_[static_cast<std::size_t>(j)]);
    ks[static_cast<std::size_t>(j)] = ldu_.constant(ks_[static_cast<std::size_t>(j)]);
  }
  int r = 0;  // the size of the matrix whose leading minors decide
  if (which_ == LyapunovMargin::W && gamma_.lo > 0.0) {
    // W = [[γI, −½M_eᵀ], [−½M_e, I + k_s − ½(M_r + M_rᵀ)]] ≻ 0 ⇔ γ > 0 and its Schur complement
    // Y = I + k_s − ½(M_r + M_rᵀ) − M_e M_eᵀ/(4γ) ≻ 0 (n×n): the first n pivots of W are the
    // constant γ, so the recurrence of W itself would spend most of its work on the zeros of γI.
    // With SA = S⁻¹(A + γI), M_e = I − γ SA and M_r = SA − T̄ diag(k_s + 1), Y expands to
    //   Y = (1 − 1/(4γ)) I + k_s − ¼(SA + SAᵀ) − (γ/4) SA SAᵀ + ½(T̄K + (T̄K)ᵀ),  K = diag(k_s + 1),
    // where the two terms in SA that M_r and M_e M_eᵀ contribute are merged into one.
    r = n;
    Yc_.resize(static_cast<std::size_t>(r * r), one);
    Mc_.resize(static_cast<std::size_t>(n * n), one);  // SA here
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        CentredScalar sa = ldu_.S_inv_scalar(i, 0) * (j == 0 ? A(0, j) + gamma : A(0, j));
        for (int p = 1; p < n; ++p) sa = sa + ldu_.S_inv_scalar(i, p) * (p == j ? A(p, j) + gamma : A(p, j));
        Mc_[static_cast<std::size_t>(i * n + j)] = sa;
      }
    auto SA = [&](int i, int j) -> const CentredScalar& { return Mc_[static_cast<std::size_t>(i * n + j)]; };
    const CentredScalar quarter = ldu_.constant(Interval(0.25)), half = ldu_.constant(Interval(0.5));
    const CentredScalar gamma_quarter = ldu_.constant(Interval(0.25) * gamma_);
    const CentredScalar diagonal = ldu_.constant(Interval(1.0) - Interval(0.25) / gamma_);
    for (int i = 0; i < n; ++i)
      for (int k = i; k < n; ++k) {
        CentredScalar ss = SA(i, 0) * SA(k, 0);
        for (int p = 1; p < n; ++p) ss = ss + SA(i, p) * SA(k, p);
        CentredScalar y = ldu_.constant(Interval(0.0)) - quarter * (SA(i, k) + SA(k, i)) - gamma_quarter * ss;
        if (i == k) y = y + diagonal + ks[static_cast<std::size_t>(i)];
        else y = y + half * (ldu_.T_scalar(i, k) * ks1[static_cast<std::size_t>(k)]);  // ½(T̄K)_ik, (T̄K)_ki = 0
        Yc_[static_cast<std::size_t>(i * r + k)] = y;
        Yc_[static_cast<std::size_t>(k * r + i)] = y;
      }
  } else {
    Mc_.resize(static_cast<std::size_t>(2 * n * n), one);
    ntilde2_entries<CentredScalar>(
        n, gamma, one, A, [&](int i, int j) { return ldu_.S_inv_scalar(i, j); },
        [&](int i, int j) { return ldu_.T_scalar(i, j); }, ks1.data(),
        [&](int i, int j, const CentredScalar& v) { Mc_[static_cast<std::size_t>(i * 2 * n + j)] = v; });
    if (which_ == LyapunovMargin::Paper) {
      // φ > 0 ⇔ ‖M‖₂² < c = 4λ0λ_min(k_s) ⇔ c·I − M Mᵀ ≻ 0 (n×n).
      if (!(lambda_min_ks_.lo > 0.0) || !(lambda0_.lo > 0.0)) return false;
      const CentredScalar c = ldu_.constant(Interval(4.0) * lambda0_ * lambda_min_ks_);
      r = n;
      Yc_.resize(static_cast<std::size_t>(r * r), one);
      for (int i = 0; i < n; ++i)
        for (int j = i; j < n; ++j) {
          CentredScalar s = Mc_[static_cast<std::size_t>(i * 2 * n)] * Mc_[static_cast<std::size_t>(j * 2 * n)];
          for (int q = 1; q < 2 * n; ++q)
            s = s + Mc_[static_cast<std::size_t>(i * 2 * n + q)] * Mc_[static_cast<std::size_t>(j * 2 * n + q)];
          const CentredScalar y = i == j ? c - s : ldu_.constant(Interval(0.0)) - s;
          Yc_[static_cast<std::size_t>(i * r + j)] = y;
          Yc_[static_cast<std::size_t>(j * r + i)] = y;
        }
    } else {  // W with γ not proven positive: its own 2n×2n minors
      r = 2 * n;
      Yc_.resize(static_cast<std::size_t>(r * r), one);
      lyapunov_derivative_entries<CentredScalar>(
          n, gamma, one, ldu_.constant(Interval(0.5)),
          [&](int i, int j) { return Mc_[static_cast<std::size_t>(i * 2 * n + j)]; }, ks.data(),
          [&](int i, int j, const CentredScalar& v) { Yc_[static_cast<std::size_t>(i * r + j)] = v; });
    }
  }
  const PivotStatus status = ldu_.minors_of(Yc_, r, minors_);
  if (status == PivotStatus::Positive) return true;
  // Split where the undecided minor is most sensitive.
  const CentredScalar& open = minors_.back();
  for (int j = 0; j < ldu_.m(); ++j) {
    const Interval& g = open.gradient(j);
    out.influence[static_cast<std::size_t>(j)] = (hi[j] - lo[j]) * std::max(std::fabs(g.lo), std::fabs(g.hi));
  }
  return false;
}

void LyapunovBounder::operator()(const double* lo, const double* hi, BoxBound& out) {
  const LduBoxEnclosure& e = ldu_.enclose(lo, hi, SInverse::Enclose);
  out.lower = e.pivots == PivotStatus::Positive ? margin_range(e).lo : -kInf;
  // Sylvester's criterion decides margin > 0, so only a decision at 0 may use it (there
  // relevant_below is the threshold; a minimisation ignores `proved`).
  if (e.pivots == PivotStatus::Positive && !(out.lower > 0.0) && out.relevant_below == 0.0)
    out.proved = proven_by_minors(lo, hi, out);
  out.upper = at(out.point.data()).hi;
  offer_probe(probe_, lo, hi, [&](const double* x) { return at(x).hi; }, out);
}

}  // namespace sjacert
