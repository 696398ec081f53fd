#include "analysis/box/envelope_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <fmt/format.h>

#include "analysis/box/envelope.hpp"
#include "analysis/simulation/monte_carlo.hpp"
#include "analysis/certificate/point_evaluator.hpp"
#include "model/input_error.hpp"
#include "model/validation.hpp"
#include "solvers/parallel_for.hpp"
#include "solvers/random_stream.hpp"

namespace sjacert {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

void EnvelopeOptions::validate() const {
  if (steps < 1) fail_constraint("", "steps", std::to_string(steps), "must be at least 1");
  if (samples < 0) fail_constraint("", "samples", std::to_string(samples), "must be >= 0");
  require_non_negative("", "max_deviation", max_deviation);
  if (threads < 0) fail_constraint("", "threads", std::to_string(threads), "must be >= 0");
  if (simulate && simulation_cases < 1)
    fail_constraint("", "simulation_cases", std::to_string(simulation_cases), "must be at least 1");
  p_star.validate();
}

EnvelopeResult EnvelopeAnalyzer::sweep(const EnvelopeOptions& options) const {
  options.validate();
  EnvelopeResult res;
  res.seed = options.seed;
  res.threads_used = resolve_threads(options.threads);
  res.beta_given = beta_min_;
  res.preset_deviation = scenario_.uncertainty.theta1.max_deviation();
  res.disturbance_samples = samples_.samples();
  res.sampling_message = samples_.message;
  const int L = options.steps + 1;
  const int threads = res.threads_used;
  const ParallelForOptions parallel{threads, {}};
  res.levels.resize(static_cast<std::size_t>(L));
  std::vector<ParameterBox> boxes;
  for (int k = 0; k < L; ++k) boxes.push_back(deviation_box(scenario_, options.max_deviation * k / options.steps, options.shape));
  const int mc_levels = options.simulate ? L : 0;
  const int total = L /*sampling*/ + L /*box analysis*/ + mc_levels + (options.verified ? 2 : 0);
  int done = 0;
  auto tick = [&] {
    ++done;
    if (options.progress) options.progress(done, total);
  };
  const Eigen::Index m = scenario_.m();

  // --- sampling: blocks of samples in parallel, each from its own stream; block results
  // merged in block order, so nothing depends on the thread count.
  for (int k = 0; k < L; ++k) {
    const ParameterBox& box = boxes[static_cast<std::size_t>(k)];
    const long N = options.samples;
    const long blocks = (N + kEnvelopeSampleBlock - 1) / kEnvelopeSampleBlock;
    struct Partial {
      long minors = 0, dominance = 0, beta = 0, time_samples_used = 0;
      double min_eps = kInf, max_beta = -kInf;
    };
    std::vector<Partial> partial(static_cast<std::size_t>(blocks));
    parallel_for(
        blocks,
        [&](std::int64_t c, int) {
          PointEvaluator ev(scenario_);
          RandomStream stream(options.seed, static_cast<std::uint64_t>(c));
          Eigen::VectorXd x(m);
          Partial& part = partial[static_cast<std::size_t>(c)];
          const long begin = c * kEnvelopeSampleBlock, end = std::min(N, begin + kEnvelopeSampleBlock);
          for (long i = begin; i < end; ++i) {
            for (Eigen::Index j = 0; j < m; ++j)
              x(j) = box.lambda_lo(j) + stream.uniform01() * (box.lambda_hi(j) - box.lambda_lo(j));
            const PointAnalysis& p = ev.evaluate(x);
            part.min_eps = std::min(part.min_eps, p.epsilon);
            if (!p.exists()) {
              part.max_beta = kInf;
              continue;
            }
            ++part.minors;
            if (!(p.epsilon > 0.0)) {
              part.max_beta = kInf;
              continue;
            }
            ++part.dominance;
            if (options.beta) {
              // Only the block's maximum and the count below β_min are kept.  So β_required is
              // needed exactly only where it may exceed the running maximum: below it, any value
              // no larger than the point's own leaves the maximum unchanged, and one that is
              // already at least β_min proves the point's own is too (ZetaEvaluator::
              // beta_required_above).  Otherwise the point's value is computed in full.
              long visited = 0;
              bool exact = true;
              double b = ev.beta_required_above(zeta_blocks_, part.max_beta, visited, exact);
              if (!exact && b < beta_min_) b = ev.beta_required_above(zeta_blocks_, -kInf, visited, exact);
              part.time_samples_used = std::max(part.time_samples_used, visited);
              part.max_beta = std::max(part.max_beta, b);
              if (b < beta_min_) ++part.beta;
            }
          }
        },
        parallel);
    EnvelopeLevel& lv = res.levels[static_cast<std::size_t>(k)];
    lv.p = box.p;
    lv.samples = N;
    Partial sum;
    for (const Partial& q : partial) {
      sum.minors += q.minors;
      sum.dominance += q.dominance;
      sum.beta += q.beta;
      sum.time_samples_used = std::max(sum.time_samples_used, q.time_samples_used);
      sum.min_eps = std::min(sum.min_eps, q.min_eps);
      sum.max_beta = std::max(sum.max_beta, q.max_beta);
    }
    const double dn = N > 0 ? static_cast<double>(N) : 1.0;
    lv.fraction_minors = sum.minors / dn;
    lv.fraction_dominance = sum.dominance / dn;
    lv.fraction_beta = options.beta ? sum.beta / dn : 0.0;
    lv.sampled_min_epsilon = sum.min_eps;
    lv.sampled_max_beta = sum.max_beta;
    lv.time_samples_used = sum.time_samples_used;
    tick();
  }

  // --- per-level corners and verified worst cases, levels in parallel.
  BoxAnalysisOptions bo = options.box;
  bo.corners = options.corners;
  bo.optimized = false;
  bo.verified = options.verified;
  bo.beta = options.beta;
  std::vector<BoxAnalysis> analyses(static_cast<std::size_t>(L));
  parallel_for(
      L, [&](std::int64_t k, int) { analyses[static_cast<std::size_t>(k)] = analyze(boxes[static_cast<std::size_t>(k)], bo); },
      parallel);
  for (int k = 0; k < L; ++k) {
    EnvelopeLevel& lv = res.levels[static_cast<std::size_t>(k)];
    const BoxAnalysis& a = analyses[static_cast<std::size_t>(k)];
    for (const BoxWorstCase& w : a.minors) {
      if (w.method == BoxMethod::Corners) lv.minors_corners = w;
      if (w.method == BoxMethod::Verified) {
        lv.minors_verified = w.holds;
        lv.minors_verified_bound = w.worst;
      }
    }
    for (const BoxWorstCase& w : a.epsilon) {
      if (w.method == BoxMethod::Corners) lv.epsilon_corners = w;
      if (w.method == BoxMethod::Verified) lv.epsilon_verified = w;
    }
    for (const BoxWorstCase& w : a.beta) {
      if (w.method == BoxMethod::Corners) lv.beta_corners = w;
      if (w.method == BoxMethod::Verified) lv.beta_verified = w;
    }
    tick();
  }

  // --- Monte Carlo simulation per level.
  for (int k = 0; k < mc_levels; ++k) {
    EnvelopeLevel& lv = res.levels[static_cast<std::size_t>(k)];
    const ParameterBox& box = boxes[static_cast<std::size_t>(k)];
    MonteCarloOptions mo = monte_carlo_options(options.run);
    mo.settings.cases = options.simulation_cases;
    mo.settings.seed = options.seed;
    mo.threads = options.threads;
    // The box in deviations; a symmetric box (its two sides equal up to the rounding of
    // 1 ± p) is drawn symmetrically with the larger side.
    Eigen::VectorXd minus(m), plus(m);
    for (Eigen::Index j = 0; j < m; ++j) {
      minus(j) = std::min(0.999, 1.0 - box.lambda_lo(j));
      plus(j) = box.lambda_hi(j) - 1.0;
      if (std::abs(plus(j) - minus(j)) <= 1e-12) minus(j) = plus(j) = std::min(0.999, std::max(minus(j), plus(j)));
    }
    mo.box = DeviationBox{{minus, plus}, box.theta2_deviation};
    const MonteCarloResult mc = run_monte_carlo(configured_, mo);  // the controller in its own coordinates
    lv.simulated = mc.total;
    lv.simulated_converged = mc.converged;
    lv.fraction_converged = mc.total ? static_cast<double>(mc.converged) / mc.total : 0.0;
    lv.limits = check_limits(configured_, mc);
    tick();
  }

  // --- p* and p*_β, in parallel with each other.
  if (options.verified) {
    PStarOptions po = options.p_star;
    po.shape = options.shape;
    po.progress = nullptr;
    std::vector<PStarResult> ps(options.beta ? 2 : 1);
    parallel_for(
        static_cast<std::int64_t>(ps.size()),
        [&](std::int64_t i, int) {
          ps[static_cast<std::size_t>(i)] = p_star(i == 0 ? BoxCondition::Dominance : BoxCondition::Beta, po);
        },
        parallel);
    res.p_star = ps[0];
    tick();
    if (options.beta) res.p_star_beta = ps[1];
    tick();
  }
  // The thread count is the machine's (res.threads_used), not part of the result's description.
  res.message = fmt::format("{} levels, {} samples per level (seed {})", L, options.samples, options.seed);
  return res;
}

}  // namespace sjacert
