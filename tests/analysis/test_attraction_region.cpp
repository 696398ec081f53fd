// The certified attraction region (analysis/region/attraction_region.hpp, analysis/region/guard_bound.hpp):
// closed forms of a scalar problem, the identity u_d = F[−G, I]z − F N(t) along a simulated
// bantam loop, the exactness of the sphere maximum against sampling and against its own primal
// point, and simulations started inside the certified radius.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "analysis/region/attraction_region.hpp"
#include "analysis/region/basin.hpp"
#include "analysis/certificate/parameter_point.hpp"
#include "analysis/simulation/simulation.hpp"
#include "model/gust.hpp"
#include "model/input_error.hpp"
#include "model/reference.hpp"
#include "model/scenario_io.hpp"
#include "solvers/random_stream.hpp"
#include "support/scenarios.hpp"

using namespace sjacert;

namespace {

/// A 1-state, 1-array loop whose certificate has closed forms: A = A_m (so the reference
/// transient does not enter N), a sine reference, no gust.  ẋ = a x + b u.
struct ScalarCase {
  double a = -1.0, b = 1.0, gamma = 2.0, k_s = 1.0;
  double theta2_hat = 3.0, epsilon_sat = 1.0;  // ceiling h = 2
  double b_m = 1.0, alpha = 0.5, omega = 1.0;
  double beta = 1.125;
};

Configuration scalar_configuration(const ScalarCase& c) {
  const std::string text = fmt::format(R"(
[scenario]
name = "scalar"
[plant]
A = [[{a}]]
B = [[{b}]]
[sja]
theta1_hat = [10.0]
theta2_hat = [{th2}]
[reference]
A_m = [[{a}]]
B_m = [{bm}]
input = {{ kind = "sine", amplitude = {alpha}, frequency = {omega} }}
[gains]
k_s = [{k}]
beta = [{beta}]
gamma = {gamma}
[controller]
epsilon_sat = {eps}
[uncertainty]
theta1_deviation = 0.25
theta2_deviation = 0.1
)",
                                       fmt::arg("a", c.a), fmt::arg("b", c.b), fmt::arg("th2", c.theta2_hat),
                                       fmt::arg("bm", c.b_m), fmt::arg("alpha", c.alpha), fmt::arg("omega", c.omega),
                                       fmt::arg("k", c.k_s), fmt::arg("beta", c.beta), fmt::arg("gamma", c.gamma),
                                       fmt::arg("eps", c.epsilon_sat));
  return parse_configuration(text, "scalar.toml");
}

SjaParameters point(const Scenario& s, double lambda, double rho) {
  SjaParameters p = s.theta_hat;
  p.theta1(0) *= lambda;
  p.theta2(0) *= rho;
  return p;
}

/// The closed forms (derived by hand for n = m = 1; see the header of attraction_region.hpp).
struct ScalarForms {
  double S, F, G, d0, signal, guard_level, beta_required, rho2, paper_margin, W_min_eig, c0, radius;
};

ScalarForms closed_forms(const ScalarCase& c, double lambda, double rho) {
  ScalarForms f;
  f.S = lambda;                  // X = b λ (1/b) = λ = S·1
  f.F = 1.0 / (c.b * lambda);    // K X⁻¹
  f.G = c.a + c.gamma;
  f.d0 = c.b * c.theta2_hat * (rho - lambda);  // B(θ2* − λθ̂2)
  // N = −b_m δ + d0 (A = A_m): sup_t −F N = −F d0 + |F b_m| α.
  f.signal = -f.F * f.d0 + std::abs(f.F * c.b_m) * c.alpha;
  const double h = c.theta2_hat - c.epsilon_sat;
  f.guard_level = (h - f.signal) * (h - f.signal) / (2.0 * f.F * f.F * (f.G * f.G + lambda));
  // N_d = −b_m α ω cos ωt, Ṅ_d = b_m α ω² sin ωt; ε = 1 for n = 1.
  f.beta_required = (std::abs(c.b_m) * c.alpha * c.omega + std::abs(c.b_m) * c.alpha * c.omega * c.omega / c.gamma) / lambda;
  const double Me = 1.0 - c.gamma * f.G / lambda, Mr = f.G / lambda;
  f.rho2 = std::hypot(Me, Mr);
  f.paper_margin = std::min(c.gamma, 1.0) - f.rho2 * f.rho2 / (4.0 * c.k_s);
  // W = [[γ, −Me/2], [−Me/2, 1 + k − Mr]].
  const double w11 = c.gamma, w22 = 1.0 + c.k_s - Mr, w12 = -0.5 * Me;
  f.W_min_eig = 0.5 * (w11 + w22) - std::sqrt(0.25 * (w11 - w22) * (w11 - w22) + w12 * w12);
  // V(0)(±R) = ½R²(1 + G²/λ) ± R(G d0 − N_d(0))/λ + βR + d0²/(2λ), N(0) = d0, N_d(0) = −b_m α ω.
  const double Nd0 = -c.b_m * c.alpha * c.omega;
  const double A2 = 1.0 + f.G * f.G / lambda, B1 = c.beta + std::abs(f.G * f.d0 - Nd0) / lambda;
  f.c0 = f.d0 * f.d0 / (2.0 * lambda);
  f.radius = (-B1 + std::sqrt(B1 * B1 + 2.0 * A2 * (f.guard_level - f.c0))) / A2;
  return f;
}

}  // namespace

