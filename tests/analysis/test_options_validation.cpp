// The options structures' own validation: the defaults pass, and each field given a value outside
// its range is refused by an InputError that names that field (InputError::option_name), which is
// what the command line turns into the flag's name.
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "analysis/box/box_analysis.hpp"
#include "analysis/box/envelope_sweep.hpp"
#include "analysis/certificate/certification.hpp"
#include "analysis/certificate/disturbance_sampling.hpp"
#include "analysis/certificate/gain_conditions.hpp"
#include "analysis/box/p_star.hpp"
#include "analysis/identification/bench_data_generator.hpp"
#include "analysis/identification/bench_identification.hpp"
#include "analysis/identification/flight_identification.hpp"
#include "analysis/review/review.hpp"
#include "model/input_error.hpp"
#include "support/option_refusal.hpp"

using namespace sjacert;
using sjacert::testing::refused;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

TEST_CASE("the defaults of the options pass their own validation", "[options]") {
  CHECK_NOTHROW(BenchDataOptions{}.validate());
  CHECK_NOTHROW(BenchIdentificationOptions{}.validate());
  CHECK_NOTHROW(PStarOptions{}.validate());
  CHECK_NOTHROW(EnvelopeOptions{}.validate());
  CHECK_NOTHROW(BoxAnalysisOptions{}.validate());
  CHECK_NOTHROW(DisturbanceSamplingOptions{}.validate());
  CHECK_NOTHROW(KsConditionOptions{}.validate());
  CHECK_NOTHROW(ReviewOptions{}.validate());
  CHECK_NOTHROW(FlightIdentificationOptions{}.validate());
  CHECK_NOTHROW(CertificationOptions{}.validate());
}

TEST_CASE("a field out of its range is refused naming the field", "[options]") {
  using B = BenchDataOptions;
  refused<B>("points", [](B& o) { o.points = kMinBenchSamples - 1; });
  for (double bad : {-1e-300, -1.0, kNaN, kInf}) {
    refused<B>("noise", [bad](B& o) { o.noise = bad; });
    refused<B>("voltage_noise", [bad](B& o) { o.voltage_noise = bad; });
  }
  for (double bad : {-0.1, 1.0, 2.0, kNaN}) refused<B>("outlier_fraction", [bad](B& o) { o.outlier_fraction = bad; });
  refused<B>("outlier_offset", [](B& o) { o.outlier_offset = kInf; });

  using I = BenchIdentificationOptions;
  for (double bad : {0.0, 1.0, -0.5, kNaN}) refused<I>("level", [bad](I& o) { o.level = bad; });
  refused<I>("loss_scale", [](I& o) { o.loss_scale = -1.0; });
  refused<I>("variance_ratio", [](I& o) { o.variance_ratio = kInf; });
  refused<I>("outlier_weight", [](I& o) { o.outlier_weight = 0.0; });
  refused<I>("runs_level", [](I& o) { o.runs_level = 1.0; });

  using P = PStarOptions;
  refused<P>("max_deviation", [](P& o) { o.max_deviation = -0.1; });
  for (double bad : {0.0, -1e-4, kNaN, kInf}) refused<P>("tolerance", [bad](P& o) { o.tolerance = bad; });
  refused<P>("max_boxes", [](P& o) { o.max_boxes = 0; });

  using E = EnvelopeOptions;
  refused<E>("steps", [](E& o) { o.steps = 0; });
  refused<E>("samples", [](E& o) { o.samples = -1; });
  refused<E>("max_deviation", [](E& o) { o.max_deviation = kNaN; });
  refused<E>("threads", [](E& o) { o.threads = -1; });
  refused<E>("simulation_cases", [](E& o) {
    o.simulate = true;
    o.simulation_cases = 0;
  });
  refused<E>("tolerance", [](E& o) { o.p_star.tolerance = 0.0; });
  using X = BoxAnalysisOptions;
  refused<X>("epsilon_tolerance", [](X& o) { o.epsilon_tolerance = 0.0; });
  refused<X>("beta_relative_tolerance", [](X& o) { o.beta_relative_tolerance = kNaN; });
  refused<X>("max_boxes", [](X& o) { o.max_boxes = 0; });

  using D = DisturbanceSamplingOptions;
  refused<D>("relative_tolerance", [](D& o) { o.relative_tolerance = -1e-6; });
  refused<D>("tail_tolerance", [](D& o) { o.tail_tolerance = 0.0; });
  refused<D>("max_horizon", [](D& o) { o.max_horizon = kInf; });
  refused<D>("max_refinement_depth", [](D& o) { o.max_refinement_depth = -1; });
  refused<D>("max_samples", [](D& o) { o.max_samples = 0; });

  using K = KsConditionOptions;
  refused<K>("scan_min", [](K& o) { o.scan_min = 0.0; });
  refused<K>("scan_max", [](K& o) { o.scan_max = 0.5 * o.scan_min; });
  refused<K>("scan_points", [](K& o) { o.scan_points = 1; });
  refused<K>("relative_tolerance", [](K& o) { o.relative_tolerance = 0.0; });

  using R = ReviewOptions;
  refused<R>("threads", [](R& o) { o.threads = -1; });

  // A certification's options are its parts': each part's refusal, under the part's own name.
  using C = CertificationOptions;
  refused<C>("relative_tolerance", [](C& o) { o.sampling.relative_tolerance = -1e-6; });
  refused<C>("scan_points", [](C& o) { o.ks.scan_points = 1; });
  C bad_pivot;
  bad_pivot.decomposition.pivot_tolerance_factor = -1.0;
  CHECK_THROWS_AS(bad_pivot.validate(), std::invalid_argument);

  using F = FlightIdentificationOptions;
  for (double bad : {0.0, 1.0, kNaN}) refused<F>("level", [bad](F& o) { o.level = bad; });
  for (double bad : {0.0, kInf}) refused<F>("step_factor", [bad](F& o) { o.step_factor = bad; });
  for (double bad : {-1e-3, kNaN, kInf}) refused<F>("max_step", [bad](F& o) { o.max_step = bad; });
  refused<F>("max_steps", [](F& o) { o.max_steps = 0; });
  refused<F>("alignment_factor", [](F& o) { o.alignment_factor = 0.0; });
  refused<F>("min_dof_per_parameter", [](F& o) { o.min_dof_per_parameter = -1.0; });
  for (double bad : {-1.0, 1.0 + 1e-12, kNaN})
    refused<F>("max_residual_persistence", [bad](F& o) { o.max_residual_persistence = bad; });
  F edge;
  edge.max_step = 0.0;  // no limit
  edge.max_steps = 1;
  edge.min_dof_per_parameter = 0.0;
  edge.max_residual_persistence = 1.0;
  CHECK_NOTHROW(edge.validate());

  // Without simulations their count is not used, and not checked.
  E e;
  e.simulate = false;
  e.simulation_cases = 0;
  CHECK_NOTHROW(e.validate());
}
