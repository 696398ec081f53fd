#pragma once
/// The unpivoted LDU recurrence of Lemma 1 / (20), written once for every arithmetic:
///     X = L·D·U (Doolittle, no pivoting),  W = L⁻¹,  T = Wᵀ·U = L⁻ᵀU,
/// with the leading principal minors Δ_k = d_1···d_k.  Two arithmetic policies use it:
///   * plain doubles with the pivot threshold τ of solvers/st_decomposition.hpp (the point
///     factorization StWorkspace: S·T, the corners, the sampler, the design vertex test);
///   * centred-form intervals (solvers/interval_ldu.hpp: enclosures over a box of λ).
/// So the point values and the interval enclosures come from the same formulas in the same order.
/// The quantities the certificate derives from the factorization are written once here too:
/// S⁻¹ = L⁻ᵀD⁻¹L⁻¹ (s_inverse_recurrence) and the dominance margins m_i, ε and Q of (21)
/// (dominance_recurrence).
///
/// Policy (an arithmetic `A` with scalar type `A::S`):
///     S add(S, S), sub(S, S), mul(S, S), negate(S)
///     P pivot(S d)          the pivot d_k in the form divide() uses
///     S divide(S, P)        x / d_k
///     PivotStatus accept(S d)  Positive: the recurrence may divide by d; NotPositive: d ≤ 0
///                           (for doubles: d ≤ τ, or NaN); Unknown: undecided (intervals only)
/// Storage (a `Store` with element accessors returning references, indices 0..n−1):
///     X(i, j) (read), Up(i, j) (= D·U, rows), L(i, j), U(i, j), W(i, j), T(i, j), D(k), minors(k)
/// Only the strictly lower parts of L and W, the strictly upper parts of U and T are written;
/// the unit diagonals and the zeros are the storage's.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <utility>

namespace sjacert {

enum class PivotStatus {
  Positive,     ///< every pivot D_k accepted: all leading minors positive
  NotPositive,  ///< D_0..D_{k−1} accepted and D_k ≤ 0 (≤ τ for doubles), k = the failed pivot
  Unknown       ///< D_k undecided (an interval enclosure containing 0)
};
inline constexpr std::array<std::pair<PivotStatus, std::string_view>, 3> kPivotStatusNames{
    {{PivotStatus::Positive, "positive"}, {PivotStatus::NotPositive, "not_positive"}, {PivotStatus::Unknown, "unknown"}}};
constexpr const auto& enum_names(PivotStatus) { return kPivotStatusNames; }

struct LduOutcome {
  PivotStatus pivots = PivotStatus::Positive;
  int failed = -1;  ///< the first pivot not accepted (−1 when all are)
};

/// The storage the recurrence needs, for any node type and a fixed capacity C (row-major, no
/// allocation): the arithmetics' workspaces are this, or this plus what they compute after it.
template <class Node, int C>
struct LduStore {
  std::array<Node, C * C> x, up, l, u, w, t;
  std::array<Node, C> d, m;