TEST_CASE("scalar problem: rho2, the tests, the guard level and the radius have closed forms", "[analysis][region]") {
  const ScalarCase c;
  const Scenario s = scalar_configuration(c).scenario;
  const AttractionRegionAnalyzer an(s);
  for (const auto& [lambda, rho] : {std::pair{1.0, 1.0}, std::pair{0.8, 1.1}, std::pair{1.25, 1.1}}) {
    INFO("lambda = " << lambda << ", rho = " << rho);
    const ScalarForms f = closed_forms(c, lambda, rho);
    const RegionPoint p = an.prepare(point(s, lambda, rho), Eigen::VectorXd::Constant(1, c.beta));
    REQUIRE(p.status == RegionStatus::Certified);
    CHECK(p.certificate.S(0, 0) == Approx(f.S).epsilon(1e-12));
    CHECK(p.certificate.epsilon == Approx(1.0));
    CHECK(p.certificate.Q == Approx(1.0));
    // ζ is sampled in time (chord tolerance 1e-6 relative): the sup of |cos| is met to that order.
    CHECK(p.certificate.beta_required == Approx(f.beta_required).epsilon(1e-5));
    CHECK(p.guard.F(0, 0) == Approx(f.F).epsilon(1e-12));
    CHECK(p.guard.d0(0) == Approx(f.d0).margin(1e-12));
    CHECK(p.guard.signal(0) == Approx(f.signal).epsilon(1e-10));
    CHECK(p.guard.signal_transient(0) == Approx(0.0).margin(1e-12));  // A = A_m
    CHECK(p.guard_level == Approx(f.guard_level).epsilon(1e-10));
    CHECK(p.initial.c0 == Approx(f.c0).margin(1e-12));
    for (const double k : {1.0, 3.0, 10.0}) {
      ScalarCase ck = c;
      ck.k_s = k;
      const ScalarForms fk = closed_forms(ck, lambda, rho);
      const Eigen::VectorXd ks = Eigen::VectorXd::Constant(1, k);
      const CertifiedSet paper = an.certified_set(p, ks, LyapunovTest::Paper);
      const CertifiedSet W = an.certified_set(p, ks, LyapunovTest::W);
      CHECK(paper.rho2 == Approx(fk.rho2).epsilon(1e-12));
      CHECK(paper.test_margin == Approx(fk.paper_margin).epsilon(1e-10));
      CHECK(W.test_margin == Approx(fk.W_min_eig).epsilon(1e-10));
      REQUIRE(W.status == (fk.W_min_eig > 0.0 ? RegionStatus::Certified : RegionStatus::KsFails));
      REQUIRE(paper.status == (fk.paper_margin > 0.0 ? RegionStatus::Certified : RegionStatus::KsFails));
      if (W.status == RegionStatus::Certified) {
        // ρ_f = 0: the guard binds and the radius does not depend on k_s.
        CHECK(W.binding == RegionLimit::Guard);
        CHECK(std::isinf(W.lyapunov_level));
        CHECK(W.radius == Approx(f.radius).epsilon(1e-8));
      }
    }
  }
}

