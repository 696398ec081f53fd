#include "analysis/region/guard_clip.hpp"

#include <cmath>

#include <fmt/format.h>

namespace sjacert {

namespace {

/// The bracket search's factors, those of the basin search (basin.cpp).
constexpr double kOriginFactor = 1e-6;
constexpr double kSearchFactor = 4.0;

}  // namespace

GuardClipDirection search_guard_clip(const Scenario& scenario, const SjaParameters& theta, const Eigen::VectorXd& d,
                                     const BasinOptions& o, const StableStep& step) {
  GuardClipDirection out;
  auto clips = [&](double s) {
    ++out.simulations;
    const BasinRun run = simulate_initial_error(scenario, theta, s * d, o, step.step, step.method);
    return run.simulation.summary.clipped_time > 0.0;
  };
  double lo = 0.0, hi = std::numeric_limits<double>::infinity();
  double s = o.initial_radius;
  if (clips(s)) {
    hi = s;
    while (true) {
      s /= kSearchFactor;
      if (s < o.initial_radius * kOriginFactor) {
        out.radius = 0.0;
        out.below = 0.0;
        return out;
      }
      if (!clips(s)) {
        lo = s;
        break;
      }
      hi = s;
    }
  } else {
    lo = s;
    while (true) {
      if (s >= o.max_radius) {
        out.below = lo;
        return out;  // radius +∞: no clipping up to the search limit
      }
      s = std::min(kSearchFactor * s, o.max_radius);
      if (clips(s)) {
        hi = s;
        break;
      }
      lo = s;
    }
  }
  while (hi - lo > o.relative_tolerance * hi) {
    const double mid = std::sqrt(lo * hi);
    if (!(mid > lo && mid < hi)) break;
    (clips(mid) ? hi : lo) = mid;
  }
  out.radius = hi;
  out.below = lo;
  return out;
}

GuardClipResult summarize_guard_clip(std::vector<GuardClipDirection> directions, const BasinOptions& o) {
  GuardClipResult r;
  r.directions = std::move(directions);
  for (std::size_t k = 0; k < r.directions.size(); ++k)
    if (r.directions[k].radius < r.min_radius) {
      r.min_radius = r.directions[k].radius;
      r.min_direction = static_cast<int>(k);
    }
  if (std::isinf(r.min_radius))
    r.message = fmt::format("the guard does not clip up to the search limit {:g} along any of {} directions (sampled)",
                            o.max_radius, r.directions.size());
  else
    r.message = fmt::format("the guard first clips at ||e(0)|| = {:.4g} along direction {} of {} (bisected to "
                            "relative {:g}; sampled)",
                            r.min_radius, r.min_direction, r.directions.size(), o.relative_tolerance);
  return r;
}

}  // namespace sjacert
