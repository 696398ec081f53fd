#include "solvers/interval_ldu.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace sjacert {

namespace {

constexpr int NS = kMaxIntervalStates;
constexpr int NP = kMaxIntervalParameters;
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------
// Arithmetic policies: the LDU/T recurrence is written once against these.

/// Plain doubles.
struct DoubleArith {
  using S = double;
  S constant(double x) const { return x; }
  S add(S a, S b) const { return a + b; }
  S sub(S a, S b) const { return a - b; }
  S mul(S a, S b) const { return a * b; }
  S div(S a, S b) const { return a / b; }
  S abs(S a) const { return std::fabs(a); }
  S min(S a, S b) const { return std::min(a, b); }
  /// +1: proven > 0, −1: proven ≤ 0, 0: unknown.
  int sign(S a) const { return a > 0.0 ? 1 : -1; }
};

/// Centred-form node: enclosure over the box, enclosure at the centre, gradient enclosure.
struct CNode {
  Interval v;
  Interval c;
  std::array<Interval, NP> g;
};

struct CentredArith {
  using S = CNode;
  int m = 0;
  bool point = false;              // the box is a point: gradients are irrelevant
  std::array<Interval, NP> d{};    // Λ_j − c_j

  /// Intersect the box enclosure with the mean-value form c + Σ g_j d_j.
  void tighten(S& r) const {
    if (point) {
      r.v = intersect(r.v, r.c);
      return;
    }
    Interval mv = r.c;
    for (int j = 0; j < m; ++j) mv += r.g[static_cast<std::size_t>(j)] * d[static_cast<std::size_t>(j)];
    r.v = intersect(r.v, mv);
  }
  S constant(double x) const {
    S r;
    r.v = r.c = Interval(x);
    for (int j = 0; j < m; ++j) r.g[static_cast<std::size_t>(j)] = Interval(0.0);
    return r;
  }
  S add(const S& a, const S& b) const {
    S r;
    r.v = a.v + b.v;
    r.c = a.c + b.c;
    if (!point)
      for (int j = 0; j < m; ++j) r.g[static_cast<std::size_t>(j)] = a.g[static_cast<std::size_t>(j)] + b.g[static_cast<std::size_t>(j)];
    tighten(r);
    return r;
  }
  S sub(const S& a, const S& b) const {
    S r;
    r.v = a.v - b.v;
    r.c = a.c - b.c;
    if (!point)
      for (int j = 0; j < m; ++j) r.g[static_cast<std::size_t>(j)] = a.g[static_cast<std::size_t>(j)] - b.g[static_cast<std::size_t>(j)];
    tighten(r);
    return r;
  }
  S mul(const S& a, const S& b) const {
    S r;
    r.v = a.v * b.v;
    r.c = a.c * b.c;
    // (ab)' = a'b + ab', with a, b ranging over their box enclosures.
    if (!point)
      for (int j = 0; j < m; ++j)
        r.g[static_cast<std::size_t>(j)] = a.g[static_cast<std::size_t>(j)] * b.v + a.v * b.g[static_cast<std::size_t>(j)];
    tighten(r);
    return r;
  }
  S div(const S& a, const S& b) const {
    S r;
    r.v = a.v / b.v;
    r.c = a.c / b.c;
    // (a/b)' = (a' − (a/b) b') / b.
    if (!point)
      for (int j = 0; j < m; ++j)
        r.g[static_cast<std::size_t>(j)] = (a.g[static_cast<std::size_t>(j)] - r.v * b.g[static_cast<std::size_t>(j)]) / b.v;
    tighten(r);
    return r;
  }
  S abs(const S& a) const {
    S r;
    r.v = sjacert::abs(a.v);
    r.c = sjacert::abs(a.c);
    // Clarke gradient of |q|: sign(q) q', sign(q) ∈ [−1, 1] where q may vanish.
    const Interval s = a.v.lo > 0.0 ? Interval(1.0) : a.v.hi < 0.0 ? Interval(-1.0) : Interval(-1.0, 1.0);
    if (!point)
      for (int j = 0; j < m; ++j) r.g[static_cast<std::size_t>(j)] = s * a.g[static_cast<std::size_t>(j)];
    tighten(r);
    return r;
  }
  /// min is only used for ε, whose gradient is not needed.
  S min(const S& a, const S& b) const {
    S r;
    r.v = sjacert::min(a.v, b.v);
    r.c = sjacert::min(a.c, b.c);
    for (int j = 0; j < m; ++j) r.g[static_cast<std::size_t>(j)] = Interval::entire();
    return r;
  }
  int sign(const S& a) const { return a.v.lo > 0.0 ? 1 : a.v.hi <= 0.0 ? -1 : 0; }
};

/// The recurrence.  Returns (status, k): status +1 all pivots positive, −1 D_k proven ≤ 0,
/// 0 D_k unknown.
template <class A>
struct Recurrence {
  using S = typename A::S;
  std::array<S, NS * NS> X, Up, L, U, W, T, Sinv;
  std::array<S, NS> D, minors, margins;
  S epsilon;

