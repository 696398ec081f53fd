// The batched fixed-step kernel, RK4 or ETD2RK: one case per SIMD lane, structure of arrays.
//
// Included once by each of batch_kernel_{avx512,avx2,generic}.cpp, which define the entry
// point's name (SJACERT_BATCH_ENTRY) and the lanes per register (SJACERT_BATCH_WIDTH) and are
// compiled for their instruction set with -ffp-contract=off.  Everything but the entry point is
// in an anonymous namespace, so the copies never meet at link time (batch_kernel.hpp says why
// that matters).
//
// Bit-identity.  Every operation below is an IEEE operation applied lane by lane (+, −, ×, ÷,
// √, comparison, selection), the same sequence for every lane, register width and instruction
// set, with no fused multiply-add.  So a case gives the same bits in any batch, at any lane, on
// any thread and in any variant.  The sequence is that of ClosedLoop::derivative(),
// Rk4Stepper::step() (or Etd2rkStepper::step()) and simulate()'s summary, term by term and in the
// same order, so the batched path also reproduces the scalar one (see run_group for the two
// rewritings that keep its value exact).
//
// ETD2RK.  Its step matrices depend on the lane's guard pattern (which arrays clip at the step's
// start, analysis/simulation/linear_split.hpp) and on its θ1*; the caller forms them
// (Lanes::patterns) and each lane keeps a pointer to its current ones.  When every lane of the
// group points at the same matrices (one θ1*, one pattern: the basin search, unclipped), each
// coefficient is one broadcast scalar; otherwise each lane's coefficients are interleaved into
// packs (LaneMatrices), rewritten for a lane when its matrices change.  Either way lane l
// multiplies by the same doubles in the same
// order, so its numbers do not depend on the other lanes.
//
// Measured on this kind of kernel (n = 3, m = 6): it is bound by instruction throughput, not by
// latency.  Interleaving two or four registers per lane group was tried and gains nothing, and
// a group costs about the same per step whatever its width, so the widest register is used and
// a group holds one register of lanes.

#if !defined(SJACERT_BATCH_ENTRY) || !defined(SJACERT_BATCH_WIDTH)
#error "define SJACERT_BATCH_ENTRY and SJACERT_BATCH_WIDTH first"
#endif

#include <algorithm>
#include <optional>
#include <vector>

#include "analysis/simulation/batch_kernel.hpp"

