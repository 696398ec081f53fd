#include "solvers/interval_ldu.hpp"

#include "solvers/ldu_recurrence.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>

namespace sjacert {

namespace {

constexpr int NS = kMaxIntervalStates;
constexpr int NP = kMaxIntervalParameters;
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------
// The centred-form policy of solvers/ldu_recurrence.hpp.

/// Centred-form node: enclosure over the box, enclosure at the centre, gradient enclosure.
struct CNode {
  Interval v;
  Interval c;
  std::array<Interval, NP> g;
};

}  // namespace

struct CentredArithmetic {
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
  /// min and max are only used for ε and Q, whose gradients are not needed.
  S min(const S& a, const S& b) const {
    S r;
    r.v = sjacert::min(a.v, b.v);
    r.c = sjacert::min(a.c, b.c);
    for (int j = 0; j < m; ++j) r.g[static_cast<std::size_t>(j)] = Interval::entire();
    return r;
  }
  S max(const S& a, const S& b) const {
    S r;
    r.v = sjacert::max(a.v, b.v);
    r.c = sjacert::max(a.c, b.c);
    for (int j = 0; j < m; ++j) r.g[static_cast<std::size_t>(j)] = Interval::entire();
    return r;
  }
  /// 0 − a, outward rounded like every other operation.
  S negate(const S& a) const { return sub(constant(0.0), a); }
  /// Divisions by a pivot are divisions by its enclosure.
  const S& pivot(const S& d) const { return d; }
  S divide(const S& a, const S& d) const { return div(a, d); }
  PivotStatus accept(const S& d) const {
    return d.v.lo > 0.0 ? PivotStatus::Positive : d.v.hi <= 0.0 ? PivotStatus::NotPositive : PivotStatus::Unknown;
  }
  CentredScalar wrap(const S& x) const {
    CentredScalar r;
    r.ar_ = this;
    r.v_ = x.v;
    r.c_ = x.c;
    r.g_ = x.g;
    return r;
  }
  static S unwrap(const CentredScalar& x) { return {x.v_, x.c_, x.g_}; }
};

CentredScalar operator+(const CentredScalar& a, const CentredScalar& b) {
  return a.ar_->wrap(a.ar_->add(CentredArithmetic::unwrap(a), CentredArithmetic::unwrap(b)));
}
CentredScalar operator-(const CentredScalar& a, const CentredScalar& b) {
  return a.ar_->wrap(a.ar_->sub(CentredArithmetic::unwrap(a), CentredArithmetic::unwrap(b)));
}
CentredScalar operator*(const CentredScalar& a, const CentredScalar& b) {
  return a.ar_->wrap(a.ar_->mul(CentredArithmetic::unwrap(a), CentredArithmetic::unwrap(b)));
}

namespace {
using CentredArith = CentredArithmetic;

/// Node storage of the recurrence (fixed capacity C, row-major) and what is computed after it.
template <int C>
struct NodesOf : LduStore<CNode, C> {
  using Base = LduStore<CNode, C>;
  std::array<CNode, C * C> s_inv;
  std::array<CNode, C> margins;
  CNode eps, q;