TEST_CASE("scalar problem: each failing condition is named", "[analysis][region]") {
  const ScalarCase c;
  const Scenario s = scalar_configuration(c).scenario;
  const AttractionRegionAnalyzer an(s);
  const Eigen::VectorXd ks = Eigen::VectorXd::Constant(1, 3.0);
  // β below (33).
  {
    const RegionPoint p = an.prepare(s.theta_hat, Eigen::VectorXd::Constant(1, 0.5));
    CHECK(p.status == RegionStatus::BetaFails);
    CHECK(an.certified_set(p, ks, LyapunovTest::W).status == RegionStatus::BetaFails);
  }
  // λ = 1.25, θ2 ratio 0.9: the offset alone puts e(0) = 0 outside (c0 ≥ c_guard by the closed form).
  {
    const ScalarForms f = closed_forms(c, 1.25, 0.9);
    REQUIRE(f.c0 >= f.guard_level);
    const RegionPoint p = an.prepare(point(s, 1.25, 0.9), Eigen::VectorXd::Constant(1, c.beta));
    const CertifiedSet W = an.certified_set(p, ks, LyapunovTest::W);
    CHECK(W.status == RegionStatus::OriginOutside);
    CHECK(std::isnan(W.radius));
  }
  // A reference large enough to reach the guard with e ≡ 0.
  {
    ScalarCase big = c;
    big.alpha = 3.0;
    big.beta = 100.0;
    const Scenario sb = scalar_configuration(big).scenario;
    const AttractionRegionAnalyzer ab(sb);
    const RegionPoint p = ab.prepare(sb.theta_hat, Eigen::VectorXd::Constant(1, big.beta));
    CHECK(p.status == RegionStatus::GuardExceeded);
    CHECK(p.message.find("guard (6)") != std::string::npos);
  }
  // The μ1 sign printed in (16): the matrices certify a set at θ̂ (the first case above), but the
  // proof needs the convergent sign, so nothing is certified, at any k_s and by either test.
  {
    Scenario printed = s;
    printed.controller.mu1_sign = Mu1Sign::Paper;
    const AttractionRegionAnalyzer ap(printed);
    const RegionPoint p = ap.prepare(printed.theta_hat, Eigen::VectorXd::Constant(1, c.beta));
    CHECK(an.prepare(s.theta_hat, Eigen::VectorXd::Constant(1, c.beta)).status == RegionStatus::Certified);
    CHECK(p.status == RegionStatus::ControllerSign);
    CHECK(p.message.find("mu1_sign") != std::string::npos);
    for (const LyapunovTest test : {LyapunovTest::Paper, LyapunovTest::W}) {
      const CertifiedSet set = ap.certified_set(p, ks, test);
      CHECK(set.status == RegionStatus::ControllerSign);
      CHECK_FALSE(std::isfinite(set.radius));
    }
  }
  // k_s too small for (46) but not for W (the closed forms say which).
  {
    ScalarCase small = c;
    small.k_s = 0.3;
    const ScalarForms f = closed_forms(small, 1.0, 1.0);
    REQUIRE(f.paper_margin < 0.0);
    REQUIRE(f.W_min_eig > 0.0);
    const RegionPoint p = an.prepare(s.theta_hat, Eigen::VectorXd::Constant(1, c.beta));
    const Eigen::VectorXd k = Eigen::VectorXd::Constant(1, small.k_s);
    CHECK(an.certified_set(p, k, LyapunovTest::Paper).status == RegionStatus::KsFails);
    CHECK(an.certified_set(p, k, LyapunovTest::W).status == RegionStatus::Certified);
  }
}

