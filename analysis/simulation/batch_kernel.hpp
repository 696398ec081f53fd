#pragma once
/// Internal interface between analysis/simulation/batch_simulation.cpp and the batched kernel (RK4, or
/// ETD2RK for the high-gain loop), which is
/// compiled once per instruction set (batch_kernel_avx512.cpp, batch_kernel_avx2.cpp,
/// batch_kernel_generic.cpp, all from batch_kernel_impl.hpp).
///
/// Only plain data crosses this boundary: the variants are built with different -m flags, so
/// they must not share any inline or template function with the rest of the program (the
/// linker would keep one copy, possibly the AVX-512 one, for every caller).  Hence no Eigen
/// and no standard-library templates here or in the kernel.

#include <cstdint>

namespace sjacert::batch_kernel {

/// The constant part of the closed loop, shared by every lane (BatchClosedLoop::view()).
/// Matrices are row-major.
struct Model {
  int n = 0, m = 0;
  const double* A = nullptr;              ///< n×n, (1)
  const double* B = nullptr;              ///< n×m, (1)
  const double* A_m = nullptr;            ///< n×n, (7)
  const double* B_m = nullptr;            ///< n, (7)
  const double* K = nullptr;              ///< m×n allocation, (15)
  const double* ks_plus_one = nullptr;    ///< n, diagonal of k_s + I
  const double* e0 = nullptr;             ///< n, e(0) = x0 − x_m0 (unless Lanes::e0 is set)
  const double* signed_beta = nullptr;    ///< n, ±β with the μ1 sign of (16) applied
  const double* signed_beta_zero = nullptr;  ///< n, (±β)·0, the value of (±β)·sgn(0)
  const double* gust_direction = nullptr; ///< n, g of (4); zeros when the gust is disabled
  const double* ceiling = nullptr;        ///< m, θ̂2 − ε_sat, the guard (6)
  const double* theta1_hat = nullptr;     ///< m
  const double* theta2_hat = nullptr;     ///< m
  const double* y0 = nullptr;             ///< 4n, the initial state [x0; x_m0; 0; 0] (unless Lanes::y0)
  const double* u_limit = nullptr;        ///< m, the limit of |u| per array, or null: not set
  const double* v_limit = nullptr;        ///< m, the limit of v per array, or null: not set
  double gamma = 0.0;
  /// 0: the run-time-size code even for a size of kBatchKernelSizes (the same numbers).
  int fixed_sizes = 1;
};

/// The integrator of every lane: simulate()'s fixed-step methods.
enum Method : int { kRk4 = 0, kEtd2rk = 1 };

/// The fixed grid t_k = k·h, k < steps, and the inputs on it.
struct Grid {
  int method = kRk4;
  std::int64_t steps = 0;
  double h = 0.0;
  double horizon = 0.0;         ///< T (the final sample is at T, as in simulate())
  double tail_start = 0.0;      ///< (1 − tail_fraction)·T
  double divergence_bound = 0.0;
  /// 6 per step: δ and φ (the gust profile) at t_k, t_k + h/2 and t_k + h, in that order.
  const double* inputs = nullptr;
  /// With Lanes::series: the recording grid k·record_interval, and δ, φ at T for the final
  /// sample (simulate() evaluates the loop at t = T itself).
  double record_interval = 0.0;
  double final_delta = 0.0, final_phi = 0.0;
};

/// One case's time series, as simulate() records it (Recorder in run_record.hpp): column-major
/// arrays of `capacity` rows, element (k, i) at [k + i·capacity]; the kernel fills rows
/// 0 … rows − 1 and sets rows.
struct LaneSeries {
  double* t = nullptr;
  double* x = nullptr;   ///< capacity × n
  double* xm = nullptr;  ///< capacity × n
  double* e = nullptr;   ///< capacity × n
  double* f = nullptr;   ///< capacity × n
  double* u_d = nullptr; ///< capacity × m
  double* u = nullptr;   ///< capacity × m
  double* v = nullptr;   ///< capacity × m
  std::uint8_t* clipped = nullptr;  ///< capacity × m, 1 = guard active
  std::int64_t capacity = 0;
  std::int64_t rows = 0;
};

/// Per-lane summary, as analysis/simulation/simulation.cpp defines it.
struct LaneSummary {
  double final_error = 0.0, tail_max_error = 0.0, rms_error = 0.0, max_error = 0.0;
  double peak_u = 0.0, peak_v = 0.0, clipped_time = 0.0, end_time = 0.0;
  double u_limit_use = 0.0, v_limit_use = 0.0;
  std::int64_t steps = 0;
  bool diverged = false;
};

/// ETD2RK's step matrices of one guard pattern: row r = p·4n + i (i < 4n) is row i of L_P (p = 0),
/// e^{hL_P} (1), hφ1(hL_P) (2) or hφ2(hL_P) (3), its entries at value[r·4n + j].  The state has
/// four blocks of n (x, x_m, ∫e, μ1); bit q of blocks[r] is set when row r has a nonzero entry in
/// block q.  A row's product with a vector is Σ_j value·v_j from +0 over the columns of its
/// flagged blocks, in increasing column order (Etd2rkStepper with block width n): the blocks a
/// row does not touch (x_m's rows see only x_m, μ1's rows of L_P are zero) cost nothing.
struct StepMatrices {
  const double* value = nullptr;        ///< 4 · 4n · 4n
  const std::uint8_t* blocks = nullptr;  ///< 16n
};

/// Simulates `count` cases.  Case c has the true parameters θ1*, θ2*; the kernel reads
/// lambda[c·m + j] = θ1*_j/θ̂1_j and theta2[c·m + j] = θ2*_j and writes out[c].  Its initial
/// state is the model's, or, when y0 is set, y0[c·4n + k] (k < 4n) with e(0) = e0[c·n + i]
/// (the basin search: a different x(0) per case).
/// Every lane performs the same operations whatever its position, the group width and the
/// instruction set, so a case's numbers depend only on the case.
struct Lanes {
  int count = 0;
  const double* lambda = nullptr;
  const double* theta2 = nullptr;
  const double* y0 = nullptr;  ///< count·4n, or null: every case starts at Model::y0
  const double* e0 = nullptr;  ///< count·n, with y0: e(0) = x0 − x_m0 of each case
  LaneSummary* out = nullptr;
  LaneSeries* series = nullptr;  ///< count, or null: no time series
  /// ETD2RK (Grid::method = kEtd2rk): the step matrices of case c (0 ≤ c < count) for the guard
  /// pattern `clipped_mask` (bit j set: the guard (6) clips array j at the step's start), as
  /// analysis/simulation/linear_split.hpp defines them.  The pointer stays valid until the kernel
  /// returns.  Called when a lane's pattern changes, never concurrently for one Lanes.
  const StepMatrices* (*patterns)(void* context, int case_index, std::uint64_t clipped_mask) = nullptr;
  void* pattern_context = nullptr;
};

/// The (n, m) compiled with fixed sizes (loops unrolled, the workspace in registers and on the
/// stack); every other size runs the same operations with run-time sizes.
inline constexpr int kBatchKernelSizes[][2] = {{3, 6}, {4, 6}, {3, 4}, {3, 8}, {3, 12}, {3, 16}, {4, 8}, {6, 6}, {6, 12}};

void run_avx512(const Model& model, const Grid& grid, const Lanes& lanes);
void run_avx2(const Model& model, const Grid& grid, const Lanes& lanes);
void run_generic(const Model& model, const Grid& grid, const Lanes& lanes);

}  // namespace sjacert::batch_kernel
