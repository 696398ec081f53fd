// The review's bottom line: one verdict, the binding condition, and changes that — applied to
// the scenario and certified again — make that condition hold.
#include <catch2/catch.hpp>

#include <regex>
#include <string>

#include "analysis/certificate/certification.hpp"
#include "analysis/certificate/parameter_point.hpp"
#include "analysis/review/bottom_line.hpp"
#include "model/scenario_io.hpp"

using namespace sjacert;

namespace {

/// A review holding the point certification at θ̂ and its verdict rows (the box stage not run).
ReviewResult point_review(const Scenario& s) {
  ReviewResult r;
  r.configuration.scenario = s;
  r.point = analyze(s, nominal_point(s));
  r.verdicts = review_verdicts(r);
  return r;
}

}  // namespace

TEST_CASE("bottom line: the failing beta entries and the value each must exceed", "[review][bottom_line]") {
  Scenario s = load_preset("bantam");
  const ReviewResult r = point_review(s);
  const BottomLine b = bottom_line(r);
  CHECK_FALSE(b.certified);
  CHECK(b.decided);
  CHECK(b.binding == ReviewCondition::BetaBound);
  CHECK_THAT(b.line, Catch::Matchers::StartsWith("NOT CERTIFIED: "));
  REQUIRE_FALSE(b.changes.empty());
  // Every entry the change names, raised just above the value given, passes (33) at θ̂.
  const std::regex entry(R"(gains\.beta\[(\d)\]\) must exceed ([0-9.e+-]+))");
  int named = 0;
  for (const std::string& c : b.changes) {
    std::smatch m;
    if (!std::regex_search(c, m, entry)) continue;
    s.gains.beta(std::stoi(m[1])) = std::stod(m[2]) * (1.0 + 1e-5);
    ++named;
  }
  CHECK(named == 3);  // bantam: all three entries are far below beta_required ~ 754
  CHECK(analyze(s, nominal_point(s)).beta.passed);
}

TEST_CASE("bottom line: a k_s scaling that makes (46) hold", "[review][bottom_line]") {
  // bantam with a beta that passes (33): (46) binds, and the scaling it names passes it.
  Scenario s = load_preset("bantam");
  const CertificationResult first = analyze(s, nominal_point(s));
  s.gains.beta = Eigen::VectorXd::Constant(3, 2.0 * first.beta.required);
  const ReviewResult r = point_review(s);
  const BottomLine b = bottom_line(r);
  CHECK(b.binding == ReviewCondition::KsCondition);
  const std::regex window(R"(scale k_s by c in \(([0-9.e+-]+), ([0-9.e+-]+)\) for \(46\))");
  std::smatch m;
  REQUIRE(std::regex_search(b.changes.front(), m, window));
  const double lo = std::stod(m[1]), hi = std::stod(m[2]);
  s.gains.k_s *= std::sqrt(lo * hi);  // inside the window
  CHECK(analyze(s, nominal_point(s)).ks.passed);
}

TEST_CASE("bottom line: certified when every certificate row holds; counts keep kinds apart", "[review][bottom_line]") {
  ReviewResult r;
  for (ReviewCondition c : {ReviewCondition::Decomposition, ReviewCondition::Dominance, ReviewCondition::BetaBound,
                            ReviewCondition::KsCondition, ReviewCondition::Assumption3, ReviewCondition::BoxDominance,
                            ReviewCondition::BoxBeta, ReviewCondition::BoxKs}) {
    ConditionVerdict v;
    v.condition = c;
    v.status = VerdictStatus::Holds;
    v.guarantee = GuaranteeKind::Verified;
    r.verdicts.push_back(v);
  }
  ConditionVerdict mc;
  mc.condition = ReviewCondition::MonteCarlo;
  mc.status = VerdictStatus::Fails;  // sampled evidence against it never decides the verdict
  mc.guarantee = GuaranteeKind::Sampled;
  r.verdicts.push_back(mc);
  const BottomLine b = bottom_line(r);
  CHECK(b.certified);
  CHECK_THAT(b.line, Catch::Matchers::StartsWith("CERTIFIED: "));
  CHECK(b.counts.proofs_hold == 8);
  CHECK(b.counts.sampled_fail == 1);
  // A box row not covered leaves it undecided: not certified, named.
  r.verdicts[7].status = VerdictStatus::NotCovered;
  r.verdicts[7].guarantee = GuaranteeKind::None;
  r.verdicts[7].title = "k_s condition over the configured box";
  const BottomLine u = bottom_line(r);
  CHECK_FALSE(u.certified);
  CHECK_FALSE(u.decided);
  CHECK(u.binding == ReviewCondition::BoxKs);
  // The printed sign of (16) certifies nothing.
  r.verdicts[7].status = VerdictStatus::Holds;
  r.configuration.scenario.controller.mu1_sign = Mu1Sign::Paper;
  CHECK_FALSE(bottom_line(r).certified);
}