  static std::size_t at(int i, int j) { return static_cast<std::size_t>(i * NS + j); }

  std::pair<int, int> run(const A& ar, int n, bool with_S_inv) {
    // Doolittle: X = L·(D U), rows of Up = D U, columns of L.
    for (int k = 0; k < n; ++k) {
      for (int j = k; j < n; ++j) {
        S s = X[at(k, j)];
        for (int p = 0; p < k; ++p) s = ar.sub(s, ar.mul(L[at(k, p)], Up[at(p, j)]));
        Up[at(k, j)] = s;
      }
      D[static_cast<std::size_t>(k)] = Up[at(k, k)];
      minors[static_cast<std::size_t>(k)] =
          k == 0 ? D[0] : ar.mul(minors[static_cast<std::size_t>(k - 1)], D[static_cast<std::size_t>(k)]);
      const int sg = ar.sign(D[static_cast<std::size_t>(k)]);
      if (sg != 1) return {sg, k};
      for (int i = k + 1; i < n; ++i) {
        S s = X[at(i, k)];
        for (int p = 0; p < k; ++p) s = ar.sub(s, ar.mul(L[at(i, p)], Up[at(p, k)]));
        L[at(i, k)] = ar.div(s, D[static_cast<std::size_t>(k)]);
      }
      for (int j = k + 1; j < n; ++j) U[at(k, j)] = ar.div(Up[at(k, j)], D[static_cast<std::size_t>(k)]);
    }
    // W = L⁻¹ (unit lower triangular), forward substitution.
    for (int j = 0; j < n; ++j)
      for (int i = j + 1; i < n; ++i) {
        S s = L[at(i, j)];  // p = j term: L(i,j)·W(j,j), W(j,j) = 1
        for (int p = j + 1; p < i; ++p) s = ar.add(s, ar.mul(L[at(i, p)], W[at(p, j)]));
        W[at(i, j)] = ar.sub(ar.constant(0.0), s);
      }
    // T = Wᵀ U (unit upper): T(i,k) = Σ_{p=i..k} W(p,i) U(p,k), W(i,i) = U(k,k) = 1.
    for (int i = 0; i < n; ++i)
      for (int k = i + 1; k < n; ++k) {
        S s = U[at(i, k)];  // p = i
        for (int p = i + 1; p < k; ++p) s = ar.add(s, ar.mul(W[at(p, i)], U[at(p, k)]));
        s = ar.add(s, W[at(k, i)]);  // p = k
        T[at(i, k)] = s;
      }
    // Margins (21): m_i = |T_ii| − Σ_{k>i} |T_ik| with T_ii = 1.
    for (int i = 0; i + 1 < n; ++i) {
      S s = ar.constant(1.0);
      for (int k = i + 1; k < n; ++k) s = ar.sub(s, ar.abs(T[at(i, k)]));
      margins[static_cast<std::size_t>(i)] = s;
      epsilon = i == 0 ? s : ar.min(epsilon, s);
    }
    if (n == 1) epsilon = ar.constant(kInf);
    if (with_S_inv) {
      // S⁻¹ = Wᵀ D⁻¹ W: S⁻¹(a,b) = Σ_{p ≥ max(a,b)} W(p,a) W(p,b) / D_p.
      for (int a = 0; a < n; ++a)
        for (int b = a; b < n; ++b) {
          S s = ar.constant(0.0);
          for (int p = b; p < n; ++p) {
            const S wa = p == a ? ar.constant(1.0) : W[at(p, a)];
            const S wb = p == b ? ar.constant(1.0) : W[at(p, b)];
            s = ar.add(s, ar.div(ar.mul(wa, wb), D[static_cast<std::size_t>(p)]));
          }
          Sinv[at(a, b)] = s;
          Sinv[at(b, a)] = s;
        }
    }
    return {1, -1};
  }
};

}  // namespace

struct IntervalLdu::Workspace {
  CentredArith ca;
  Recurrence<CentredArith> rc;
  DoubleArith da;
  Recurrence<DoubleArith> rd;
};