TEST_CASE("scalar problem: a state-dependent rho_f gives the Lyapunov limit (48) of the closed form",
          "[analysis][region]") {
  const ScalarCase c;
  const Scenario s = scalar_configuration(c).scenario;
  AttractionRegionOptions o;
  o.rho_f = {0.0, 40.0};  // ρ_f(s) = 40 s: steep enough that the Lyapunov limit binds at small k_s
  const AttractionRegionAnalyzer an(s, o);
  const RegionPoint p = an.prepare(s.theta_hat, Eigen::VectorXd::Constant(1, c.beta));
  REQUIRE(p.status == RegionStatus::Certified);
  double previous = 0.0;
  for (const double k : {1.0, 3.0, 10.0, 1e4}) {
    ScalarCase ck = c;
    ck.k_s = k;
    const ScalarForms f = closed_forms(ck, 1.0, 1.0);
    const CertifiedSet cs = an.certified_set(p, Eigen::VectorXd::Constant(1, k), LyapunovTest::Paper);
    REQUIRE(cs.status == RegionStatus::Certified);
    // ρ2(s) = ρ2 + ‖S⁻¹‖ 40 s = 2√(λ0 k)  ⇒  s* = (2√k − ρ2)/40 (S = 1, λ0 = 1).
    const double s_star = (2.0 * std::sqrt(k) - f.rho2) / 40.0;
    CHECK(cs.lyapunov_radius == Approx(s_star).epsilon(1e-8));
    const double eta1 = 0.5, eta2 = 1.0;  // (43) with S⁻¹ = 1
    CHECK(cs.lyapunov_level == Approx(eta1 * s_star * s_star).epsilon(1e-8));
    CHECK(cs.standard_radius == Approx(std::sqrt(eta1 / eta2) * s_star).epsilon(1e-8));
    CHECK(cs.level == Approx(std::min(eta1 * s_star * s_star, p.guard_level)));
    CHECK(cs.binding == (eta1 * s_star * s_star < p.guard_level ? RegionLimit::Lyapunov : RegionLimit::Guard));
    // The radius grows with k_s until the guard binds (then it is the guard's).
    CHECK(cs.radius >= previous);
    previous = cs.radius;
  }
  CHECK(an.certified_set(p, Eigen::VectorXd::Constant(1, 1e4), LyapunovTest::Paper).binding == RegionLimit::Guard);
  // W with ρ_f: s* = λ_min(W)/(‖S⁻¹‖·40).
  const ScalarForms f = closed_forms(c, 1.0, 1.0);
  const CertifiedSet W = an.certified_set(p, Eigen::VectorXd::Constant(1, c.k_s), LyapunovTest::W);
  CHECK(W.lyapunov_radius == Approx(f.W_min_eig / 40.0).epsilon(1e-8));
}

TEST_CASE("u_d = K X^-1 ([-G, I] z - N(t)) along a simulated bantam loop, and b bounds -F N(t)", "[analysis][region]") {
  const Scenario s = testing::bantam();
  Eigen::VectorXd d(s.m());
  d << 0.1, -0.1, 0.05, 0.0, -0.05, 0.1;
  const SjaParameters theta = point_from_deviation(s, d, "test");
  const AttractionRegionAnalyzer an(s);
  const RegionPoint p = an.prepare(theta, s.gains.beta);
  REQUIRE(p.guard.status == GuardBoundStatus::Bounded);
  const Eigen::MatrixXd& F = p.guard.F;
  const Eigen::Index n = s.n();
  const Eigen::MatrixXd G = s.A + s.gains.gamma * Eigen::MatrixXd::Identity(n, n);
  SimulationOptions o = testing::simulation_for(10.0);
  const SimulationResult r = simulate(s, theta, o);
  REQUIRE(r.status == SimulationStatus::Completed);
  const TimeSeries& ts = r.series;
  long checked = 0;
  double worst = 0.0;
  for (Eigen::Index k = 0; k < ts.samples(); ++k) {
    const double t = ts.t(k);
    const Eigen::VectorXd x = ts.x.row(k).transpose(), xm = ts.xm.row(k).transpose(), e = ts.e.row(k).transpose();
    const Eigen::VectorXd u = ts.u.row(k).transpose(), f = ts.f.row(k).transpose();
    const double delta = reference_signal(s.reference.input, t).value;
    // N(t) from its definition: A x_m + d0 + f − ẋ_m, with x_m as simulated.
    const Eigen::VectorXd xm_dot = s.reference.A_m * xm + s.reference.B_m * delta;
    const Eigen::VectorXd N = s.A * xm + p.guard.d0 + f - xm_dot;
    for (Eigen::Index i = 0; i < s.m(); ++i) CHECK(-F.row(i).dot(N) <= p.guard.signal(i) + 1e-9);
    if (ts.clipped.row(k).maxCoeff() != 0) continue;
    // ė from the plant (1), r from (9); the identity holds while no array clips.
    const Eigen::VectorXd e_dot = s.A * x + s.B * u + f - xm_dot;
    const Eigen::VectorXd r_vec = e_dot + s.gains.gamma * e;
    const Eigen::VectorXd predicted = F * (r_vec - G * e) - F * N;
    const Eigen::VectorXd u_d = ts.u_d.row(k).transpose();
    worst = std::max(worst, (predicted - u_d).cwiseAbs().maxCoeff() / (1.0 + u_d.cwiseAbs().maxCoeff()));
    ++checked;
  }
  CHECK(checked > ts.samples() / 2);
  CHECK(worst < 1e-9);
}

