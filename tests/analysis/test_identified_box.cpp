#include <catch2/catch.hpp>

#include <toml++/toml.h>

#include "analysis/identification/bench_data_generator.hpp"
#include "analysis/identification/bench_identification.hpp"
#include "analysis/identification/identified_box.hpp"
#include "model/enum_names.hpp"
#include "model/scenario_io.hpp"
#include "reports/identification_report.hpp"

using namespace sjacert;

namespace {
std::vector<double> toml_vector(const toml::table& t, const char* path) {
  std::vector<double> out;
  const toml::array* a = t.at_path(path).as_array();
  REQUIRE(a);
  for (const toml::node& x : *a) out.push_back(x.value<double>().value());
  return out;
}
}  // namespace

TEST_CASE("the identified box is the intervals relative to the estimates", "[identified_box]") {
  const Scenario s = load_preset("bantam");
  const IdentificationResult r = identify_bench(generate_bench_data(s, {}), {});
  const IdentifiedBox box = identified_box(r, s, "identify --bench b.csv");
  REQUIRE(box.status == BoxStatus::Formed);
  for (const ArrayEstimate& a : r.arrays) {
    const int j = a.index - 1;
    CHECK(box.theta_hat.theta1(j) == a.theta1.value);
    // θ̂ (1 − minus) and θ̂ (1 + plus) give back the interval ends.
    const Uncertainty& u = box.uncertainty;
    CHECK(box.theta_hat.theta1(j) * (1.0 - u.theta1.minus(j)) == Approx(a.theta1.interval.lower).epsilon(1e-14));
    CHECK(box.theta_hat.theta1(j) * (1.0 + u.theta1.plus(j)) == Approx(a.theta1.interval.upper).epsilon(1e-14));
    CHECK(box.theta_hat.theta2(j) * (1.0 - u.theta2.minus(j)) == Approx(a.theta2.interval.lower).epsilon(1e-14));
    CHECK(box.theta_hat.theta2(j) * (1.0 + u.theta2.plus(j)) == Approx(a.theta2.interval.upper).epsilon(1e-14));
  }
  CHECK_THAT(box.uncertainty.source, Catch::Contains("identify --bench b.csv: 95 % confidence intervals"));

  // The TOML fragment carries every number exactly and the source line.
  const toml::table t = toml::parse(identified_box_toml(box));
  const auto theta1 = toml_vector(t, "sja.theta1_hat");
  const auto minus = toml_vector(t, "uncertainty.theta2_deviation_minus");
  const auto plus = toml_vector(t, "uncertainty.theta1_deviation_plus");
  REQUIRE(theta1.size() == std::size_t(s.m()));
  for (int j = 0; j < s.m(); ++j) {
    CHECK(theta1[std::size_t(j)] == box.theta_hat.theta1(j));
    CHECK(minus[std::size_t(j)] == box.uncertainty.theta2.minus(j));
    CHECK(plus[std::size_t(j)] == box.uncertainty.theta1.plus(j));
  }
  CHECK(t.at_path("uncertainty.source").value<std::string>() == box.uncertainty.source);
  CHECK(toml_vector(t, "sja.theta2_hat").size() == std::size_t(s.m()));
  CHECK(toml_vector(t, "uncertainty.theta1_deviation_minus").size() == std::size_t(s.m()));
  CHECK(toml_vector(t, "uncertainty.theta2_deviation_plus").size() == std::size_t(s.m()));
}

TEST_CASE("no box from parameters that are not identified or not bounded away from zero", "[identified_box]") {
  const Scenario s = load_preset("bantam");
  IdentificationResult r = identify_bench(generate_bench_data(s, {}), {});
  IdentificationResult unidentified = r;
  unidentified.arrays[1].theta2.status = ParameterStatus::NotIdentifiable;
  const IdentifiedBox a = identified_box(unidentified, s, "identify");
  CHECK(a.status == BoxStatus::NotIdentifiable);
  CHECK_THAT(a.message, Catch::Contains("theta2[2]"));
  IdentificationResult wide = r;
  wide.arrays[4].theta1.interval.lower = -1.0;
  const IdentifiedBox b = identified_box(wide, s, "identify");
  CHECK(b.status == BoxStatus::NotPositive);
  CHECK_THAT(b.message, Catch::Contains("theta1[5]"));
  // Held parameters keep the scenario's estimate and deviation.
  IdentificationResult held = r;
  for (ArrayEstimate& e : held.arrays) e.theta2.status = ParameterStatus::Held;
  const IdentifiedBox c = identified_box(held, s, "identify --flight f.csv");
  CHECK(c.status == BoxStatus::Formed);
  CHECK(c.theta_hat.theta2 == s.theta_hat.theta2);
  CHECK(c.uncertainty.theta2.minus == s.uncertainty.theta2.minus);
  CHECK(c.uncertainty.theta2.plus == s.uncertainty.theta2.plus);
  CHECK_THAT(c.uncertainty.source, Catch::Contains("theta2 held from preset:bantam"));
  // Only an identification whose status is "identified" gives a box: not one whose residuals
  // reject the model or whose solver failed, even with every parameter estimated.
  for (IdentificationStatus status : {IdentificationStatus::ModelRejected, IdentificationStatus::SolverFailed}) {
    IdentificationResult rejected = r;
    rejected.status = status;
    const IdentifiedBox d = identified_box(rejected, s, "identify");
    CHECK(d.status == BoxStatus::Rejected);
    CHECK_THAT(d.message, Catch::Contains(std::string(to_string(status))));
  }
  IdentificationResult short_log = r;
  short_log.status = IdentificationStatus::NotIdentifiable;
  short_log.message = "too few samples";
  const IdentifiedBox e = identified_box(short_log, s, "identify");
  CHECK(e.status == BoxStatus::NotIdentifiable);
  CHECK(e.message == "no box: too few samples");
}

TEST_CASE("the box fragment layered over the preset gives the scenario the identified box", "[identified_box]") {
  const Scenario s = load_preset("bantam");
  const IdentificationResult r = identify_bench(generate_bench_data(s, {}), {});
  const IdentifiedBox box = identified_box(r, s, "identify --bench b.csv");
  REQUIRE(box.status == BoxStatus::Formed);
  const Configuration c = parse_configuration({preset_layer("bantam"), {identified_box_toml(box), "box.toml"}});
  const Scenario& t = c.scenario;
  CHECK(t.theta_hat.theta1 == box.theta_hat.theta1);
  CHECK(t.theta_hat.theta2 == box.theta_hat.theta2);
  CHECK(t.uncertainty.theta1.minus == box.uncertainty.theta1.minus);
  CHECK(t.uncertainty.theta1.plus == box.uncertainty.theta1.plus);
  CHECK(t.uncertainty.theta2.minus == box.uncertainty.theta2.minus);
  CHECK(t.uncertainty.theta2.plus == box.uncertainty.theta2.plus);
  CHECK(t.uncertainty.source == box.uncertainty.source);
  // Everything else is the preset's.
  CHECK(t.A == s.A);
  CHECK(t.gains.k_s == s.gains.k_s);
}