  CNode& margin(int i) { return margins[static_cast<std::size_t>(i)]; }
  CNode& epsilon() { return eps; }
  CNode& Q() { return q; }
  CNode& S_inv(int a, int b) { return s_inv[Base::at(a, b)]; }
};
using Nodes = NodesOf<NS>;

}  // namespace

struct IntervalLdu::Workspace {
  CentredArith ca;
  Nodes nodes;
  std::unique_ptr<NodesOf<kMaxCentredMatrix>> matrix;  // minors_of, made on first use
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
  for (int a = 0; a < n_; ++a)
    for (int b = 0; b < n_; ++b)
      for (int j = 0; j < m_; ++j) {
        const auto idx = static_cast<std::size_t>((a * n_ + b) * m_ + j);
        coef_[idx] = Interval(B(a, j)) * Interval(K(j, b));
      }
  work_ = new Workspace();
  pieces_.reserve(std::size_t{1} << n_);  // Σ_i 2^{n−1−i} < 2^n: enclose() never allocates
}

IntervalLdu::IntervalLdu(const IntervalLdu& other)
    : n_(other.n_), m_(other.m_), coef_(other.coef_), work_(new Workspace()), box_(other.box_), pieces_(other.pieces_),
      want_pieces_(other.want_pieces_) {
  pieces_.reserve(std::size_t{1} << n_);
}

IntervalLdu::~IntervalLdu() { delete work_; }

const LduBoxEnclosure& IntervalLdu::enclose(const double* lo, const double* hi, SInverse s_inverse) {
  CentredArith& ar = work_->ca;
  Nodes& r = work_->nodes;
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
      CNode& x = r.x[Nodes::at(a, b)];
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
  const LduOutcome outcome = ldu_recurrence(ar, r, n_);
  LduBoxEnclosure& out = box_;
  out.n = n_;
  out.m = m_;
  out.pivots = outcome.pivots;
  out.first_bad_pivot = outcome.failed;
  pieces_.clear();
  const int valid = outcome.pivots == PivotStatus::Positive ? n_ : outcome.failed + 1;
  for (int i = 0; i < valid; ++i) {
    out.D[static_cast<std::size_t>(i)] = r.D(i).v;
    out.minors[static_cast<std::size_t>(i)] = r.minors(i).v;
  }
  if (outcome.pivots != PivotStatus::Positive) return out;
  dominance_recurrence(ar, r, n_);
  if (s_inverse == SInverse::Enclose) s_inverse_recurrence(ar, r, n_);
  for (int i = 0; i < n_; ++i)
    for (int kk = i + 1; kk < n_; ++kk) out.T[Nodes::at(i, kk)] = r.T(i, kk).v;
  for (int i = 0; i + 1 < n_; ++i) out.margins[static_cast<std::size_t>(i)] = r.margins[static_cast<std::size_t>(i)].v;
  out.epsilon = r.eps.v;
  if (want_pieces_ && !ar.point) {
    // The pieces f_{i,s} = 1 − Σ_k s_k T_ik, each a centred-form node like the margins.
    for_each_dominance_piece(
        ar, r, n_, [](const CNode& t) { return t.v; },
        [&](int i, std::uint32_t negative, const CNode& f) {
          DominancePiece& piece = pieces_.emplace_back();
          piece.row = i;
          piece.negative = negative;
          piece.value = f.v;
          for (int j = 0; j < m_; ++j) piece.gradient[static_cast<std::size_t>(j)] = f.g[static_cast<std::size_t>(j)];
        });
  }
  std::fill(out.S_inv_smear.begin(), out.S_inv_smear.end(), 0.0);
  if (s_inverse == SInverse::Enclose) {
    for (int a = 0; a < n_; ++a)
      for (int b = 0; b < n_; ++b) out.S_inv[Nodes::at(a, b)] = r.s_inv[Nodes::at(a, b)].v;
    if (!ar.point)
      for (int a = 0; a < n_; ++a)
        for (int b = a; b < n_; ++b)
          for (int j = 0; j < m_; ++j) {
            const Interval& g = r.s_inv[Nodes::at(a, b)].g[static_cast<std::size_t>(j)];
            double& smear = out.S_inv_smear[static_cast<std::size_t>(j)];
            smear = std::max(smear, (hi[j] - lo[j]) * std::max(std::fabs(g.lo), std::fabs(g.hi)));
          }
  }
  return out;
}

CentredScalar IntervalLdu::T_scalar(int i, int k) const {
  if (i == k) return constant(Interval(1.0));
  if (i > k) return constant(Interval(0.0));
  return work_->ca.wrap(work_->nodes.T(i, k));
}

CentredScalar IntervalLdu::S_inv_scalar(int a, int b) const { return work_->ca.wrap(work_->nodes.S_inv(a, b)); }

CentredScalar IntervalLdu::constant(const Interval& x) const {
  CNode r = work_->ca.constant(0.0);
  r.v = r.c = x;
  return work_->ca.wrap(r);
}

PivotStatus IntervalLdu::minors_of(const std::vector<CentredScalar>& Y, int r, std::vector<CentredScalar>& minors) const {
  if (r < 1 || r > kMaxCentredMatrix || Y.size() < static_cast<std::size_t>(r * r))
    throw std::invalid_argument("IntervalLdu::minors_of: r must be in [1, " + std::to_string(kMaxCentredMatrix) +
                                "] and Y hold r*r entries");
  if (!work_->matrix) work_->matrix = std::make_unique<NodesOf<kMaxCentredMatrix>>();
  NodesOf<kMaxCentredMatrix>& st = *work_->matrix;
  for (int a = 0; a < r; ++a)
    for (int b = 0; b < r; ++b) st.x[st.at(a, b)] = CentredArith::unwrap(Y[static_cast<std::size_t>(a * r + b)]);
  const LduOutcome outcome = ldu_recurrence(work_->ca, st, r);
  const int valid = outcome.pivots == PivotStatus::Positive ? r : outcome.failed + 1;
  minors.clear();
  for (int k = 0; k < valid; ++k) minors.push_back(work_->ca.wrap(st.minors(k)));
  return outcome.pivots;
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
  std::vector<Interval> vertex(std::size_t{1} << m);
  // det B_{1:|J|,J} and det K_{J,1:|J|} for every subset J, by |J|: Laplace expansion along the
  // last row of B_{1:k,J} (the last column of K_{J,1:k}) from the (k−1)-subsets, k operations
  // per subset instead of a k!-term Leibniz sum.  Subsets of different sizes never share an
  // index, so one array holds every size.
  std::vector<Interval> det_B(std::size_t{1} << m), det_K(std::size_t{1} << m);
  det_B[0] = det_K[0] = Interval(1.0);
  for (int k = 1; k <= n; ++k) {
    // Coefficients c_J = det B_{1:k,J} · det K_{J,1:k} for every k-subset J (as bit masks).
    std::vector<std::uint32_t> masks;
    std::vector<Interval> coefs;
    for (std::uint32_t mask = 0; mask < (1u << m); ++mask) {
      if (std::popcount(mask) != k) continue;
      Interval b(0.0), c(0.0);
      int position = 0;
      for (int j = 0; j < m; ++j) {
        if (!(mask & (1u << j))) continue;
        const std::uint32_t rest = mask & ~(1u << j);
        const Interval tb = Interval(B(k - 1, j)) * det_B[rest];
        const Interval tk = Interval(K(j, k - 1)) * det_K[rest];
        const bool negative = (k - 1 + position) % 2 != 0;  // the cofactor sign (−1)^{(k−1)+position}
        b = negative ? b - tb : b + tb;
        c = negative ? c - tk : c + tk;
        ++position;
      }
      det_B[mask] = b;
      det_K[mask] = c;
      masks.push_back(mask);
      coefs.push_back(b * c);
    }
    // Vertex v: bit j set ⇒ λ_j = hi_j.  The values at all 2^m vertices by the subset
    // transform, one coordinate at a time: splitting p = p₀ + λ_j p₁ (p₁ the terms with j ∈ J),
    // entry J without j becomes p at λ_j = lo_j and entry J ∪ {j} p at λ_j = hi_j.  After
    // coordinate j, bits below j+1 index vertex choices and the bits above index subsets:
    // m·2^m interval operations instead of 2^m·C(m,k)·k.  The true minimum lies in
    // [min_v lower(v), min_v upper(v)].
    std::fill(vertex.begin(), vertex.end(), Interval(0.0));
    for (std::size_t t = 0; t < masks.size(); ++t) vertex[masks[t]] = coefs[t];
    for (int j = 0; j < m; ++j) {
      const std::uint32_t bit = 1u << j;
      const Interval l(lo(j)), h(hi(j));
      for (std::uint32_t J = 0; J < (1u << m); ++J) {
        if (J & bit) continue;
        const Interval p0 = vertex[J], p1 = vertex[J | bit];
        vertex[J] = p0 + l * p1;
        vertex[J | bit] = p0 + h * p1;
      }
    }
    double best_lower = kInf, best_upper = kInf, best_point = kInf;
    std::uint32_t best_vertex = 0;
    for (std::uint32_t v = 0; v < (1u << m); ++v) {
      const Interval& sum = vertex[v];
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
