#include "solvers/interval_ldu_affine.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sjacert {

namespace {

constexpr int NS = kMaxIntervalStates;
constexpr int NP = kMaxIntervalParameters;

/// The noise symbols: ε_0..ε_{m−1} for λ, then one per pivot for the error of its reciprocal
/// (shared by every quantity divided by that pivot, so that those errors cancel where the
/// quantities do).
constexpr int NSYM = NP + NS;

/// q(λ) = x0 + Σ_j x_j ε_j + [−e, e].
struct ANode {
  Interval x0;
  std::array<Interval, NSYM> x{};
  double e = 0.0;
};

/// Upward-rounded sums and products of non-negative doubles.
double up_add(double a, double b) { return next_up(a + b); }
double up_mul(double a, double b) { return next_up(a * b); }

using Store = LduStore<ANode, NS>;
std::size_t at(int i, int j) { return Store::at(i, j); }

/// The affine policy of solvers/ldu_recurrence.hpp.
struct AffineArithmetic {
  using S = ANode;
  using P = ANode;  // a pivot's reciprocal
  int m = 0;        // the parameters λ
  mutable int symbols = 0;  // m + the pivots' reciprocal symbols in use (pivot() adds one)
  /// Enclosures of the pivots over the box from elsewhere (IntervalLdu), intersected with the
  /// forms' ranges: pivots[k] for k < known.  The recurrence accepts pivot k and then forms its
  /// reciprocal, in order, so accept() keeps the range that pivot() then uses.
  const Interval* pivots = nullptr;
  int known = 0;
  mutable int next = 0;
  mutable Interval accepted_range;
  mutable std::array<ANode, NS> reciprocal{};  // of pivot k, as pivot() formed it

  /// R = Σ_j |x_j| + e, rounded up.
  double radius(const S& a) const {
    double r = a.e;
    for (int j = 0; j < symbols; ++j) r = up_add(r, a.x[static_cast<std::size_t>(j)].mag());
    return r;
  }
  Interval range(const S& a) const {
    const double r = radius(a);
    return a.x0 + Interval(-r, r);
  }
  S constant(double v) const {
    S r;
    r.x0 = Interval(v);
    return r;
  }
  S add(const S& a, const S& b) const {
    S r;
    r.x0 = a.x0 + b.x0;
    for (int j = 0; j < symbols; ++j) r.x[static_cast<std::size_t>(j)] = a.x[static_cast<std::size_t>(j)] + b.x[static_cast<std::size_t>(j)];
    r.e = up_add(a.e, b.e);
    return r;
  }
  S sub(const S& a, const S& b) const {
    S r;
    r.x0 = a.x0 - b.x0;
    for (int j = 0; j < symbols; ++j) r.x[static_cast<std::size_t>(j)] = a.x[static_cast<std::size_t>(j)] - b.x[static_cast<std::size_t>(j)];
    r.e = up_add(a.e, b.e);
    return r;
  }
  S negate(const S& a) const {
    S r;
    r.x0 = -a.x0;
    for (int j = 0; j < symbols; ++j) r.x[static_cast<std::size_t>(j)] = -a.x[static_cast<std::size_t>(j)];
    r.e = a.e;
    return r;
  }
  S mul(const S& a, const S& b) const {
    S r;
    r.x0 = a.x0 * b.x0;
    for (int j = 0; j < symbols; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      r.x[uj] = a.x0 * b.x[uj] + b.x0 * a.x[uj];
    }
    // (a0 + La + Ea)(b0 + Lb + Eb) − a0 b0 − a0 Lb − b0 La = a0 Eb + b0 Ea + (La + Ea)(Lb + Eb).
    r.e = up_add(up_add(up_mul(a.x0.mag(), b.e), up_mul(b.x0.mag(), a.e)), up_mul(radius(a), radius(b)));
    return r;
  }
  /// 1/d by its Chebyshev line over the range [a, b] of d (a > 0: only accepted pivots).
  P pivot(const S& d) const {
    const double a = accepted_range.lo, b = accepted_range.hi;
    const double A = 1.0 / (a * b);  // |α|, any double: the bounds below hold for it
    const double gmin = (Interval(2.0) * sqrt(Interval(A))).lo;
    const double gmax = std::max((Interval(1.0) / Interval(a) + Interval(A) * Interval(a)).hi,
                                 (Interval(1.0) / Interval(b) + Interval(A) * Interval(b)).hi);
    const double zeta = 0.5 * gmin + 0.5 * gmax;
    const double delta = std::max((Interval(gmax) - Interval(zeta)).hi, (Interval(zeta) - Interval(gmin)).hi);
    S r;
    const Interval alpha(-A);
    r.x0 = alpha * d.x0 + Interval(zeta);
    for (int j = 0; j < symbols; ++j) r.x[static_cast<std::size_t>(j)] = alpha * d.x[static_cast<std::size_t>(j)];
    // 1/d − (α·(d0 + L_d) + ζ) = α·E_d + (Chebyshev error): one function of λ, bounded by
    // A·e_d + δ, that every use of this reciprocal shares: a new noise symbol.
    const auto k = static_cast<std::size_t>(symbols++);
    r.x[k] = Interval(up_add(up_mul(A, d.e), delta));
    r.e = 0.0;
    reciprocal[static_cast<std::size_t>(next - 1)] = r;
    return r;
  }
  S divide(const S& x, const P& inv) const { return mul(x, inv); }
  PivotStatus accept(const S& d) const {
    Interval r = range(d);
    if (next < known) r = intersect(r, pivots[next]);
    ++next;
    accepted_range = r;
    return r.lo > 0.0 ? PivotStatus::Positive : r.hi <= 0.0 ? PivotStatus::NotPositive : PivotStatus::Unknown;
  }
};

}  // namespace