TEST_CASE("the max of V(0) over a sphere is exact: no sample exceeds it and its primal point attains it",
          "[analysis][region]") {
  Scenario s = testing::bantam();
  s.gust.enabled = false;  // with the gust the guard is reached by the gust alone
  const AttractionRegionAnalyzer an(s);
  const PointCertificate c = an.certificate(s.theta_hat);
  const RegionPoint p = an.prepare(s.theta_hat, Eigen::VectorXd::Constant(s.n(), 1.1 * c.beta_required));
  REQUIRE(p.status == RegionStatus::Certified);
  const double R_star = p.guard_radius;
  REQUIRE(R_star > 0.0);
  for (const double R : {R_star, 10.0 * R_star, 1e3 * R_star}) {
    const double exact = an.sphere_max(p.initial, R, RadiusMethod::SignPatterns);
    const double bound = an.sphere_max(p.initial, R, RadiusMethod::CauchySchwarz);
    CHECK(bound >= exact * (1.0 - 1e-14));
    double best = -1.0;
    for (std::uint64_t k = 0; k < 20000; ++k) {
      RandomStream stream(3, k);
      Eigen::VectorXd v(s.n());
      for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = stream.uniform_symmetric();
      const double value = p.initial.value(R * v.normalized());
      CHECK(value <= exact * (1.0 + 1e-12));
      best = std::max(best, value);
    }
    CHECK(best >= exact * (1.0 - 5e-3));
  }
  // The boundary point of the certified radius lies on the sphere and attains the level.
  REQUIRE(p.guard_radius_point.size() == s.n());
  CHECK(p.guard_radius_point.norm() == Approx(R_star).epsilon(1e-12));
  CHECK(p.initial.value(p.guard_radius_point) == Approx(p.guard_level).epsilon(1e-6));
  CHECK(p.initial.value(p.guard_radius_point) <= p.guard_level);
  // The Cauchy–Schwarz bound gives a smaller (still certified) radius.
  const double R_cs = an.radius_for_level(p.initial, p.guard_level, RadiusMethod::CauchySchwarz).first;
  CHECK(R_cs <= R_star);
  CHECK(R_cs > 0.5 * R_star);
}

TEST_CASE("every sampled initial error inside the certified radius converges without clipping", "[analysis][region]") {
  const ScalarCase c;
  const Configuration cfg = scalar_configuration(c);
  BasinOptions bo = basin_options(cfg.run);
  int runs = 0;
  for (const double k : {1.0, 3.0, 10.0}) {
    Scenario s = cfg.scenario;
    s.gains.k_s(0) = k;
    const AttractionRegionAnalyzer an(s);
    for (const auto& [lambda, rho] : {std::pair{1.0, 1.0}, std::pair{0.8, 1.1}, std::pair{1.25, 1.1}}) {
      const SjaParameters theta = point(s, lambda, rho);
      const RegionPoint p = an.prepare(theta, s.gains.beta);
      for (const LyapunovTest test : {LyapunovTest::Paper, LyapunovTest::W}) {
        const CertifiedSet cs = an.certified_set(p, s.gains.k_s, test);
        if (cs.status != RegionStatus::Certified) continue;
        const double R = cs.radius;
        std::vector<double> errors{0.999 * R, -0.999 * R};
        for (std::uint64_t j = 0; j < 4; ++j) errors.push_back(0.999 * R * RandomStream(11, j).uniform_symmetric());
        for (const double e0 : errors) {
          INFO("k_s = " << k << ", lambda = " << lambda << ", rho = " << rho << ", e(0) = " << e0 << ", R = " << R);
          const BasinRun run = simulate_initial_error(s, theta, Eigen::VectorXd::Constant(1, e0), bo, bo.simulation.step);
          CHECK(run.simulation.status == SimulationStatus::Completed);
          CHECK(run.simulation.summary.clipped_time == 0.0);
          CHECK(run.converged);
          ++runs;
        }
      }
    }
  }
  CHECK(runs >= 60);  // (46) fails at k_s = 1 for some points; W certifies all of them
}