IntervalLdu::IntervalLdu(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K) {
  n_ = static_cast<int>(B.rows());
  m_ = static_cast<int>(B.cols());
  if (K.rows() != m_ || K.cols() != n_)
    throw std::invalid_argument("IntervalLdu: K must be " + std::to_string(m_) + "x" + std::to_string(n_));
  if (n_ < 1 || n_ > NS || m_ < 1 || m_ > NP)
    throw std::invalid_argument("IntervalLdu: sizes n = " + std::to_string(n_) + ", m = " + std::to_string(m_) +
                                " exceed the capacity (n <= " + std::to_string(NS) + ", m <= " +
                                std::to_string(NP) + ")");
  coef_.resize(static_cast<std::size_t>(n_ * n_ * m_));
  coef_point_.resize(coef_.size());
  for (int a = 0; a < n_; ++a)
    for (int b = 0; b < n_; ++b)
      for (int j = 0; j < m_; ++j) {
        const auto idx = static_cast<std::size_t>((a * n_ + b) * m_ + j);
        coef_[idx] = Interval(B(a, j)) * Interval(K(j, b));
        coef_point_[idx] = B(a, j) * K(j, b);
      }
  work_ = new Workspace();
}

IntervalLdu::IntervalLdu(const IntervalLdu& other)
    : n_(other.n_), m_(other.m_), coef_(other.coef_), coef_point_(other.coef_point_),
      work_(new Workspace()), box_(other.box_), point_(other.point_) {}

IntervalLdu::~IntervalLdu() { delete work_; }

const LduBoxEnclosure& IntervalLdu::enclose(const double* lo, const double* hi, bool with_S_inv) {
  CentredArith& ar = work_->ca;
  Recurrence<CentredArith>& r = work_->rc;
  ar.m = m_;
  ar.point = true;
  std::array<double, NP> c{};
  for (int j = 0; j < m_; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    c[uj] = lo[j] == hi[j] ? lo[j] : std::clamp(0.5 * lo[j] + 0.5 * hi[j], lo[j], hi[j]);
    ar.d[uj] = Interval(lo[j], hi[j]) - Interval(c[uj]);
    if (lo[j] != hi[j]) ar.point = false;
  }
  // X(a,b) = Σ_j coef(a,b,j) λ_j: linear, so value, centre value and gradient are direct.
  for (int a = 0; a < n_; ++a)
    for (int b = 0; b < n_; ++b) {
      CNode& x = r.X[static_cast<std::size_t>(a * NS + b)];
      x.v = Interval(0.0);
      x.c = Interval(0.0);
      for (int j = 0; j < m_; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        const Interval& cf = coef_[static_cast<std::size_t>((a * n_ + b) * m_ + j)];
        x.v += cf * Interval(lo[j], hi[j]);
        x.c += cf * Interval(c[uj]);
        x.g[uj] = cf;
      }
      ar.tighten(x);
    }
  const auto [status, k] = r.run(ar, n_, with_S_inv);
  LduBoxEnclosure& out = box_;
  out.n = n_;
  out.m = m_;
  out.pivots = status == 1 ? PivotStatus::Positive : status == -1 ? PivotStatus::NotPositive : PivotStatus::Unknown;
  out.first_bad_pivot = k;
  const int valid = status == 1 ? n_ : k + 1;
  for (int i = 0; i < valid; ++i) {
    out.D[static_cast<std::size_t>(i)] = r.D[static_cast<std::size_t>(i)].v;
    out.minors[static_cast<std::size_t>(i)] = r.minors[static_cast<std::size_t>(i)].v;
  }
  if (status != 1) return out;
  for (int i = 0; i < n_; ++i)
    for (int kk = i + 1; kk < n_; ++kk)
      out.T[static_cast<std::size_t>(i * NS + kk)] = r.T[static_cast<std::size_t>(i * NS + kk)].v;
  for (int i = 0; i + 1 < n_; ++i) {
    const CNode& mi = r.margins[static_cast<std::size_t>(i)];
    out.margins[static_cast<std::size_t>(i)] = mi.v;
    for (int j = 0; j < m_; ++j)
      out.margin_gradient[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] =
          ar.point ? Interval::entire() : mi.g[static_cast<std::size_t>(j)];
  }
  out.epsilon = r.epsilon.v;
  if (with_S_inv)
    for (int a = 0; a < n_; ++a)
      for (int b = 0; b < n_; ++b) out.S_inv[static_cast<std::size_t>(a * NS + b)] = r.Sinv[static_cast<std::size_t>(a * NS + b)].v;
  return out;
}