struct AffineLdu::Workspace {
  AffineArithmetic ar;
  Store st;
  std::array<ANode, NS * NS> n;  // N = T − I by skew_solve
  std::array<double, NP> r{};  // the half-widths r_j of the last box
};

AffineLdu::AffineLdu(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K)
    : n_(static_cast<int>(B.rows())), m_(static_cast<int>(B.cols())), work_(std::make_unique<Workspace>()) {
  if (K.rows() != m_ || K.cols() != n_)
    throw std::invalid_argument("AffineLdu: K must be " + std::to_string(m_) + "x" + std::to_string(n_));
  if (n_ < 1 || n_ > NS || m_ < 1 || m_ > NP)
    throw std::invalid_argument("AffineLdu: sizes n = " + std::to_string(n_) + ", m = " + std::to_string(m_) +
                                " exceed the capacity (n <= " + std::to_string(NS) + ", m <= " + std::to_string(NP) +
                                ")");
  coef_.resize(static_cast<std::size_t>(n_ * n_ * m_));
  for (int a = 0; a < n_; ++a)
    for (int b = 0; b < n_; ++b)
      for (int j = 0; j < m_; ++j)
        coef_[static_cast<std::size_t>((a * n_ + b) * m_ + j)] = Interval(B(a, j)) * Interval(K(j, b));
  pieces_.reserve(std::size_t{1} << n_);
}

AffineLdu::~AffineLdu() = default;

AffineLdu::AffineLdu(const AffineLdu& other)
    : n_(other.n_), m_(other.m_), coef_(other.coef_), work_(std::make_unique<Workspace>()) {
  pieces_.reserve(std::size_t{1} << n_);
}

