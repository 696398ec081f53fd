#pragma once
/// The simulated counterpart of the certificate's guard limit: along a unit direction d of the
/// initial tracking error, the smallest s for which the guard (6) clips some array during the
/// run from x(0) = x_m(0) + s·d (controller states zero, the full loop), i.e. clipped_time > 0.
/// The certified radius is limited by the guard (it keeps the demanded control below θ̂2 − ε_sat
/// on the whole sublevel set), so this radius beside it says how much of that limit is margin.
///
/// Search: as the basin's (analysis/region/basin.hpp): s = initial_radius, multiplied (divided)
/// by 4 until the outcome changes or s reaches max_radius (no clipping up to there: radius +∞)
/// or initial_radius·1e-6 (clipping at once: radius 0), then geometric bisection to
/// relative_tolerance.  It assumes one crossing along the ray: sampled evidence, not a bound.
/// The runs use the basin's step and integrator (basin_step).
///
/// Before any search, the run from e(0) = 0 (x(0) = x_m(0)): where the guard clips already
/// there (the reference input and the gust alone drive u_d to the ceiling), s = 0 is the
/// smallest s that clips, along every direction, so the radius is 0 by the definition above and
/// no search is run.  That run counts in each direction's simulations.

#include <limits>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "analysis/region/basin.hpp"
#include "model/scenario.hpp"

namespace sjacert {

struct GuardClipDirection {
  double radius = std::numeric_limits<double>::infinity();  ///< smallest s found to clip (+∞: none up to max_radius)
  double below = 0.0;  ///< largest s found not to clip
  int simulations = 0;
  bool at_origin = false;  ///< the run from e(0) = 0 clips (radius 0, no search)
};

/// The search of the file comment along one unit direction.
GuardClipDirection search_guard_clip(const Scenario& scenario, const SjaParameters& theta,
                                     const Eigen::VectorXd& direction, const BasinOptions& options,
                                     const StableStep& step);

/// The search of every task (its scenario, θ*, direction, step and method), in task order: on the
/// batched kernel where the method runs there (options.batched), the searches advancing together
/// (advance_on_batched_kernel), else one by one in parallel; the same results either way.
std::vector<GuardClipDirection> search_guard_clips(std::span<const DirectionTask> tasks, const BasinOptions& options);

struct GuardClipResult {
  std::vector<GuardClipDirection> directions;
  double min_radius = std::numeric_limits<double>::infinity();  ///< min over directions
  int min_direction = -1;
  std::string message;
};

/// Gathers per-direction results.
GuardClipResult summarize_guard_clip(std::vector<GuardClipDirection> directions, const BasinOptions& options);

}  // namespace sjacert