const LduPointValues& IntervalLdu::evaluate(const double* lambda, bool with_S_inv) {
  Recurrence<DoubleArith>& r = work_->rd;
  for (int a = 0; a < n_; ++a)
    for (int b = 0; b < n_; ++b) {
      double s = 0.0;
      const double* cf = &coef_point_[static_cast<std::size_t>((a * n_ + b) * m_)];
      for (int j = 0; j < m_; ++j) s += cf[j] * lambda[j];
      r.X[static_cast<std::size_t>(a * NS + b)] = s;
    }
  const auto [status, k] = r.run(work_->da, n_, with_S_inv);
  LduPointValues& out = point_;
  out.n = n_;
  out.first_bad_pivot = status == 1 ? -1 : k;
  const int valid = status == 1 ? n_ : k + 1;
  for (int i = 0; i < valid; ++i) {
    out.D[static_cast<std::size_t>(i)] = r.D[static_cast<std::size_t>(i)];
    out.minors[static_cast<std::size_t>(i)] = r.minors[static_cast<std::size_t>(i)];
  }
  if (status != 1) {
    out.epsilon = -kInf;
    return out;
  }
  out.T = r.T;
  out.margins = r.margins;
  out.epsilon = r.epsilon;
  if (with_S_inv) out.S_inv = r.Sinv;
  return out;
}

// ---------------------------------------------------------------------------------------------

Interval interval_determinant(const std::vector<Interval>& A, int k) {
  if (k < 0 || k > 8 || A.size() < static_cast<std::size_t>(k * k))
    throw std::invalid_argument("interval_determinant: k must be in [0, 8] and A hold k*k entries");
  if (k == 0) return Interval(1.0);
  std::array<int, 8> perm{};
  std::iota(perm.begin(), perm.begin() + k, 0);
  Interval det(0.0);
  do {
    // Sign of the permutation by counting inversions.
    int inv = 0;
    for (int a = 0; a < k; ++a)
      for (int b = a + 1; b < k; ++b)
        if (perm[static_cast<std::size_t>(a)] > perm[static_cast<std::size_t>(b)]) ++inv;
    Interval term(1.0);
    for (int r = 0; r < k; ++r) term *= A[static_cast<std::size_t>(r * k + perm[static_cast<std::size_t>(r)])];
    det = (inv % 2 == 0) ? det + term : det - term;
  } while (std::next_permutation(perm.begin(), perm.begin() + k));
  return det;
}

MinorBoxMinimum leading_minor_box_minimum(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K,
                                          const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  const int n = static_cast<int>(B.rows()), m = static_cast<int>(B.cols());
  if (K.rows() != m || K.cols() != n || lo.size() != m || hi.size() != m)
    throw std::invalid_argument("leading_minor_box_minimum: size mismatch");
  if (m > 20 || n > 8) throw std::invalid_argument("leading_minor_box_minimum: m <= 20 and n <= 8 required");
  MinorBoxMinimum out;
  out.minimum.assign(static_cast<std::size_t>(n), Interval(kInf));
  out.argmin.assign(static_cast<std::size_t>(n), Eigen::VectorXd());
  for (int k = 1; k <= n; ++k) {
    // Coefficients c_J = det B_{1:k,J} · det K_{J,1:k} for every k-subset J (as bit masks).
    std::vector<std::uint32_t> masks;
    std::vector<Interval> coefs;
    std::vector<Interval> Bk(static_cast<std::size_t>(k * k)), Kk(static_cast<std::size_t>(k * k));
    for (std::uint32_t mask = 0; mask < (1u << m); ++mask) {
      if (std::popcount(mask) != k) continue;
      int col = 0;
      for (int j = 0; j < m; ++j)
        if (mask & (1u << j)) {
          for (int r = 0; r < k; ++r) {
            Bk[static_cast<std::size_t>(r * k + col)] = Interval(B(r, j));
            Kk[static_cast<std::size_t>(col * k + r)] = Interval(K(j, r));
          }
          ++col;
        }
      masks.push_back(mask);
      coefs.push_back(interval_determinant(Bk, k) * interval_determinant(Kk, k));
    }
    // Vertex v: bit j set ⇒ λ_j = hi_j.  The true minimum lies in
    // [min_v lower(v), min_v upper(v)].
    double best_lower = kInf, best_upper = kInf, best_point = kInf;
    std::uint32_t best_vertex = 0;
    for (std::uint32_t v = 0; v < (1u << m); ++v) {
      Interval sum(0.0);
      for (std::size_t t = 0; t < masks.size(); ++t) {
        Interval term = coefs[t];
        for (int j = 0; j < m; ++j)
          if (masks[t] & (1u << j)) term *= Interval((v & (1u << j)) ? hi(j) : lo(j));
        sum += term;
      }
      best_lower = std::min(best_lower, sum.lo);
      best_upper = std::min(best_upper, sum.hi);
      if (sum.mid() < best_point) {
        best_point = sum.mid();
        best_vertex = v;
      }
    }
    out.minimum[static_cast<std::size_t>(k - 1)] = Interval(best_lower, best_upper);
    Eigen::VectorXd arg(m);
    for (int j = 0; j < m; ++j) arg(j) = (best_vertex & (1u << j)) ? hi(j) : lo(j);
    out.argmin[static_cast<std::size_t>(k - 1)] = arg;
  }
  return out;
}

}  // namespace sjacert