TEST_CASE("the box samples are the vertices and seeded uniform points", "[analysis][region]") {
  const Scenario s = scalar_configuration(ScalarCase{}).scenario;
  const BoxSamples a = sample_parameter_box(s, 5, 9), b = sample_parameter_box(s, 5, 9);
  REQUIRE(a.vertices == 4);  // θ1 and θ2 of one array
  REQUIRE(a.points.size() == 9);
  for (std::size_t k = 0; k < a.points.size(); ++k) CHECK(a.points[k].theta1 == b.points[k].theta1);
  for (const SjaParameters& p : a.points) {
    const double r1 = p.theta1(0) / s.theta_hat.theta1(0), r2 = p.theta2(0) / s.theta_hat.theta2(0);
    CHECK(r1 >= 0.75 - 1e-15);
    CHECK(r1 <= 1.25 + 1e-15);
    CHECK(r2 >= 0.9 - 1e-15);
    CHECK(r2 <= 1.1 + 1e-15);
  }
}

TEST_CASE("[region] settings are read, validated with the key named, and written back", "[analysis][region][config]") {
  const std::string base(preset_text("bantam"));
  const Configuration c =
      parse_configuration(base + "\n[region]\nrho_f = [0.0, 0.5, 2.0]\ndirections = 8\nmax_run_steps = 1000\n", "r.toml");
  CHECK(c.run.region.rho_f == std::vector<double>{0.0, 0.5, 2.0});
  CHECK(c.run.region.directions == 8);
  CHECK(c.run.region.max_run_steps == 1000);
  const Configuration back = parse_configuration(configuration_to_toml(c), "back.toml");
  CHECK(back.run.region.rho_f == c.run.region.rho_f);
  CHECK(back.run.region.directions == 8);
  CHECK(back.run.region.seed == c.run.region.seed);
  CHECK(back.run.region.box_samples == c.run.region.box_samples);
  try {
    parse_configuration(base + "\n[region]\nrho_f = [0.0, -1.0]\n", "bad.toml");
    FAIL("a negative rho_f coefficient was accepted");
  } catch (const InputError& e) {
    const std::string msg = e.what();
    CHECK(msg.find("bad.toml") != std::string::npos);
    CHECK(msg.find("region.rho_f[1]") != std::string::npos);
  }
}

TEST_CASE("bantam without the gust: initial errors inside the certified radius do not clip and converge",
          "[analysis][region]") {
  Configuration c = load_preset_configuration("bantam");
  Scenario s = c.scenario;
  s.gust.enabled = false;
  const AttractionRegionAnalyzer an(s);
  const double beta = 1.1 * an.certificate(s.theta_hat).beta_required;
  s.gains.beta.setConstant(beta);
  s.gains.k_s *= 1e5;  // above the W threshold of this point, below that of (46)
  const RegionPoint p = an.prepare(s.theta_hat, s.gains.beta);
  const CertifiedSet cs = an.certified_set(p, s.gains.k_s, LyapunovTest::W);
  REQUIRE(cs.status == RegionStatus::Certified);
  BasinOptions o = basin_options(c.run);
  o.simulation.horizon = 4.0;
  o.max_run_steps = 10'000'000;
  const StableStep step = stable_rk4_step(s, s.theta_hat, o.simulation.step, o.stability_safety);
  const Eigen::MatrixXd D = basin_directions(s.n(), 3, 1);
  std::vector<Eigen::VectorXd> errors{cs.boundary_point.normalized(), D.col(0), D.col(2)};
  for (const Eigen::VectorXd& d : errors) {
    const BasinRun run = simulate_initial_error(s, s.theta_hat, 0.999 * cs.radius * d, o, step.step);
    CHECK(run.simulation.status == SimulationStatus::Completed);
    CHECK(run.simulation.summary.clipped_time == 0.0);
    CHECK(run.converged);
  }
}