namespace sjacert::batch_kernel {

namespace {

/// W doubles in one register, one per lane (GCC vector extension: +, −, ×, comparisons and
/// c ? a : b act lane by lane).
template <int W>
struct PackOf {
  typedef double type __attribute__((vector_size(W * sizeof(double))));
};
template <int W>
using Pack = typename PackOf<W>::type;
/// Per-lane comparison result: all bits set (true) or zero (false).
template <int W>
using Mask = decltype(Pack<W>{} < Pack<W>{});

template <int W>
[[gnu::always_inline]] inline Pack<W> splat(double v) {
  return v - Pack<W>{};  // v − (+0) = v for every v, −0 included
}
/// std::max's definition, lane by lane: (a < b) ? b : a.
template <int W>
[[gnu::always_inline]] inline Pack<W> max(Pack<W> a, Pack<W> b) {
  return a < b ? b : a;
}
/// |a| by clearing the sign bit, as std::abs.
template <int W>
[[gnu::always_inline]] inline Pack<W> abs(Pack<W> a) {
  return (Pack<W>)((Mask<W>)a & 0x7fffffffffffffffLL);
}
/// √ lane by lane, correctly rounded as std::sqrt (-fno-math-errno lets it be one instruction).
template <int W>
[[gnu::always_inline]] inline Pack<W> sqrt(Pack<W> a) {
  Pack<W> r;
  for (int l = 0; l < W; ++l) r[l] = __builtin_sqrt(a[l]);
  return r;
}
/// Whether some lane is true.
template <int W>
[[gnu::always_inline]] inline bool any(Mask<W> a) {
  long long lanes[W];
  __builtin_memcpy(lanes, &a, sizeof lanes);
  long long bits = 0;
  for (int l = 0; l < W; ++l) bits |= lanes[l];
  return bits != 0;
}

/// Storage of one group: fixed-size arrays for the specialized sizes (N, M > 0)...
template <int N, int M, int W>
struct Workspace {
  Pack<W> y[4 * N], stage[4 * N], k[4 * N], acc[4 * N];  // RK4
  Pack<W> e[N], mu[N], u[M];                             // right-hand side
  Pack<W> lambda[M], theta2[M], e0[N];                   // per-lane parameters, e(0)
  Pack<W> ud[M], max_ud[M];  // u_d of the observed evaluation and its running maximum
  Pack<W> max_abs_u[M];      // max_t |u_j|
  Workspace(int, int) {}
};

/// ...and one heap block, allocated once per group, for any other size.
template <int W>
struct Workspace<0, 0, W> {
  Pack<W>* block;
  Pack<W>*y, *stage, *k, *acc, *e, *mu, *u, *lambda, *theta2, *e0, *ud, *max_ud, *max_abs_u;
  Workspace(int n, int m) : block(new Pack<W>[19 * n + 7 * m]) {
    Pack<W>* p = block;
    auto take = [&p](int count) {
      Pack<W>* q = p;
      p += count;
      return q;
    };
    y = take(4 * n), stage = take(4 * n), k = take(4 * n), acc = take(4 * n);
    e = take(n), mu = take(n), u = take(m);
    lambda = take(m), theta2 = take(m), e0 = take(n), ud = take(m), max_ud = take(m);
    max_abs_u = take(m);
  }
  ~Workspace() { delete[] block; }
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;
};

/// The closed-loop right-hand side (ClosedLoop::derivative) for W lanes at one time point:
/// dy = f(t, y), with δ(t) and the gust profile φ(t) shared by every lane.  With Observe, also
/// leaves the guarded u_d in w.ud and returns, per lane, whether the guard clipped at least one
/// array.
template <bool Observe, int N, int M, int W>
[[gnu::always_inline]] inline Mask<W> rhs(const Model& md, int n, int m, Workspace<N, M, W>& w,
                                          double delta, double phi, const Pack<W>* y, Pack<W>* dy) {
  using P = Pack<W>;
  const P* x = y;
  const P* xm = y + n;
  const P* int_e = y + 2 * n;
  const P* mu1 = y + 3 * n;
  Mask<W> any_clipped{};
  for (int i = 0; i < n; ++i) {
    w.e[i] = x[i] - xm[i];
    // μ0 − μ1 with μ0 = −(k_s + I)[e − e(0) + γ ∫e]  (docs/paper-notes.md §2)
    w.mu[i] = -md.ks_plus_one[i] * (w.e[i] - w.e0[i] + md.gamma * int_e[i]) - mu1[i];
  }
  for (int j = 0; j < m; ++j) {
    // (15).  ClosedLoop starts the sum at 0.0; that changes at most the sign of a zero u_d,
    // which nothing below can see (u_d enters only θ̂2 − u_d and comparisons).
    const double* K = md.K + j * n;
    P ud = K[0] * w.mu[0];
    for (int i = 1; i < n; ++i) ud = ud + K[i] * w.mu[i];
    const Mask<W> clipped = ud >= md.ceiling[j];  // guard (6)
    ud = clipped ? splat<W>(md.ceiling[j]) : ud;
    // (2) with v from the robust inverse (5): u = θ2* − θ1*/v = θ2* − (θ1*/θ̂1)(θ̂2 − u_d)
    // exactly, so no division (λ = θ1*/θ̂1 is computed once per case; ClosedLoop evaluates
    // the same form, sja_deflection_through_inverse).  v itself is reported only as a peak,
    // in its division form (run_group).
    w.u[j] = w.theta2[j] - w.lambda[j] * (md.theta2_hat[j] - ud);
    if constexpr (Observe) {
      w.ud[j] = ud;
      any_clipped = any_clipped | clipped;
    }
  }
  P* dx = dy;
  P* dxm = dy + n;
  P* d_int_e = dy + 2 * n;
  P* dmu1 = dy + 3 * n;
  for (int i = 0; i < n; ++i) {
    const double* A = md.A + i * n;
    const double* B = md.B + i * m;
    const double* Am = md.A_m + i * n;
    const double f = md.gust_direction[i] * phi;  // (4)
    P ax = f + A[0] * x[0];
    P am = md.B_m[i] * delta + Am[0] * xm[0];
    for (int k = 1; k < n; ++k) {
      ax = ax + A[k] * x[k];
      am = am + Am[k] * xm[k];
    }
    for (int j = 0; j < m; ++j) ax = ax + B[j] * w.u[j];
    dx[i] = ax;   // (1)
    dxm[i] = am;  // (7)
    d_int_e[i] = w.e[i];
    // μ1' = ±β sgn(e), (16), as (±β)·((e > 0) − (e < 0)): sgn(0) = sgn(NaN) = 0.
    const P sb = splat<W>(md.signed_beta[i]);
    dmu1[i] = w.e[i] > 0.0 ? sb : (w.e[i] < 0.0 ? -sb : splat<W>(md.signed_beta_zero[i]));
  }
  return any_clipped;
}

/// Row products with the lanes' step matrices (StepMatrices: Σ_j C(r, j)·v_j from +0 over the
/// row's flagged blocks of n columns, in increasing j; Etd2rkStepper's order): one set of matrices
/// shared by every lane (each coefficient a broadcast scalar)...
template <int N, int W>
struct SharedMatrices {
  const StepMatrices* c;
  int n;
  [[gnu::always_inline]] Pack<W> row(int r, const Pack<W>* v) const {
    const int nn = N > 0 ? N : n, S = 4 * nn;
    const double* a = c->value + r * S;
    const unsigned flags = c->blocks[r];
    Pack<W> s = splat<W>(0.0);
#pragma GCC unroll 4
    for (int q = 0; q < 4; ++q) {
      if (!((flags >> q) & 1u)) continue;
#pragma GCC unroll 8
      for (int j = q * nn; j < (q + 1) * nn; ++j) s = s + a[j] * v[j];
    }
    return s;
  }
};
/// ...or each lane its own (when the lanes' matrices differ): lane l's coefficients interleaved
/// into packs, column l of each, rewritten only when the lane's matrices change.  A row sums
/// over the blocks some lane flags; a block that only some lanes flag is summed on a copy and
/// kept by those lanes alone, so each lane adds exactly its own terms, in SharedMatrices' order.
template <int N, int W>
struct LaneMatrices {
  int n = 0;
  std::vector<Pack<W>> value;        // 4S × S packs, lane l's coefficient in lane l
  std::vector<Mask<W>> flagged;      // 4S × 4: lane l's row r touches block q
  std::vector<unsigned> some, every; // 4S: blocks some lane / every lane flags
  const StepMatrices* loaded[W] = {};
  explicit LaneMatrices(int n_) : n(n_) {
    const int S = 4 * n;
    value.assign(static_cast<std::size_t>(4 * S * S), Pack<W>{});
    flagged.assign(static_cast<std::size_t>(4 * S * 4), Mask<W>{});
    some.assign(static_cast<std::size_t>(4 * S), 0u);
    every.assign(static_cast<std::size_t>(4 * S), 0u);
  }
  /// Makes lane l's coefficients those of `c` (nothing to do when they already are).
  void load(int l, const StepMatrices* c) {
    if (loaded[l] == c) return;
    loaded[l] = c;
    const int S = 4 * n, rows = 4 * S;
    for (int r = 0; r < rows; ++r) {
      for (int j = 0; j < S; ++j) value[static_cast<std::size_t>(r * S + j)][l] = c->value[r * S + j];
      for (int q = 0; q < 4; ++q) flagged[static_cast<std::size_t>(r * 4 + q)][l] = ((c->blocks[r] >> q) & 1u) ? -1 : 0;
    }
  }
  /// The union and intersection of the lanes' flags, after the last load().
  void summarize() {
    const int rows = 16 * n;
    for (int r = 0; r < rows; ++r) {
      unsigned any_flag = 0, all_flag = 0xfu;
      for (int l = 0; l < W; ++l) {
        const unsigned f = loaded[l] ? loaded[l]->blocks[r] : 0u;
        any_flag |= f;
        all_flag &= f;
      }
      some[static_cast<std::size_t>(r)] = any_flag;
      every[static_cast<std::size_t>(r)] = all_flag;
    }
  }
  [[gnu::always_inline]] Pack<W> row(int r, const Pack<W>* v) const {
    const int nn = N > 0 ? N : n, S = 4 * nn;
    const Pack<W>* a = value.data() + r * S;
    const unsigned any_flag = some[static_cast<std::size_t>(r)], all_flag = every[static_cast<std::size_t>(r)];
    Pack<W> s = splat<W>(0.0);
#pragma GCC unroll 4
    for (int q = 0; q < 4; ++q) {
      if (!((any_flag >> q) & 1u)) continue;
      Pack<W> t = s;
#pragma GCC unroll 8
      for (int j = q * nn; j < (q + 1) * nn; ++j) t = t + a[j] * v[j];
      s = ((all_flag >> q) & 1u) ? t : (flagged[static_cast<std::size_t>(r * 4 + q)] ? t : s);
    }
    return s;
  }
};

/// ...or a few sets, each shared by some lanes: the product with each set, every lane taking
/// the one of its own set (so lane l's value is the shared product with its matrices); with a
/// `base`, the lanes of no set take the base's product (their own interleaved coefficients).
template <int N, int W>
struct GroupedMatrices {
  const LaneMatrices<N, W>* base = nullptr;
  int count = 0;
  int n = 0;
  const StepMatrices* sets[W];
  Mask<W> member[W];  // member[p][l]: lane l uses sets[p]
  void add(int l, const StepMatrices* c) {
    int p = 0;
    while (p < count && sets[p] != c) ++p;
    if (p == count) {
      sets[count] = c;
      member[count++] = Mask<W>{};
    }
    member[p][l] = -1;
  }
  [[gnu::always_inline]] Pack<W> row(int r, const Pack<W>* v) const {
    int p = base ? 0 : 1;
    Pack<W> out = base ? base->row(r, v) : SharedMatrices<N, W>{sets[0], n}.row(r, v);
    for (; p < count; ++p) {
      const Pack<W> q = SharedMatrices<N, W>{sets[p], n}.row(r, v);
      out = member[p] ? q : out;
    }
    return out;
  }
};

/// One ETD2RK step of every lane (Etd2rkStepper::step, the same operations in the same order):
/// on entry w.k = f(t, y); `c` multiplies by rows of L_P, e^{hL_P}, hφ1, hφ2 (StepMatrices); δ, φ
/// are the inputs at t + h.
template <int N, int M, int W, class C>
[[gnu::always_inline]] inline void etd2rk_step(const Model& md, int n, int m, Workspace<N, M, W>& w, const C& c,
                                               double delta, double phi) {
  const int S = 4 * n;
  // N1 = f1 − L y (in acc);  a = e^{hL} y + hφ1 N1 (in stage).
  for (int i = 0; i < S; ++i) w.acc[i] = w.k[i] - c.row(i, w.y);
  for (int i = 0; i < S; ++i) w.stage[i] = c.row(S + i, w.y) + c.row(2 * S + i, w.acc);
  rhs<false>(md, n, m, w, delta, phi, w.stage, w.k);
  // N2 − N1 = (f2 − L a) − N1 (in k);  y = a + hφ2 (N2 − N1).
  for (int i = 0; i < S; ++i) w.k[i] = (w.k[i] - c.row(i, w.stage)) - w.acc[i];
  for (int i = 0; i < S; ++i) w.y[i] = w.stage[i] + c.row(3 * S + i, w.k);
}

/// Steps a lane's matrices must hold before it gets its own copy of them (LaneMatrices).
inline constexpr int kSteadySteps = 4;

/// Runs `count` ≤ W cases starting at case `first` as one group of W lanes.  Lanes beyond
/// `count` repeat the last case; their results are discarded.
template <int N, int M, int W>
void run_group(const Model& md, const Grid& g, const Lanes& lanes, int first, int count) {
  using P = Pack<W>;
  const int n = N > 0 ? N : md.n;
  const int m = M > 0 ? M : md.m;
  const int S = 4 * n;
  Workspace<N, M, W> w(n, m);
  for (int j = 0; j < m; ++j)
    for (int l = 0; l < W; ++l) {
      const int c = first + (l < count ? l : count - 1);
      w.lambda[j][l] = lanes.lambda[c * m + j];
      w.theta2[j][l] = lanes.theta2[c * m + j];
    }
  // The initial state: the model's for every lane, or each case's own (Lanes::y0).
  auto initial = [&](int l, int c) {
    const int cs = first + (l < count ? l : count - 1);
    return lanes.y0 ? lanes.y0[cs * S + c] : md.y0[c];
  };
  for (int c = 0; c < S; ++c)
    for (int l = 0; l < W; ++l) w.y[c][l] = initial(l, c);
  for (int i = 0; i < n; ++i)
    for (int l = 0; l < W; ++l) {
      const int cs = first + (l < count ? l : count - 1);
      w.e0[i][l] = lanes.e0 ? lanes.e0[cs * n + i] : md.e0[i];
    }

  // The summary: simulate()'s definitions from the signals at the start of each step (the k1
  // evaluation), with its operations, so the same bits (for n ≤ 3, where Eigen's squared norm
  // adds in the order used here).  One rewriting keeps divisions out of the loop: after the
  // guard θ̂2 − u_d ≥ ε_sat > 0, v = θ̂1/(θ̂2 − u_d) is increasing in u_d, and so is its rounded
  // value (rounding is monotone), hence max_t v = θ̂1/(θ̂2 − max_t u_d), division form, exactly.
  // A lane that diverges has its summary copied out at that step (later steps cannot change
  // it) and its state reset to its initial state, so that no lane computes with non-finite
  // values.
  P max_error = splat<W>(0.0), tail_error = max_error, sum_sq = max_error, clipped_time = max_error;
  for (int j = 0; j < m; ++j) {
    w.max_ud[j] = splat<W>(-__DBL_MAX__);
    w.max_abs_u[j] = splat<W>(0.0);
  }
  bool running[W];
  for (int l = 0; l < W; ++l) running[l] = l < count;
  int live = count;

  const double h = g.h, half_h = 0.5 * h, sixth_h = h / 6.0;
  // ETD2RK: each lane's guard pattern and step matrices (null: not looked up yet).
  std::uint64_t pattern[W] = {};
  const StepMatrices* matrices[W] = {};
  std::optional<LaneMatrices<N, W>> per_lane;  // allocated when the lanes' matrices first differ
  int steady[W] = {};  // steps lane l has kept its current matrices (up to kSteadySteps)
  LaneSummary* out = lanes.out + first;
  // The peaks and the shares of the limits used, from the per-array maxima (max is exact, so
  // the order of the maxima does not matter; dividing by a positive limit is monotone, so
  // max_t(|u_j|)/limit_j is max_t(|u_j|/limit_j), simulate()'s form, exactly).
  auto write_peaks = [&](int l, LaneSummary& r) {
    double u_max = 0.0, v_max = 0.0, u_use = 0.0, v_use = 0.0;
    for (int j = 0; j < m; ++j) {
      const double u = w.max_abs_u[j][l];
      const double v = md.theta1_hat[j] / (md.theta2_hat[j] - w.max_ud[j][l]);  // (5)
      u_max = u_max < u ? u : u_max;
      v_max = v_max < v ? v : v_max;
      if (md.u_limit) u_use = u_use < u / md.u_limit[j] ? u / md.u_limit[j] : u_use;
      if (md.v_limit) v_use = v_use < v / md.v_limit[j] ? v / md.v_limit[j] : v_use;
    }
    r.peak_u = u_max;
    r.peak_v = v_max;
    r.u_limit_use = u_use;
    r.v_limit_use = v_use;
  };
  // The time series (simulate()'s observe and Recorder::record): on the grid k·record_interval
  // (with its tolerance of a millionth of the interval), from the signals of the k1 evaluation.
  // u_d is recorded as 0.0 + u_d: simulate() starts the sum of (15) at 0.0, so its zero is +0,
  // which 0.0 + u_d gives for a −0 and leaves every other value as it is.  The clip flag is
  // u_d ≥ θ̂2 − ε_sat after the guard, which holds exactly when the guard clipped.
  LaneSeries* series = lanes.series ? lanes.series + first : nullptr;
  double next_record = 0.0;
  std::int64_t record_index = 0;
  auto record = [&](double t, double phi) {
    for (int l = 0; l < count; ++l) {
      LaneSeries& r = series[l];
      if (!running[l] || r.rows >= r.capacity) continue;
      const std::int64_t k = r.rows++, c = r.capacity;
      r.t[k] = t;
      for (int i = 0; i < n; ++i) {
        r.x[k + i * c] = w.y[i][l];
        r.xm[k + i * c] = w.y[n + i][l];
        r.e[k + i * c] = w.e[i][l];
        r.f[k + i * c] = md.gust_direction[i] * phi;  // (4)
      }
      for (int j = 0; j < m; ++j) {
        const double ud = 0.0 + w.ud[j][l];
        r.u_d[k + j * c] = ud;
        r.u[k + j * c] = w.u[j][l];
        r.v[k + j * c] = md.theta1_hat[j] / (md.theta2_hat[j] - ud);  // (5)
        r.clipped[k + j * c] = ud >= md.ceiling[j] ? 1 : 0;
      }
    }
  };
  for (std::int64_t k = 0; k < g.steps && live > 0; ++k) {
    const double t = static_cast<double>(k) * h;
    const double* in = g.inputs + 6 * k;
    const Mask<W> clipped = rhs<true>(md, n, m, w, in[0], in[1], w.y, w.k);
    if (series && t + 1e-6 * g.record_interval >= next_record) {
      record(t, in[1]);
      ++record_index;
      next_record = static_cast<double>(record_index) * g.record_interval;
    }
    // Summary from the signals at t_k.
    P s = w.e[0] * w.e[0];
    for (int i = 1; i < n; ++i) s = s + w.e[i] * w.e[i];
    const P e = sqrt<W>(s);  // ‖e‖
    max_error = max<W>(max_error, e);
    if (t >= g.tail_start) tail_error = max<W>(tail_error, e);
    sum_sq = sum_sq + e * e * h;
    for (int j = 0; j < m; ++j) {
      w.max_abs_u[j] = max<W>(w.max_abs_u[j], abs<W>(w.u[j]));
      w.max_ud[j] = max<W>(w.max_ud[j], w.ud[j]);
    }
    clipped_time = clipped ? clipped_time + h : clipped_time;

    if (g.method == kEtd2rk) {
      // Each lane's guard pattern at t_k, from the guarded u_d of the k1 evaluation (it clipped
      // exactly when u_d ≥ θ̂2 − ε_sat), selects its step matrices.
      Mask<W> bits{};
      for (int j = 0; j < m; ++j) bits = bits | ((w.ud[j] >= md.ceiling[j]) & (long long)(1ULL << j));
      GroupedMatrices<N, W> all;
      all.n = n;
      for (int l = 0; l < W; ++l) {
        const auto mask = static_cast<std::uint64_t>(bits[l]);
        if (!matrices[l] || mask != pattern[l]) {
          pattern[l] = mask;
          const StepMatrices* c = lanes.patterns(lanes.pattern_context, first + (l < count ? l : count - 1), mask);
          steady[l] = c == matrices[l] ? std::min(steady[l] + 1, kSteadySteps) : 0;
          matrices[l] = c;
        } else {
          steady[l] = std::min(steady[l] + 1, kSteadySteps);
        }
        all.add(l, matrices[l]);
      }
      if (all.count == 1) {
        etd2rk_step(md, n, m, w, SharedMatrices<N, W>{all.sets[0], n}, in[4], in[5]);
      } else {
        // A lane whose matrices have held for a few steps gets its own interleaved copy (the
        // copy costs about one product with a set); the lanes without an up-to-date copy (the
        // guard switching often) are served by products with their sets.  The cheaper of the
        // two ways is taken; each gives every lane its own matrices' product.
        bool changed = false;
        for (int l = 0; l < W; ++l) {
          if (steady[l] < kSteadySteps || (per_lane && per_lane->loaded[l] == matrices[l])) continue;
          if (!per_lane) per_lane.emplace(n);
          per_lane->load(l, matrices[l]);
          changed = true;
        }
        if (changed) per_lane->summarize();
        GroupedMatrices<N, W> stale;
        stale.n = n;
        if (per_lane) {
          stale.base = &*per_lane;
          for (int l = 0; l < W; ++l)
            if (per_lane->loaded[l] != matrices[l]) stale.add(l, matrices[l]);
        }
        if (per_lane && stale.count + 1 < all.count) etd2rk_step(md, n, m, w, stale, in[4], in[5]);
        else etd2rk_step(md, n, m, w, all, in[4], in[5]);
      }
    } else {
      // RK4 (Rk4Stepper::step): y += (h/6)(((k1 + 2 k2) + 2 k3) + k4).
      for (int c = 0; c < S; ++c) {
        w.stage[c] = w.y[c] + half_h * w.k[c];
        w.acc[c] = w.k[c];
      }
      rhs<false>(md, n, m, w, in[2], in[3], w.stage, w.k);
      for (int c = 0; c < S; ++c) {
        w.stage[c] = w.y[c] + half_h * w.k[c];
        w.acc[c] = w.acc[c] + 2.0 * w.k[c];
      }
      rhs<false>(md, n, m, w, in[2], in[3], w.stage, w.k);
      for (int c = 0; c < S; ++c) {
        w.stage[c] = w.y[c] + h * w.k[c];
        w.acc[c] = w.acc[c] + 2.0 * w.k[c];
      }
      rhs<false>(md, n, m, w, in[4], in[5], w.stage, w.k);
      for (int c = 0; c < S; ++c) w.y[c] = w.y[c] + sixth_h * (w.acc[c] + w.k[c]);
    }

    // Divergence, simulate()'s test: some component non-finite, or max |x_i|, |x_m,i| beyond
    // the bound.  Σ y_c·0 is ±0 when every y_c is finite and NaN otherwise, in any order of
    // summation, so both parts are trees of independent operations (a chain of 4n dependent
    // comparisons costs more than the test itself).
    P zero_sum[2] = {w.y[0] * 0.0, w.y[1] * 0.0};
    P head_max[2] = {abs<W>(w.y[0]), abs<W>(w.y[1])};
    for (int c = 2; c < S; ++c) zero_sum[c % 2] = zero_sum[c % 2] + w.y[c] * 0.0;
    for (int c = 2; c < 2 * n; ++c) head_max[c % 2] = max<W>(head_max[c % 2], abs<W>(w.y[c]));
    const Mask<W> bad = ((zero_sum[0] + zero_sum[1]) != 0.0) | (max<W>(head_max[0], head_max[1]) > g.divergence_bound);
    if (!any<W>(bad)) continue;
    for (int l = 0; l < W; ++l) {
      if (!bad[l]) continue;
      if (running[l]) {
        LaneSummary& r = out[l];
        r.diverged = true;
        r.end_time = t + h;
        r.steps = k + 1;
        r.final_error = __builtin_inf();
        r.tail_max_error = __builtin_inf();
        r.max_error = max_error[l];
        r.rms_error = __builtin_sqrt(sum_sq[l] / r.end_time);
        write_peaks(l, r);
        r.clipped_time = clipped_time[l];
        running[l] = false;
        --live;
      }
      for (int c = 0; c < S; ++c) w.y[c][l] = initial(l, c);
    }
  }

  // The final sample of the series at T, for the lanes that completed (simulate() evaluates the
  // loop at t = T and records it whatever the grid).
  if (series && live > 0) {
    rhs<true>(md, n, m, w, g.final_delta, g.final_phi, w.y, w.k);
    record(g.horizon, g.final_phi);
  }
  // The final sample at T for the lanes that completed: e(T) enters the final, tail and
  // maximum errors (simulate() evaluates the right-hand side at t = T; only e is used).
  for (int l = 0; l < count; ++l) {
    if (!running[l]) continue;
    double s = 0.0;
    for (int i = 0; i < n; ++i) {
      const double e = w.y[i][l] - w.y[n + i][l];
      s = i == 0 ? e * e : s + e * e;
    }
    const double e = __builtin_sqrt(s);
    LaneSummary& r = out[l];
    r.diverged = false;
    r.end_time = g.horizon;
    r.steps = g.steps;
    r.final_error = e;
    r.tail_max_error = tail_error[l] < e ? e : tail_error[l];
    r.max_error = max_error[l] < e ? e : max_error[l];
    r.rms_error = __builtin_sqrt(sum_sq[l] / g.horizon);
    write_peaks(l, r);
    r.clipped_time = clipped_time[l];
  }
}

/// Every case, in groups of W lanes; the last group may be partly filled.
template <int N, int M, int W>
void run_sized(const Model& md, const Grid& g, const Lanes& lanes) {
  for (int first = 0; first < lanes.count; first += W) {
    const int remaining = lanes.count - first;
    run_group<N, M, W>(md, g, lanes, first, remaining < W ? remaining : W);
  }
}

/// The fixed-size instantiation of kBatchKernelSizes (batch_kernel.hpp) for the model's size,
/// or the run-time-size one.
template <unsigned I, int W>
void dispatch(const Model& md, const Grid& g, const Lanes& lanes) {
  constexpr unsigned count = sizeof(kBatchKernelSizes) / sizeof(kBatchKernelSizes[0]);
  if constexpr (I == count) {
    run_sized<0, 0, W>(md, g, lanes);
  } else if (!md.fixed_sizes) {
    run_sized<0, 0, W>(md, g, lanes);
  } else {
    constexpr int N = kBatchKernelSizes[I][0], M = kBatchKernelSizes[I][1];
    if (md.n == N && md.m == M) run_sized<N, M, W>(md, g, lanes);
    else dispatch<I + 1, W>(md, g, lanes);
  }
}

}  // namespace

void SJACERT_BATCH_ENTRY(const Model& model, const Grid& grid, const Lanes& lanes) {
  // Sizes specialized at compile time (the loops unroll and the workspace lives in registers
  // and on the stack); any other size runs the same code with run-time sizes.
  dispatch<0, SJACERT_BATCH_WIDTH>(model, grid, lanes);
}

}  // namespace sjacert::batch_kernel
