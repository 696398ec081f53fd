// A study in pieces: slices, the case codec and the failure-probability demonstration.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>

#include "analysis/simulation/distributed_items.hpp"
#include "analysis/simulation/failure_demonstration.hpp"
#include "analysis/simulation/monte_carlo.hpp"
#include "model/input_error.hpp"
#include "solvers/byte_codec.hpp"
#include "solvers/distributed.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Every field of two cases bit for bit.
void require_same_case(const MonteCarloCase& a, const MonteCarloCase& b) {
  REQUIRE(a.index == b.index);
  CHECK(a.theta1_ratio == b.theta1_ratio);
  CHECK(a.theta2_ratio == b.theta2_ratio);
  CHECK(same_bits(a.max_relative_deviation, b.max_relative_deviation));
  CHECK(a.converged == b.converged);
  CHECK(a.simulation.status == b.simulation.status);
  CHECK(a.simulation.message == b.simulation.message);
  CHECK(a.simulation.theta.theta1 == b.simulation.theta.theta1);
  CHECK(a.simulation.theta.theta2 == b.simulation.theta.theta2);
  const SimulationSummary &x = a.simulation.summary, &y = b.simulation.summary;
  for (auto [u, v] : {std::pair{x.final_error, y.final_error}, {x.tail_max_error, y.tail_max_error},
                      {x.rms_error, y.rms_error}, {x.max_error, y.max_error}, {x.peak_u, y.peak_u},
                      {x.peak_v, y.peak_v}, {x.clipped_time, y.clipped_time}, {x.end_time, y.end_time}})
    CHECK(same_bits(u, v));
  CHECK(x.steps == y.steps);
  CHECK(a.simulation.series.t == b.simulation.series.t);
  CHECK(a.simulation.series.e == b.simulation.series.e);
  CHECK(a.simulation.series.clipped == b.simulation.series.clipped);
}

MonteCarloOptions short_study(std::int64_t cases) {
  MonteCarloOptions o;
  o.simulation.horizon = 3.0;
  o.settings.cases = cases;
  o.settings.seed = 99;
  return o;
}

}  // namespace

TEST_CASE("slices of a study cover it exactly once, in order, balanced", "[analysis][distributed]") {
  for (std::int64_t n : {0, 1, 2, 7, 23, 1000}) {
    for (std::int64_t parts : {1, 2, 3, 4, 7, 50}) {
      std::int64_t next = 0, smallest = n, largest = 0;
      for (std::int64_t k = 0; k < parts; ++k) {
        const CaseRange r = shard_cases(n, k, parts);
        const auto [first, count] = rank_slice(n, static_cast<int>(k), static_cast<int>(parts));
        CHECK(first == r.first);
        CHECK(count == r.count);
        CHECK(r.first == next);
        next += r.count;
        smallest = std::min(smallest, r.count);
        largest = std::max(largest, r.count);
      }
      CHECK(next == n);
      CHECK(largest - smallest <= 1);
      CHECK(largest == (n + parts - 1) / parts);  // ceil(n / parts)
    }
  }
}

TEST_CASE("the byte codec round-trips every bit and refuses truncated input", "[solvers][distributed]") {
  ByteWriter w;
  const double specials[] = {0.1, -0.0, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::denorm_min(),
                             std::numeric_limits<double>::quiet_NaN()};
  for (double v : specials) w.put_double(v);
  w.put_i64(-5);
  w.put_string(std::string("a\0b", 3));
  Eigen::MatrixXd M(2, 3);
  M << 1, 2, 3, 4, 5, 6;
  w.put_array(M);
  w.put_array(Eigen::VectorXd());
  const std::string bytes = w.take();

  ByteReader r(bytes);
  for (double v : specials) CHECK(same_bits(r.get_double(), v));
  CHECK(r.get_i64() == -5);
  CHECK(r.get_string() == std::string("a\0b", 3));
  Eigen::MatrixXd M2;
  r.get_array(M2);
  CHECK(M2 == M);
  Eigen::VectorXd empty(4);
  r.get_array(empty);
  CHECK(empty.size() == 0);
  CHECK(r.done());

  for (std::size_t cut : {std::size_t{3}, bytes.size() - 1}) {
    ByteReader t(std::string_view(bytes).substr(0, cut));
    auto read_all = [&] {
      for (int i = 0; i < 5; ++i) t.get_double();
      t.get_i64();
      t.get_string();
      Eigen::MatrixXd X;
      t.get_array(X);
      Eigen::VectorXd v;
      t.get_array(v);
    };
    CHECK_THROWS_AS(read_all(), ByteCodecError);
  }
}

