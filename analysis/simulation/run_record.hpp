#pragma once
/// What a run of the closed loop keeps: the time series on the recording grid and the summary
/// accumulated at every integration step.  Shared by the continuous loop (simulation.cpp) and
/// the sampled-data loop (sampled_data.cpp), so that both summarise a run the same way.

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdint>

#include <Eigen/Dense>

#include "analysis/simulation/closed_loop.hpp"
#include "analysis/simulation/simulation.hpp"

namespace sjacert::detail {

class Recorder {
 public:
  Recorder(SeriesRecording recording, Eigen::Index capacity, int n, int m, TimeSeries& series)
      : enabled_(recording == SeriesRecording::Record), series_(series) {
    if (enabled_) series_.allocate(capacity, n, m);
  }

  void record(double t, const Eigen::VectorXd& y, int n, const ClosedLoopSignals& s) {
    if (!enabled_ || count_ >= series_.t.size()) return;
    const Eigen::Index k = count_++;
    series_.t(k) = t;
    series_.x.row(k) = y.segment(0, n).transpose();
    series_.xm.row(k) = y.segment(n, n).transpose();
    series_.e.row(k) = s.e.transpose();
    series_.u_d.row(k) = s.u_d.transpose();
    series_.u.row(k) = s.u.transpose();
    series_.v.row(k) = s.v.transpose();
    series_.f.row(k) = s.f.transpose();
    series_.clipped.row(k) = s.clipped.cast<std::uint8_t>().transpose();
  }

  void finish() {
    if (enabled_) series_.truncate(count_);
  }

 private:
  bool enabled_;
  TimeSeries& series_;
  Eigen::Index count_ = 0;
};

/// Per-step bookkeeping of the summary, from the signals at the start of each step.
struct SummaryAccumulator {
  SummaryAccumulator(double tail_start_time, const Scenario& sc)
      : tail_start(tail_start_time), u_limit(sc.u_limit), v_limit(sc.v_limit) {}
  double tail_start;
  const Eigen::VectorXd& u_limit;  ///< empty: not set
  const Eigen::VectorXd& v_limit;
  double sum_sq = 0.0;
  SimulationSummary s;

  void step(double t, double h, const ClosedLoopSignals& sig) {
    const double e = sig.e.norm();
    s.max_error = std::max(s.max_error, e);
    if (t >= tail_start) s.tail_max_error = std::max(s.tail_max_error, e);
    sum_sq += e * e * h;
    s.peak_u = std::max(s.peak_u, sig.u.cwiseAbs().maxCoeff());
    s.peak_v = std::max(s.peak_v, sig.v.maxCoeff());
    if (u_limit.size()) s.u_limit_use = std::max(s.u_limit_use, (sig.u.array().abs() / u_limit.array()).maxCoeff());
    if (v_limit.size()) s.v_limit_use = std::max(s.v_limit_use, (sig.v.array() / v_limit.array()).maxCoeff());
    if (sig.clipped.any()) s.clipped_time += h;
  }

  /// The run's last numbers: ‖e‖ at the end (which enters the tail and the maximum) when it
  /// completed, +∞ otherwise; the RMS over [0, end_time].
  SimulationSummary finish(bool completed, double final_error, double end_time) {
    if (completed) {
      s.final_error = final_error;
      s.tail_max_error = std::max(s.tail_max_error, s.final_error);
      s.max_error = std::max(s.max_error, s.final_error);
    } else {
      s.final_error = std::numeric_limits<double>::infinity();
      s.tail_max_error = std::numeric_limits<double>::infinity();
    }
    s.end_time = end_time;
    s.rms_error = end_time > 0.0 ? std::sqrt(sum_sq / end_time) : 0.0;
    return s;
  }
};

inline bool diverged(const Eigen::VectorXd& y, int n, double bound) {
  if (!y.allFinite()) return true;
  return y.head(2 * n).cwiseAbs().maxCoeff() > bound;
}


}  // namespace sjacert::detail
