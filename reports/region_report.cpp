#include "reports/region_report.hpp"

#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "model/enum_names.hpp"
#include "reports/json_util.hpp"
#include "reports/number_format.hpp"
#include "reports/plot.hpp"
#include "reports/state_order_report.hpp"

namespace sjacert {

namespace {

std::string vec(const Eigen::VectorXd& v) {
  std::vector<std::string> parts;
  for (Eigen::Index i = 0; i < v.size(); ++i) parts.push_back(format_number(v(i), 4, kCellNonFinite));
  return fmt::format("[{}]", fmt::join(parts, ", "));
}

nlohmann::json optional_number(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

std::string certified_guarantee(const RegionSweepResult& r) {
  return fmt::format(
      "certified: the Lyapunov argument (34)-(47) with the guard (6); the radius is exact for V(0) over the ball "
      "({}), c_guard uses a rigorous bound of the reference/gust/offset signal; beta_required (33) rests on proven "
      "bounds of zeta in time ({} samples, a rigorous interpolation bound and tail)",
      r.radius_method == RadiusMethod::SignPatterns ? "2^n sign patterns x trust-region dual, bisection 1e-10"
                                                     : "Cauchy-Schwarz bound of the |e|_1 term, bisection 1e-10",
      r.time_samples);
}

std::string box_guarantee(const RegionSweepResult& r) {
  if (r.box_vertices == 0 && r.box_uniform > 0)
    return fmt::format("sampled ({} uniform points of the uncertainty box, seed {}, and NO vertex: more than 16 "
                       "parameters vary, so its 2^k vertices are too many to enumerate); not a bound over the box",
                       r.box_uniform, r.seed);
  return fmt::format("sampled ({} vertices and {} uniform points of the uncertainty box, seed {}); not a bound over the box",
                     r.box_vertices, r.box_uniform, r.seed);
}

std::string basin_guarantee(const RegionSweepResult& r) {
  const BasinOptions& b = r.basin_options;
  return fmt::format(
      "sampled ({} directions: the +-axes, then random unit vectors from seed {}; bisection to relative {:g}; "
      "converged = the run completes and max ||e|| over the last {:g} % of the {:g} s horizon is below {:g}; search "
      "limit {:g})",
      b.directions, b.seed, b.relative_tolerance, 100.0 * b.criterion.tail_fraction, b.simulation.horizon,
      b.criterion.tolerance, b.max_radius) +
         (r.sampled_controller ? "; of the continuous controller: controller.sample_period and delay do not enter" : "");
}

nlohmann::json set_json(const CertifiedSet& c) {
  nlohmann::json j;
  j["test"] = c.test;
  j["status"] = c.status;
  j["message"] = c.message;
  j["method"] = c.method;
  j["rho2"] = number_or_null(c.rho2);
  j["test_margin"] = number_or_null(c.test_margin);
  j["guard_level"] = number_or_null(c.guard_level);
  j["lyapunov_level"] = number_or_null(c.lyapunov_level);
  j["lyapunov_level_infinite"] = std::isinf(c.lyapunov_level);
  j["lyapunov_radius"] = number_or_null(c.lyapunov_radius);
  j["standard_radius"] = number_or_null(c.standard_radius);
  j["level"] = number_or_null(c.level);
  j["binding"] = c.binding;
  j["radius"] = number_or_null(c.radius);
  j["boundary_point"] = c.boundary_point.size() ? to_json(c.boundary_point) : nlohmann::json(nullptr);
  return j;
}

nlohmann::json box_json(const BoxRegionResult& b) {
  return {{"test", b.test},
          {"status", b.status},
          {"radius", number_or_null(b.radius)},
          {"worst_index", b.worst_index},
          {"points", b.points},
          {"certified_points", b.certified_points},
          {"message", b.message}};
}

nlohmann::json basin_json(const BasinResult& b) {
  nlohmann::json dirs = nlohmann::json::array();
  for (const BasinDirection& d : b.directions)
    dirs.push_back({{"direction", to_json(d.direction)},
                    {"radius", d.radius},
                    {"failing", number_or_null(d.failing)},
                    {"status", d.status},
                    {"simulations", d.simulations},
                    {"step", d.step},
                    {"step_halvings", d.step_halvings},
                    {"confirmed_half_step", d.confirmed}});
  return dirs;
}

/// The reason column: the radius, or why there is none.
std::string radius_cell(const CertifiedSet& c) {
  return c.status == RegionStatus::Certified ? format_number(c.radius, 4, kCellNonFinite) : std::string(to_string(c.status));
}

std::string basin_cell(const std::optional<BasinResult>& b) {
  if (!b) return "skipped";
  if (b->status == BasinStatus::NotSimulated) return "stiff";
  const std::string mark =
      std::string(b->unconfirmed > 0 ? "*" : "") + (b->step.method == Integrator::Exponential ? "e" : "");
  if (b->status == BasinStatus::OriginFails) return "0 (origin)" + mark;
  return (b->min_beyond_limit ? ">=" : "") + format_number(b->min_radius, 4, kCellNonFinite) + mark;
}

}  // namespace

nlohmann::json region_json(const Scenario& s, const RegionSweepResult& r) {
  nlohmann::json j;
  j["scenario"] = s.name;
  j["status"] = r.status;
  j["message"] = r.message;
  j["k_s0"] = to_json(r.k_s0);
  j["axis"] = r.axis ? nlohmann::json(*r.axis + 1) : nlohmann::json(nullptr);
  add_state_order(j, s);
  j["theta_star"] = {{"theta1", to_json(r.theta.theta1)},
                     {"theta2", to_json(r.theta.theta2)},
                     {"lambda", to_json(Eigen::VectorXd(r.theta.theta1.cwiseQuotient(s.theta_hat.theta1)))}};
  j["beta"] = to_json(r.beta);
  j["beta_source"] = r.beta_source;
  j["beta_margin"] = r.beta_source == BetaSource::Margin ? nlohmann::json(r.beta_margin) : nlohmann::json(nullptr);
  j["beta_note"] = r.beta_source == BetaSource::Margin
                       ? fmt::format("beta_ii = {:g} * beta_required at the analysis point: not the paper's beta",
                                     r.beta_margin)
                       : std::string("the configured gains.beta");
  j["beta_required"] = number_or_null(r.beta_required);
  j["beta_required_box_max"] = number_or_null(r.beta_required_box_max);
  j["rho_f"] = r.rho_f;
  const RegionPoint& p = r.point;
  nlohmann::json point;
  point["status"] = p.status;
  point["message"] = p.message;
  point["epsilon"] = number_or_null(p.certificate.epsilon);
  point["Q"] = number_or_null(p.certificate.Q);
  point["zeta_Nd1"] = number_or_null(p.certificate.zeta_Nd1);
  point["zeta_dNd1"] = number_or_null(p.certificate.zeta_Nd1_dot);
  point["guard_level"] = number_or_null(p.guard_level);
  point["guard_array"] = p.guard_array >= 0 ? nlohmann::json(p.guard_array + 1) : nlohmann::json(nullptr);
  if (p.guard.status == GuardBoundStatus::Bounded) {
    point["guard"] = {{"status", p.guard.status},
                      {"ceiling", to_json(p.guard.ceiling)},
                      {"signal_bound", to_json(p.guard.signal)},
                      {"signal_constant", to_json(p.guard.signal_constant)},
                      {"signal_periodic", to_json(p.guard.signal_periodic)},
                      {"signal_transient", to_json(p.guard.signal_transient)},
                      {"signal_gust", to_json(p.guard.signal_gust)},
                      {"headroom", p.guard.headroom},
                      {"guarantee", "rigorous upper bound (sum of the exact suprema of the parts; Lyapunov bound of "
                                    "the reference transient)"}};
  } else {
    point["guard"] = {{"status", p.guard.status}, {"message", p.guard.message}};
  }
  if (p.certificate.status == PointCertificateStatus::Decomposed)
    point["origin_level"] = p.initial.c0;
  j["point"] = point;

  nlohmann::json points = nlohmann::json::array();
  for (const RegionScalePoint& sp : r.points) {
    nlohmann::json v;
    v["scale"] = sp.scale;
    v["ks"] = to_json(sp.k_s);
    v["beta"] = to_json(r.beta);
    const bool ok = sp.point_paper.status == RegionStatus::Certified;
    const bool okW = sp.point_W.status == RegionStatus::Certified;
    v["certified_radius"] = ok ? nlohmann::json(sp.point_paper.radius) : nlohmann::json(nullptr);
    v["certified_radius_W"] = okW ? nlohmann::json(sp.point_W.radius) : nlohmann::json(nullptr);
    v["binding"] = sp.point_paper.binding;
    v["binding_W"] = sp.point_W.binding;
    v["reason"] = ok ? nlohmann::json(nullptr) : nlohmann::json(sp.point_paper.message);
    v["reason_W"] = okW ? nlohmann::json(nullptr) : nlohmann::json(sp.point_W.message);
    v["certified"] = {{"paper", set_json(sp.point_paper)}, {"W", set_json(sp.point_W)}};
    v["box"] = {{"paper", box_json(sp.box_paper)},
                {"W", box_json(sp.box_W)},
                {"worst_index", sp.worst_index},
                {"worst_point", {{"theta1", to_json(sp.worst_theta.theta1)}, {"theta2", to_json(sp.worst_theta.theta2)}}}};
    const bool simulated = sp.basin && sp.basin->status != BasinStatus::NotSimulated;
    v["basin"] = sp.basin ? basin_json(*sp.basin) : nlohmann::json::array();
    v["basin_min"] = simulated ? number_or_null(sp.basin->min_radius) : nlohmann::json(nullptr);
    v["basin_min_beyond_limit"] = simulated && sp.basin->min_beyond_limit;
    v["basin_status"] = sp.basin ? nlohmann::json(sp.basin->status) : nlohmann::json(nullptr);
    v["basin_unconfirmed"] = sp.basin ? nlohmann::json(sp.basin->unconfirmed) : nlohmann::json(nullptr);
    v["basin_message"] = sp.basin ? nlohmann::json(sp.basin->message) : nlohmann::json("basins skipped");
    const bool simulated_worst = sp.basin_worst && sp.basin_worst->status != BasinStatus::NotSimulated;
    v["basin_worst"] = sp.basin_worst ? basin_json(*sp.basin_worst) : nlohmann::json::array();
    v["basin_worst_min"] = simulated_worst ? number_or_null(sp.basin_worst->min_radius) : nlohmann::json(nullptr);
    v["basin_worst_message"] = sp.basin_worst ? nlohmann::json(sp.basin_worst->message) : nlohmann::json("basins skipped");
    v["basin_worst_integrator"] = sp.basin_worst ? nlohmann::json(sp.basin_worst->step.method) : nlohmann::json(nullptr);
    v["reference_integrator"] = sp.reference ? nlohmann::json(sp.reference->method) : nlohmann::json(nullptr);
    if (sp.basin) {
      v["basin_step"] = sp.basin->step.step;
      v["basin_integrator"] = sp.basin->step.method;
      v["spectral_radius"] = sp.basin->step.spectral_radius;
    }
    auto optional_ratio = [](const std::optional<double>& x) { return x ? number_or_null(*x) : nlohmann::json(nullptr); };
    v["conservatism_paper"] = optional_ratio(sp.conservatism_paper);
    v["conservatism_W"] = optional_ratio(sp.conservatism_W);
    v["conservatism_lower_bound"] = sp.conservatism_lower_bound;
    if (sp.guard_clip) {
      nlohmann::json dirs = nlohmann::json::array();
      for (const GuardClipDirection& d : sp.guard_clip->directions)
        dirs.push_back({{"radius", number_or_null(d.radius)}, {"below", d.below}, {"simulations", d.simulations}});
      v["guard_clip"] = {{"min_radius", number_or_null(sp.guard_clip->min_radius)},
                         {"none_up_to_limit", std::isinf(sp.guard_clip->min_radius)},
                         {"min_direction", sp.guard_clip->min_direction},
                         {"directions", dirs},
                         {"message", sp.guard_clip->message},
                         {"guarantee", "simulated (sampled directions, bisected)"}};
    } else {
      v["guard_clip"] = nullptr;
    }
    v["peak_u"] = sp.reference ? nlohmann::json(sp.reference->peak_u) : nlohmann::json(nullptr);
    v["clipped_time"] = sp.reference ? nlohmann::json(sp.reference->clipped_time) : nlohmann::json(nullptr);
    v["reference_status"] = sp.reference ? nlohmann::json(sp.reference->status) : nlohmann::json(nullptr);
    v["reference_converged"] = sp.reference ? nlohmann::json(sp.reference->converged) : nlohmann::json(nullptr);
    points.push_back(v);
  }
  j["points"] = points;
  j["best_scale"] = optional_number(r.best_scale);
  j["best_basin_min"] = r.best_scale ? nlohmann::json(r.best_basin_min) : nlohmann::json(nullptr);
  j["best_basin_min_beyond_limit"] = r.best_beyond_limit;
  j["first_certified_scale"] = optional_number(r.first_certified_scale);
  j["first_certified_scale_W"] = optional_number(r.first_certified_scale_W);
  j["first_certified_scale_box"] = optional_number(r.first_certified_scale_box);
  j["first_certified_scale_box_W"] = optional_number(r.first_certified_scale_box_W);
  auto threshold = [](const ScaleThreshold& t) {
    return nlohmann::json{{"available", t.available},
                          {"none", t.none},
                          {"lower", t.available && !t.none ? number_or_null(t.lower) : nlohmann::json(nullptr)},
                          {"upper", t.available && !t.none ? number_or_null(t.upper) : nlohmann::json(nullptr)},
                          {"upper_infinite", t.available && !t.none && std::isinf(t.upper)},
                          {"message", t.message},
                          {"guarantee", "exact (the test margin is concave in c; ends bisected to relative 1e-10)"}};
  };
  j["thresholds"] = {{"paper", threshold(r.threshold_paper)}, {"W", threshold(r.threshold_W)}};
  j["guarantees"] = {{"certified_radius", certified_guarantee(r)},
                     {"box", box_guarantee(r)},
                     {"basin", basin_guarantee(r)},
                     {"peak_u", "simulated (the scenario's own x0 at the analysis point, one run per scale)"}};
  j["sampling"] = r.sampling_message;
  j["seed"] = r.seed;
  j["threads"] = r.threads_used;
  return j;
}

std::string region_text(const Scenario& s, const RegionSweepResult& r) {
  std::string out = fmt::format("Attraction region of '{}' versus k_s = c * k_s0{}, k_s0 = {}\n", s.name,
                                r.axis ? fmt::format(" (entry {} only)", *r.axis + 1) : std::string(), vec(r.k_s0));
  const Eigen::VectorXd lambda = r.theta.theta1.cwiseQuotient(s.theta_hat.theta1);
  out += fmt::format("analysis point: theta1*/theta1_hat = {}, theta2*/theta2_hat = {}\n", vec(lambda),
                     vec(Eigen::VectorXd(r.theta.theta2.cwiseQuotient(s.theta_hat.theta2))));
  out += state_order_line(s);
  if (r.beta_source == BetaSource::Margin)
    out += fmt::format("beta = diag{} = {:g} * beta_required ({}) at the analysis point: NOT the paper's beta\n",
                       vec(r.beta), r.beta_margin, format_number(r.beta_required, 4, kCellNonFinite));
  else
    out += fmt::format("beta = diag{} (configured); beta_required (33) at the analysis point = {}\n", vec(r.beta),
                       format_number(r.beta_required, 4, kCellNonFinite));
  out += fmt::format("box: beta_required up to {} over the sampled box points (the same beta is used there)\n",
                     format_number(r.beta_required_box_max, 4, kCellNonFinite));
  if (r.box_vertices == 0 && r.box_uniform > 0)
    out += fmt::format("box points: {} uniform points and NO vertex (more than 16 parameters vary: 2^k vertices are too "
                       "many to enumerate)\n",
                       r.box_uniform);
  const RegionPoint& p = r.point;
  out += fmt::format("k_s-independent part at the point: {}\n", p.message);
  bool rho = false;
  for (double c : r.rho_f) rho = rho || c > 0.0;
  if (rho)
    out += fmt::format("rho_f = {} in ||z||: the Lyapunov argument holds only on ||z|| < s* (48), which grows with k_s\n",
                       fmt::join(r.rho_f, ", "));
  else
    out += "rho_f = 0 (the paper's time-only disturbance): V' <= 0 for every z once (46) or W > 0 holds, so the guard "
           "(6) is the only limit\n";
  out += "\n";
  out += fmt::format("{:>10}  {:>12} {:>12} {:>9}  {:>14} {:>14}  {:>11} {:>11} {:>10}  {:>8} {:>8} {:>10}\n", "c", "R (46)",
                     "R (W)", "binding", "box R (46)", "box R (W)", "basin min", "basin worst", "basin/R", "peak|u|",
                     "clip s", "clip r");
  for (const RegionScalePoint& sp : r.points) {
    const CertifiedSet& best = sp.point_W.status == RegionStatus::Certified ? sp.point_W : sp.point_paper;
    const std::string box46 = sp.box_paper.status == RegionStatus::Certified ? format_number(sp.box_paper.radius, 4, kCellNonFinite)
                                                                              : std::string(to_string(sp.box_paper.status));
    const std::string boxW =
        sp.box_W.status == RegionStatus::Certified ? format_number(sp.box_W.radius, 4, kCellNonFinite) : std::string(to_string(sp.box_W.status));
    const std::optional<double>& ratio = sp.conservatism_W ? sp.conservatism_W : sp.conservatism_paper;
    const std::string ratio_cell = ratio ? (sp.conservatism_lower_bound ? ">=" : "") + format_number(*ratio, 3, kCellNonFinite) : "-";
    const std::string clip_r = !sp.guard_clip                          ? "-"
                               : std::isinf(sp.guard_clip->min_radius) ? ">" + format_number(r.basin_options.max_radius, 4, kCellNonFinite)
                                                                       : format_number(sp.guard_clip->min_radius, 4, kCellNonFinite);
    out += fmt::format("{:>10}  {:>12} {:>12} {:>9}  {:>14} {:>14}  {:>11} {:>11} {:>10}  {:>8} {:>8} {:>10}\n",
                       format_number(sp.scale, 4, kCellNonFinite), radius_cell(sp.point_paper), radius_cell(sp.point_W),
                       best.status == RegionStatus::Certified ? std::string(to_string(best.binding)) : "-", box46, boxW,
                       basin_cell(sp.basin), basin_cell(sp.basin_worst), ratio_cell,
                       sp.reference ? format_number(sp.reference->peak_u, 4, kCellNonFinite) : "-",
                       sp.reference ? format_number(sp.reference->clipped_time, 3, kCellNonFinite) : "-", clip_r);
  }
  out += "\n";
  auto first = [](const std::optional<double>& c) { return c ? format_number(*c, 4, kCellNonFinite) : std::string("none"); };
  auto window = [](const ScaleThreshold& t) {
    if (!t.available) return t.message;
    if (t.none) return std::string("no scaling passes");
    return fmt::format("passes for c in ({}, {})", format_number(t.lower, 6, kCellNonFinite), format_number(t.upper, 6, kCellNonFinite));
  };
  out += fmt::format("first certified scale on the grid: (46) {}, W {}; over the box (sampled): (46) {}, W {}\n",
                     first(r.first_certified_scale), first(r.first_certified_scale_W),
                     first(r.first_certified_scale_box), first(r.first_certified_scale_box_W));
  out += fmt::format("exact scaling window at the point (the test alone): (46) {}; W {}\n", window(r.threshold_paper),
                     window(r.threshold_W));
  if (r.best_scale)
    out += fmt::format("largest basin minimum at the analysis point: {}{} at c = {}\n",
                       r.best_beyond_limit ? ">= " : "", format_number(r.best_basin_min, 4, kCellNonFinite), format_number(*r.best_scale, 4, kCellNonFinite));
  out += "\nguarantees:\n";
  out += "  R (46), R (W): " + certified_guarantee(r) + "\n";
  out += "  box R: " + box_guarantee(r) + "\n";
  out += "  basin: " + basin_guarantee(r) + "; 'e' = integrated with the exponential integrator (the stable RK4 "
         "step needs more than region.max_run_steps steps per run); 'stiff' = not simulated, even the exponential "
         "integrator at simulation.step needs more than region.max_run_steps steps per run; '*' = some failing end "
         "could not be re-run with half the step within that budget (its boundary may be the step's, e.g. the "
         "chattering of a large beta)\n";
  out += "  clip r: the smallest ||e(0)|| at which the guard (6) clips in simulation, over the basin's directions "
         "(the simulated counterpart of the guard limit of the certified radius; sampled)\n";
  out += "  basin/R: basin min / certified radius at the analysis point (of W, else of (46)): how conservative "
         "the certificate is (sampled)\n";
  out += "  binding: the limit that sets the level of the W set (of the (46) set when only that one is certified)\n";
  out += "  peak|u|, clip s: the scenario's own run at the analysis point (simulated)\n";
  out += fmt::format("verdict: {}\n", r.message);
  return out;
}

std::string region_csv(const RegionSweepResult& r) {
  std::string out =
      "scale,certified_radius,certified_radius_W,status,status_W,binding,binding_W,box_radius,box_radius_W,"
      "basin_min,basin_worst_min,peak_u,clipped_time\n";
  auto b = [](const std::optional<BasinResult>& x) {
    return x && x->status != BasinStatus::NotSimulated ? format_shortest(x->min_radius, kCellNonFinite) : std::string();
  };
  for (const RegionScalePoint& sp : r.points) {
    auto rad = [](const CertifiedSet& c) { return c.status == RegionStatus::Certified ? format_shortest(c.radius, kCellNonFinite) : std::string(); };
    auto box = [](const BoxRegionResult& c) { return c.status == RegionStatus::Certified ? format_shortest(c.radius, kCellNonFinite) : std::string(); };
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", sp.scale, rad(sp.point_paper), rad(sp.point_W),
                       to_string(sp.point_paper.status), to_string(sp.point_W.status), to_string(sp.point_paper.binding),
                       to_string(sp.point_W.binding), box(sp.box_paper), box(sp.box_W), b(sp.basin), b(sp.basin_worst),
                       sp.reference ? format_shortest(sp.reference->peak_u, kCellNonFinite) : std::string(),
                       sp.reference ? format_shortest(sp.reference->clipped_time, kCellNonFinite) : std::string());
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> region_figures(const Scenario& s, const RegionSweepResult& r) {
  std::vector<PlotMarker> markers;
  auto mark = [&](const ScaleThreshold& t, const std::optional<double>& grid, const char* name) {
    if (t.available && !t.none) markers.push_back({t.lower, fmt::format("{} from c = {:.4g} (exact)", name, t.lower)});
    else if (grid) markers.push_back({*grid, fmt::format("{} from c = {:.4g} (grid)", name, *grid)});
  };
  mark(r.threshold_paper, r.first_certified_scale, "(46)");
  mark(r.threshold_W, r.first_certified_scale_W, "W");
  auto series = [&](const std::string& label, auto get, bool dashed, bool points) {
    PlotSeries ps;
    ps.label = label;
    ps.dashed = dashed;
    ps.points = points;
    for (const RegionScalePoint& sp : r.points) {
      const double v = get(sp);
      if (std::isfinite(v) && v > 0.0) {
        ps.x.push_back(sp.scale);
        ps.y.push_back(v);
      }
    }
    return ps;
  };
  auto certified = [](const CertifiedSet& c) {
    return c.status == RegionStatus::Certified ? c.radius : std::numeric_limits<double>::quiet_NaN();
  };
  auto boxed = [](const BoxRegionResult& c) {
    return c.status == RegionStatus::Certified ? c.radius : std::numeric_limits<double>::quiet_NaN();
  };
  auto basin = [](const std::optional<BasinResult>& b) {
    return b && b->status == BasinStatus::Found ? b->min_radius : std::numeric_limits<double>::quiet_NaN();
  };
  std::vector<std::pair<std::string, std::string>> figs;
  {
    PlotSpec p;
    p.title = fmt::format("Attraction region of '{}' versus c (k_s = c k_s0)", s.name);
    p.x_label = "scale c";
    p.y_label = fmt::format("radius of ||e(0)|| [{}]", s.state_units);
    p.log_x = p.log_y = true;
    p.series.push_back(series("certified (46)", [&](const RegionScalePoint& sp) { return certified(sp.point_paper); }, false, true));
    p.series.push_back(series("certified (W)", [&](const RegionScalePoint& sp) { return certified(sp.point_W); }, true, false));
    p.series.push_back(series("certified over box (W, sampled)", [&](const RegionScalePoint& sp) { return boxed(sp.box_W); }, true, true));
    p.series.push_back(series("basin min (simulated)", [&](const RegionScalePoint& sp) { return basin(sp.basin); }, false, false));
    p.series.push_back(series("basin min at box worst", [&](const RegionScalePoint& sp) { return basin(sp.basin_worst); }, true, false));
    p.series.push_back(series("guard first clips (simulated)", [&](const RegionScalePoint& sp) {
      return sp.guard_clip ? sp.guard_clip->min_radius : std::numeric_limits<double>::quiet_NaN();
    }, true, true));
    // Only the series with a point get a legend entry; the x axis spans the whole grid.
    std::erase_if(p.series, [](const PlotSeries& ps) { return ps.x.empty(); });
    if (!r.points.empty()) p.x_range = std::pair{r.points.front().scale, r.points.back().scale};
    p.markers = markers;
    figs.emplace_back("region_radius.svg", render_svg(p));
  }
  {
    PlotSpec p;
    p.title = "Basin radius per direction at the analysis point (simulated)";
    p.x_label = "scale c";
    p.y_label = fmt::format("radius along the direction [{}]", s.state_units);
    p.log_x = p.log_y = true;
    const int D = r.points.empty() || !r.points.front().basin ? 0 : r.basin_options.directions;
    for (int d = 0; d < D; ++d) {
      PlotSeries ps = series(d < 2 * s.n() ? fmt::format("{}e{}", d % 2 == 0 ? "+" : "-", d / 2 + 1) : std::string(),
                             [&](const RegionScalePoint& sp) {
                               return sp.basin && sp.basin->status == BasinStatus::Found &&
                                              d < static_cast<int>(sp.basin->directions.size())
                                          ? sp.basin->directions[static_cast<std::size_t>(d)].radius
                                          : std::numeric_limits<double>::quiet_NaN();
                             },
                             d >= 2 * s.n(), false);
      p.series.push_back(std::move(ps));
    }
    p.series.push_back(series("minimum", [&](const RegionScalePoint& sp) { return basin(sp.basin); }, false, true));
    p.legend_bottom = true;
    p.markers = markers;
    figs.emplace_back("region_basin.svg", render_svg(p));
  }
  return figs;
}

SampledFields region_sampled_fields() {
  return {false,
          {"beta", "beta_required", "beta_required_box_max", "zeta_Nd1", "zeta_dNd1", "guard_level", "guard",
           "origin_level", "certified_radius", "certified_radius_W", "radius", "level", "lyapunov_level",
           "lyapunov_radius", "standard_radius", "boundary_point", "box", "basin", "basin_min", "basin_worst",
           "basin_worst_min", "best_basin_min", "peak_u", "clipped_time"},
          {}};
}

}  // namespace sjacert