TEST_CASE("the byte codec refuses a vector of many rows and no column (it holds no entries)", "[solvers][distributed]") {
  // Found by the shard-reader fuzzer: 2^50 rows × 0 columns passed the size check (no bytes
  // needed) and the vector was resized to 2^50 entries.
  ByteWriter w;
  w.put_i64(std::int64_t{1} << 50);
  w.put_i64(0);
  const std::string bytes = w.take();
  ByteReader r(bytes);
  Eigen::VectorXd v;
  CHECK_THROWS_AS(r.get_array(v), ByteCodecError);
  ByteReader m(bytes);  // a matrix of 2^50 × 0 is empty, and that is what it reads
  Eigen::MatrixXd M;
  m.get_array(M);
  CHECK(M.size() == 0);
  CHECK(m.done());
}

TEST_CASE("a range of the study holds the whole run's cases bit for bit", "[analysis][distributed]") {
  const Scenario s = testing::bantam();
  for (const bool batched : {true, false}) {
    MonteCarloOptions o = short_study(11);
    if (!batched) o.simulation.integrator = Integrator::DormandPrince54;  // the scalar path
    const MonteCarloResult whole = run_monte_carlo(s, o);
    REQUIRE(whole.total == 11);
    for (const CaseRange range : {CaseRange{0, 4}, CaseRange{4, 4}, CaseRange{8, 3}, CaseRange{5, 1}}) {
      o.range = range;
      const MonteCarloResult part = run_monte_carlo(s, o);
      REQUIRE(part.total == range.count);
      CHECK(part.study_cases == 11);
      for (std::int64_t i = 0; i < range.count; ++i)
        require_same_case(part.cases[static_cast<std::size_t>(i)],
                          whole.cases[static_cast<std::size_t>(range.first + i)]);
    }
  }
  MonteCarloOptions o = short_study(5);
  o.range = CaseRange{3, 3};
  CHECK_THROWS_AS(run_monte_carlo(s, o), InputError);
}

TEST_CASE("merged slices tally as the whole run", "[analysis][distributed]") {
  const Scenario s = testing::bantam();
  MonteCarloOptions o = short_study(9);
  o.box = DeviationBox{RelativeBounds::symmetric(Eigen::VectorXd::Constant(s.m(), 0.9)),
                       RelativeBounds::symmetric(Eigen::VectorXd::Constant(s.m(), 0.9))};
  const MonteCarloResult whole = run_monte_carlo(s, o);
  MonteCarloResult merged = whole;
  merged.cases.clear();
  for (std::int64_t k = 0; k < 4; ++k) {
    o.range = shard_cases(9, k, 4);
    for (MonteCarloCase& c : run_monte_carlo(s, o).cases) merged.cases.push_back(std::move(c));
  }
  merged.converged = merged.diverged = merged.total = 0;
  merged.worst_index = -7;
  tally_cases(merged);
  CHECK(merged.total == whole.total);
  CHECK(merged.converged == whole.converged);
  CHECK(merged.diverged == whole.diverged);
  CHECK(merged.worst_index == whole.worst_index);
}

TEST_CASE("the case codec round-trips summaries and time series", "[analysis][distributed]") {
  const Scenario s = testing::bantam();
  MonteCarloOptions o = short_study(3);
  o.recording = SeriesRecording::Record;
  const MonteCarloResult r = run_monte_carlo(s, o);
  REQUIRE(r.cases[0].simulation.series.samples() > 10);
  const std::vector<MonteCarloCase> back = decode_cases(encode_cases(r.cases), o.simulation);
  REQUIRE(back.size() == r.cases.size());
  for (std::size_t k = 0; k < back.size(); ++k) require_same_case(back[k], r.cases[k]);

  const MonteCarloResult study = decode_study(encode_study(r));
  CHECK(study.seed == r.seed);
  CHECK(study.study_cases == r.study_cases);
  CHECK(study.box.theta1.minus == r.box.theta1.minus);
  CHECK(study.box.theta2.plus == r.box.theta2.plus);
  CHECK(same_bits(study.simulation.horizon, r.simulation.horizon));
  CHECK(study.simulation.integrator == r.simulation.integrator);
  CHECK(study.simulation.max_steps == r.simulation.max_steps);
  CHECK(same_bits(study.criterion.tolerance, r.criterion.tolerance));

  std::string bytes = encode_cases(r.cases);
  CHECK_THROWS_AS(decode_cases(bytes.substr(0, bytes.size() / 2), o.simulation), ByteCodecError);
  CHECK_THROWS_AS(decode_cases(bytes + "x", o.simulation), ByteCodecError);
}