void AffineLdu::skew_solve() {
  // T = I + N from the skew part of X (see the header): with S = L·D·Lᵀ,
  //   S N − Nᵀ S = Q = X − Xᵀ,  column k: S_{0:k,0:k} N_{0:k,k} = rhs,
  //   rhs_i = Q_ik + Σ_{p<i} N_pi S_pk,   S_{0:k,0:k}⁻¹ = W_kᵀ D_k⁻¹ W_k (W = L⁻¹).
  // Q is exactly affine and small near the nominal point, and every product below has a small
  // factor, so the remainders stay small.  Either form is a valid enclosure of T; the one of
  // smaller radius is kept, entry by entry.
  AffineArithmetic& ar = work_->ar;
  Store& st = work_->st;
  const int n = n_;
  auto L = [&](int i, int j) -> ANode { return i == j ? ar.constant(1.0) : st.L(i, j); };
  auto W = [&](int i, int j) -> ANode { return i == j ? ar.constant(1.0) : st.W(i, j); };
  std::array<ANode, NS * NS>& N = work_->n;
  std::array<ANode, NS> rhs{}, y{};
  for (int k = 1; k < n; ++k) {
    for (int i = 0; i < k; ++i) {
      ANode r = ar.sub(st.X(i, k), st.X(k, i));
      for (int p = 0; p < i; ++p) {
        // S_pk = Σ_{q ≤ p} L_pq D_q L_kq (p < k).
        ANode spk = ar.constant(0.0);
        for (int q = 0; q <= p; ++q) spk = ar.add(spk, ar.mul(ar.mul(L(p, q), st.D(q)), L(k, q)));
        r = ar.add(r, ar.mul(N[at(p, i)], spk));
      }
      rhs[static_cast<std::size_t>(i)] = r;
    }
    // y = D⁻¹ W rhs, then N_{0:k,k} = Wᵀ y.
    for (int i = 0; i < k; ++i) {
      ANode s = rhs[static_cast<std::size_t>(i)];
      for (int p = 0; p < i; ++p) s = ar.add(s, ar.mul(W(i, p), rhs[static_cast<std::size_t>(p)]));
      y[static_cast<std::size_t>(i)] = ar.mul(s, ar.reciprocal[static_cast<std::size_t>(i)]);
    }
    for (int i = 0; i < k; ++i) {
      ANode s = y[static_cast<std::size_t>(i)];
      for (int p = i + 1; p < k; ++p) s = ar.add(s, ar.mul(W(p, i), y[static_cast<std::size_t>(p)]));
      N[at(i, k)] = s;
    }
  }
  for (int i = 0; i < n; ++i)
    for (int k = i + 1; k < n; ++k)
      if (ar.radius(N[at(i, k)]) < ar.radius(st.T(i, k))) st.T(i, k) = N[at(i, k)];
}

Interval AffineLdu::T(int i, int k) const { return work_->ar.range(work_->st.T(i, k)); }

PivotStatus AffineLdu::enclose(const double* lo, const double* hi, const Interval* pivots, int known) {
  AffineArithmetic& ar = work_->ar;
  Store& st = work_->st;
  ar.m = m_;
  ar.symbols = m_;
  ar.pivots = pivots;
  ar.known = pivots ? std::clamp(known, 0, n_) : 0;
  ar.next = 0;
  // λ_j = c_j + r_j ε_j, ε_j ∈ [−1, 1], covers [lo_j, hi_j].
  std::array<double, NP> c{};
  for (int j = 0; j < m_; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    c[uj] = lo[j] == hi[j] ? lo[j] : std::clamp(0.5 * lo[j] + 0.5 * hi[j], lo[j], hi[j]);
    work_->r[uj] = std::max((Interval(hi[j]) - Interval(c[uj])).hi, (Interval(c[uj]) - Interval(lo[j])).hi);
  }
  for (int a = 0; a < n_; ++a)
    for (int b = 0; b < n_; ++b) {
      ANode& x = st.x[at(a, b)];
      x = ANode{};
      x.x0 = Interval(0.0);
      for (int j = 0; j < m_; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        const Interval& cf = coef_[static_cast<std::size_t>((a * n_ + b) * m_ + j)];
        x.x0 += cf * Interval(c[uj]);
        x.x[uj] = cf * Interval(work_->r[uj]);
      }
    }
  pieces_.clear();
  const LduOutcome outcome = ldu_recurrence(ar, st, n_);
  if (outcome.pivots != PivotStatus::Positive) return outcome.pivots;
  skew_solve();
  for_each_dominance_piece(
      ar, st, n_, [&](const ANode& t) { return ar.range(t); },
      [&](int i, std::uint32_t negative, const ANode& f) {
        AffinePiece& piece = pieces_.emplace_back();
        piece.row = i;
        piece.negative = negative;
        piece.value = ar.range(f);
        piece.remainder = f.e;
        for (int j = 0; j < m_; ++j) {
          const auto uj = static_cast<std::size_t>(j);
          piece.slope[uj] = work_->r[uj] > 0.0 ? f.x[uj].mid() / work_->r[uj] : 0.0;
        }
      });
  return PivotStatus::Positive;
}

}  // namespace sjacert