  static std::size_t at(int i, int j) { return static_cast<std::size_t>(i * C + j); }
  const Node& X(int i, int j) const { return x[at(i, j)]; }
  Node& Up(int i, int j) { return up[at(i, j)]; }
  Node& L(int i, int j) { return l[at(i, j)]; }
  Node& U(int i, int j) { return u[at(i, j)]; }
  Node& W(int i, int j) { return w[at(i, j)]; }
  Node& T(int i, int j) { return t[at(i, j)]; }
  Node& D(int k) { return d[static_cast<std::size_t>(k)]; }
  Node& minors(int k) { return m[static_cast<std::size_t>(k)]; }
};

/// Runs the recurrence on X (n×n) in `st`; stops at the first pivot not accepted (then only
/// the pivots, minors and factors before it are valid, W and T are not computed).
template <class A, class Store>
LduOutcome ldu_recurrence(const A& ar, Store& st, int n) {
  using S = typename A::S;
  // Doolittle: X = L·(D U); rows of Up = D U, columns of L.
  for (int k = 0; k < n; ++k) {
    for (int j = k; j < n; ++j) {
      S s = st.X(k, j);
      for (int p = 0; p < k; ++p) s = ar.sub(s, ar.mul(st.L(k, p), st.Up(p, j)));
      st.Up(k, j) = s;
    }
    st.D(k) = st.Up(k, k);
    st.minors(k) = k == 0 ? st.D(0) : ar.mul(st.minors(k - 1), st.D(k));
    const PivotStatus accepted = ar.accept(st.D(k));
    if (accepted != PivotStatus::Positive) return {accepted, k};
    const auto d = ar.pivot(st.D(k));
    for (int i = k + 1; i < n; ++i) {
      S s = st.X(i, k);
      for (int p = 0; p < k; ++p) s = ar.sub(s, ar.mul(st.L(i, p), st.Up(p, k)));
      st.L(i, k) = ar.divide(s, d);
    }
    for (int j = k + 1; j < n; ++j) st.U(k, j) = ar.divide(st.Up(k, j), d);
  }
  // W = L⁻¹ (unit lower triangular), forward substitution.
  for (int j = 0; j < n; ++j)
    for (int i = j + 1; i < n; ++i) {
      S s = st.L(i, j);  // p = j term: L(i,j)·W(j,j), W(j,j) = 1
      for (int p = j + 1; p < i; ++p) s = ar.add(s, ar.mul(st.L(i, p), st.W(p, j)));
      st.W(i, j) = ar.negate(s);
    }
  // T = Wᵀ U (unit upper): T(i,k) = Σ_{p=i..k} W(p,i) U(p,k), W(i,i) = U(k,k) = 1.
  for (int i = 0; i < n; ++i)
    for (int k = i + 1; k < n; ++k) {
      S s = st.U(i, k);  // p = i
      for (int p = i + 1; p < k; ++p) s = ar.add(s, ar.mul(st.W(p, i), st.U(p, k)));
      st.T(i, k) = ar.add(s, st.W(k, i));  // p = k
    }
  return {PivotStatus::Positive, -1};
}

/// S⁻¹ = Wᵀ D⁻¹ W (W = L⁻¹ unit lower triangular), after a successful ldu_recurrence:
///     S⁻¹(a, b) = Σ_{p ≥ max(a, b)} (W(p, a) / d_p) · W(p, b),   W(p, p) = 1,
/// summed in increasing p; the upper triangle is computed and mirrored (exactly symmetric).
/// Store: additionally S_inv(a, b); the policy: constant(double) besides the operations above.
template <class A, class Store>
void s_inverse_recurrence(const A& ar, Store& st, int n) {
  using S = typename A::S;
  const S one = ar.constant(1.0);
  for (int a = 0; a < n; ++a)
    for (int b = a; b < n; ++b) {
      S s = ar.constant(0.0);
      for (int p = b; p < n; ++p) {
        const S& wa = p == a ? one : st.W(p, a);
        const S& wb = p == b ? one : st.W(p, b);
        s = ar.add(s, ar.mul(ar.divide(wa, ar.pivot(st.D(p))), wb));
      }
      st.S_inv(a, b) = s;
      st.S_inv(b, a) = s;
    }
}

/// The diagonal-dominance margins of T of eq. (21), ε and Q, the one definition every
/// arithmetic uses (the point certificate, the corners, the optimizer, the sampler and the
/// interval enclosures).  T is unit upper triangular (|T_ii| = 1):
///     m_i = |T_ii| − Σ_{k>i} |T_ik| = 1 − Σ_{k>i} |T_ik|,   i = 0..n−2   (the sum left to right);
///     ε = min(1, m_0, …, m_{n−2}),   Q = max(m_0, …, m_{n−2}), and Q = 1 when n = 1.
/// The 1 in ε is the margin of the last row, |T_nn| = 1 with nothing to its right: (A.8)–(A.12)
/// bound Σ_{j ≥ i} T_ij β sgn(e_j) from below by ε β for every row i = 1..n, the last included.
/// Hence ε ≤ 1 always, ε = 1 for n = 1, and for n ≥ 2 ε = min_i m_i (each m_i ≤ 1).
/// Policy: additionally constant(double), abs(S), min(S, S), max(S, S).  Store: T(i, k) (read,
/// i < k), margin(i), epsilon(), Q().
template <class A, class Store>
void dominance_recurrence(const A& ar, Store& st, int n) {
  using S = typename A::S;
  S epsilon = ar.constant(1.0);
  S q = ar.constant(1.0);
  for (int i = 0; i + 1 < n; ++i) {
    S off = ar.abs(st.T(i, i + 1));
    for (int k = i + 2; k < n; ++k) off = ar.add(off, ar.abs(st.T(i, k)));
    const S m = ar.sub(ar.constant(1.0), off);
    st.margin(i) = m;
    epsilon = ar.min(epsilon, m);
    q = i == 0 ? m : ar.max(q, m);
  }
  st.epsilon() = epsilon;
  st.Q() = q;
}

/// The smooth pieces of ε (solvers/interval_ldu.hpp, DominancePiece), written once for the
/// enclosing arithmetics: for each row i and each sign pattern s of T(i, i+1..n−1) (bit t of
/// `negative` set: s = −1 for T(i, i+1+t)), f_{i,s} = 1 − Σ_k s_k T_ik, summed left to right.  A
/// pattern is left out when `range(T(i, k))` (an enclosure over the box) has the other sign than
/// s_k: that piece is then never the smaller one.  `emit(i, negative, f)` receives each piece.
/// Policy: constant(double), add, sub.  Store: T(i, k) (read, i < k).
template <class A, class Store, class Range, class Emit>
void for_each_dominance_piece(const A& ar, Store& st, int n, Range&& range, Emit&& emit) {
  using S = typename A::S;
  for (int i = 0; i + 1 < n; ++i) {
    const int terms = n - 1 - i;
    for (std::uint32_t negative = 0; negative < (1u << terms); ++negative) {
      bool needed = true;
      for (int t = 0; t < terms && needed; ++t) {
        const auto tik = range(st.T(i, i + 1 + t));
        const bool minus = (negative >> t) & 1u;
        needed = minus ? !(tik.lo > 0.0) : !(tik.hi < 0.0);
      }
      if (!needed) continue;
      S f = ar.constant(1.0);
      for (int t = 0; t < terms; ++t)
        f = ((negative >> t) & 1u) ? ar.add(f, st.T(i, i + 1 + t)) : ar.sub(f, st.T(i, i + 1 + t));
      emit(i, negative, f);
    }
  }
}

}  // namespace sjacert