TEST_CASE("alone, the process group is one process and computes every item here", "[analysis][distributed]") {
  CHECK(process_count() == 1);
  CHECK(process_rank() == 0);
  const auto slices = compute_across_processes(5, [](std::int64_t first, std::int64_t count) {
    return std::to_string(first) + "+" + std::to_string(count);
  });
  REQUIRE(slices.size() == 1);
  CHECK(slices[0] == "0+5");
  CHECK(threads_per_process(3) == 3);
}

TEST_CASE("the demonstration needs the smallest N whose Clopper-Pearson bound is below the target",
          "[analysis][distributed]") {
  for (auto [target, confidence] : {std::pair{1e-2, 0.95}, {1e-3, 0.95}, {1e-5, 0.95}, {0.05, 0.99}, {0.2, 0.5}}) {
    const std::int64_t n = cases_to_demonstrate(target, confidence);
    // The bound of the failure-probability module (a bisection on the binomial CDF, not the
    // closed form used here): below the target at N*, not below it at N* − 1.
    CHECK(failure_probability_bound(0, n, {.confidence = confidence}).upper_bound < target);
    CHECK(failure_probability_bound(0, n - 1, {.confidence = confidence}).upper_bound >= target);
  }
  // The rule of three: about 3/P at 95 %.
  CHECK(cases_to_demonstrate(1e-5, 0.95) == Approx(3.0 / 1e-5).epsilon(2e-3));  // ln 20 = 2.996

  for (std::int64_t needed : {1, 29, 64, 65, 299'572}) {
    const std::vector<std::int64_t> rounds = demonstration_rounds(needed);
    REQUIRE(!rounds.empty());
    CHECK(rounds.back() == needed);
    for (std::size_t k = 1; k < rounds.size(); ++k) {
      CHECK(rounds[k] > rounds[k - 1]);
      CHECK(rounds[k] <= 2 * rounds[k - 1]);
    }
  }
}

TEST_CASE("a demonstration runs the cases of a plain study and stops at a failure", "[analysis][distributed]") {
  const Scenario s = testing::bantam();
  FailureDemonstrationOptions d;
  d.monte_carlo = short_study(1);
  d.monte_carlo.simulation.horizon = 20.0;  // the paper's horizon: every bantam case converges
  d.target = 0.04;  // N* = 74 at 95 %: rounds of 64 and 74 cases
  d.confidence = 0.95;
  const FailureDemonstration ok = demonstrate_failure_probability(s, d);
  REQUIRE(ok.cases_needed == 74);
  CHECK(ok.status == DemonstrationStatus::Demonstrated);
  CHECK(ok.rounds == 2);
  CHECK(ok.bound.upper_bound < d.target);
  MonteCarloOptions plain = d.monte_carlo;
  plain.settings.cases = ok.cases_needed;
  const MonteCarloResult whole = run_monte_carlo(s, plain);
  REQUIRE(ok.study.total == whole.total);
  for (std::size_t k = 0; k < whole.cases.size(); k += 7) require_same_case(ok.study.cases[k], whole.cases[k]);

  // With the printed μ̇1 sign every case fails: the first round ends the demonstration.
  const Scenario wrong = testing::bantam(Mu1Sign::Paper);
  const FailureDemonstration failed = demonstrate_failure_probability(wrong, d);
  CHECK(failed.status == DemonstrationStatus::FailureFound);
  CHECK(failed.rounds == 1);
  CHECK(failed.study.total == 64);
  CHECK(failed.bound.failures > 0);

  d.target = 1e-9;
  CHECK_THROWS_AS(demonstrate_failure_probability(s, d), InputError);
  d.target = 1.5;
  CHECK_THROWS_AS(demonstrate_failure_probability(s, d), InputError);
}
