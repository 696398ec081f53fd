#include "reports/certificate.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <regex>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "model/input_error.hpp"
#include "model/scenario_io.hpp"
#include "analysis/review/bottom_line.hpp"
#include "reports/certification_report.hpp"
#include "reports/envelope_report.hpp"
#include "reports/gain_optimization_report.hpp"
#include "reports/json_util.hpp"
#include "reports/region_report.hpp"
#include "model/sha256.hpp"
#include "reports/simulation_report.hpp"
#include "reports/version.hpp"

namespace sjacert {

namespace {

using nlohmann::json;

json not_run(ReviewStage stage, const std::set<ReviewStage>& skipped) {
  if (!review_stage_available(stage))
    return {{"status", "not_available"}, {"message", "not available in this build of sjacert"}};
  return {{"status", "not_run"},
          {"message", skipped.count(stage) ? "not run (skipped on request)" : "not run"}};
}

json step_json(const StepStabilityResult& s) {
  return {{"status", s.status},
          {"message", s.message},
          {"step", s.step},
          {"max_stable_step", number_or_null(s.max_stable_step)},
          {"spectral_radius", number_or_null(s.spectral_radius)},
          {"worst_lambda", to_json(s.worst_lambda)},
          {"points", s.points},
          {"growing_modes", s.growing_modes},
          {"guarantee", "exact eigenvalue test of the linear part (a necessary condition for the nonlinear loop)"}};
}

json verdict_json(const ConditionVerdict& v) {
  return {{"condition", v.condition},
          {"title", v.title},
          {"equation", v.equation},
          {"status", v.status},
          {"guarantee", v.guarantee},
          {"guarantee_text", v.guarantee_text},
          {"value_name", v.value_name},
          {"value", number_or_null(v.value)},
          {"value_text", v.value_text},
          {"message", v.message}};
}

/// The command that runs the review's region stage alone on the same configuration.
std::string region_command(const ReviewPlan& p) {
  return fmt::format("sjacert region --ks-scale {:g}:{:g}:{} --directions {}", p.region.scale_min, p.region.scale_max,
                     p.region.scale_steps, p.region.settings.directions);
}

/// The command that runs the review's optimization stage alone on the same configuration.
std::string optimization_command(const ReviewPlan& p) {
  const GainOptimizationOptions& o = p.optimization;
  // --seed only where the algorithm uses it (optimize refuses a seed that changes nothing).
  return fmt::format("sjacert optimize --budget {} --train-cases {} --validate-cases {} --algorithm {}+{}{}", o.budget,
                     o.problem.train_cases, o.problem.validate_cases, to_string(o.global), to_string(o.local),
                     uses_seed(o.global) ? fmt::format(" --seed {}", o.seed) : std::string());
}

json plan_json(const ReviewPlan& p) {
  return {{"depth", p.depth},
          {"box", {{"max_boxes", p.box.max_boxes},
                   {"epsilon_tolerance", p.box.epsilon_tolerance},
                   {"beta_relative_tolerance", p.box.beta_relative_tolerance}}},
          {"p_star", {{"tolerance", p.p_star.tolerance}, {"max_deviation", p.p_star.max_deviation},
                      {"max_boxes", p.p_star.max_boxes}}},
          {"envelope", {{"max_deviation", p.envelope.max_deviation},
                        {"steps", p.envelope.steps},
                        {"samples", p.envelope.samples},
                        {"seed", p.envelope.seed},
                        {"simulation_cases", p.envelope.simulate ? p.envelope.simulation_cases : 0}}},
          {"design", {{"orderings", p.design.orderings},
                      {"allocation", p.design.allocation},
                      {"global_max_evaluations", p.design.optimizer.global_max_evaluations},
                      {"local_max_evaluations", p.design.optimizer.local_max_evaluations},
                      {"validation_cases", p.design.validate ? p.design.validation_cases : 0},
                      {"seed", p.design.seed}}},
          {"monte_carlo", {{"cases", p.monte_carlo.settings.cases},
                           {"seed", p.monte_carlo.settings.seed},
                           {"tail_fraction", p.monte_carlo.settings.criterion.tail_fraction},
                           {"converged_tolerance", p.monte_carlo.settings.criterion.tolerance}}},
          {"failure_probability_confidence", p.failure.confidence},
          {"region", {{"scale_min", p.region.scale_min},
                      {"scale_max", p.region.scale_max},
                      {"scale_steps", p.region.scale_steps},
                      {"directions", p.region.settings.directions},
                      {"box_samples", p.region.settings.box_samples},
                      {"seed", p.region.settings.seed},
                      {"relative_tolerance", p.region.settings.relative_tolerance},
                      {"max_radius", p.region.settings.max_radius},
                      {"max_run_steps", p.region.settings.max_run_steps},
                      {"command", region_command(p)}}},
          {"optimization", {{"budget", p.optimization.budget},
                            {"algorithm", fmt::format("{}+{}", to_string(p.optimization.global),
                                                      to_string(p.optimization.local))},
                            {"seed", p.optimization.seed},
                            {"train_cases", p.optimization.problem.train_cases},
                            {"train_seed", p.optimization.problem.train_seed},
                            {"validate_cases", p.optimization.problem.validate_cases},
                            {"validate_seed", p.optimization.problem.validate_seed},
                            {"command", optimization_command(p)}}}};
}

// --- comparison ---------------------------------------------------------------------------

std::string shorten(const json& v) {
  std::string s = v.dump();
  if (s.size() > 120) s = s.substr(0, 117) + "...";
  return s;
}

std::string escape_pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

bool guarantee_is_sampled(const json& object) {
  if (!object.is_object()) return false;
  const auto g = object.find("guarantee");
  return g != object.end() && g->is_string() && g->get<std::string>().rfind("sampled", 0) == 0;
}

bool enters_sampled(const std::string& key, const json& child) {
  // Subtrees of sampled quantities (see the header): the Monte Carlo study and the other
  // simulations, the β bound (it rests on the ζ bounds) and the envelope's sampled fractions.
  static const std::set<std::string> kSampledKeys = {
      "monte_carlo", "simulation", "validation", "failure_probability", "sampled", "beta",
      "beta_corners", "beta_verified", "p_star_beta", "p_star_beta_detail", "p_star_certificate",
      "p_star_certificate_detail"};
  if (kSampledKeys.count(key)) return true;
  if (!child.is_object()) return false;
  if (guarantee_is_sampled(child)) return true;
  for (const char* k : {"quantity", "name"}) {
    const auto q = child.find(k);
    if (q != child.end() && q->is_string() && (q->get<std::string>() == "beta_required" || q->get<std::string>() == "beta"))
      return true;
  }
  return false;
}

/// Path-dependent sampled subtrees.  Optimization: every number there is a simulated cost or a
/// minimiser of one.  Region: the numbers that rest on ζ (β_required), on the rigorous signal
/// bound of the guard (the sine reference and the gust go through the C library), or on the
/// basin simulations; S, T, ε, ρ2, the (46) and W margins, the scales and the exact scaling
/// windows stay bit for bit.
bool enters_sampled_at(const std::string& pointer, const std::string& key) {
  static const std::set<std::string> kRegionSampledKeys = {
      "beta_required", "beta_required_box_max", "zeta_Nd1", "zeta_dNd1", "guard_level", "guard", "origin_level",
      "certified_radius", "certified_radius_W", "radius", "level", "lyapunov_level", "lyapunov_radius",
      "standard_radius", "boundary_point", "box", "basin", "basin_min", "basin_worst", "basin_worst_min",
      "best_basin_min", "peak_u", "clipped_time"};
  if (pointer.rfind("/results/optimization/", 0) == 0) return true;
  return pointer.rfind("/results/region/", 0) == 0 && kRegionSampledKeys.count(key) > 0;
}

struct Comparer {
  const VerificationOptions& options;
  VerificationResult& result;

  void differ(const std::string& pointer, FieldRule rule, const json* a, const json* b) {
    result.differences.push_back({pointer, rule, a ? shorten(*a) : "(missing)", b ? shorten(*b) : "(missing)"});
  }

  /// /environment: the values are the machine's, but the fields and their types are the
  /// certificate's.
  void same_shape(const std::string& pointer, const json& a, const json& b) {
    if (a.is_object() && b.is_object()) {
      std::set<std::string> keys;
      for (auto it = a.begin(); it != a.end(); ++it) keys.insert(it.key());
      for (auto it = b.begin(); it != b.end(); ++it) keys.insert(it.key());
      for (const std::string& k : keys) {
        const std::string child = pointer + "/" + escape_pointer_token(k);
        const auto ia = a.find(k), ib = b.find(k);
        if (ia == a.end() || ib == b.end())
          differ(child, FieldRule::Reported, ia == a.end() ? nullptr : &*ia, ib == b.end() ? nullptr : &*ib);
        else same_shape(child, *ia, *ib);
      }
      return;
    }
    if (a.is_array() && b.is_array()) {
      // Lengths may differ (argv); each entry has the type of the recomputed ones.
      if (b.empty() && !a.empty()) return differ(pointer, FieldRule::Reported, &a, &b);
      for (std::size_t i = 0; i < a.size(); ++i) same_shape(pointer + "/" + std::to_string(i), a[i], b[std::min(i, b.size() - 1)]);
      return;
    }
    ++result.reported_fields;
    const bool same_kind = (a.is_number() && b.is_number()) || (a.is_string() && b.is_string()) ||
                           (a.is_boolean() && b.is_boolean()) || (a.is_null() && b.is_null());
    if (!same_kind) differ(pointer, FieldRule::Reported, &a, &b);
  }

  void walk(const std::string& pointer, const json& a, const json& b, bool sampled) {
    if (pointer == "/environment") return same_shape(pointer, a, b);
    if (a.is_object() && b.is_object()) {
      std::set<std::string> keys;
      for (auto it = a.begin(); it != a.end(); ++it) keys.insert(it.key());
      for (auto it = b.begin(); it != b.end(); ++it) keys.insert(it.key());
      for (const std::string& k : keys) {
        const std::string child = pointer + "/" + escape_pointer_token(k);
        const auto ia = a.find(k), ib = b.find(k);
        if (ia == a.end() || ib == b.end()) {
          differ(child, FieldRule::Exact, ia == a.end() ? nullptr : &*ia, ib == b.end() ? nullptr : &*ib);
          continue;
        }
        walk(child, *ia, *ib, sampled || enters_sampled(k, *ia) || enters_sampled_at(child, k));
      }
      return;
    }
    if (a.is_array() && b.is_array()) {
      if (a.size() != b.size()) {
        differ(pointer, FieldRule::Exact, &a, &b);
        return;
      }
      for (std::size_t i = 0; i < a.size(); ++i)
        walk(pointer + "/" + std::to_string(i), a[i], b[i], sampled || enters_sampled("", a[i]));
      return;
    }
    const FieldRule rule = field_rule(pointer, sampled, a);
    if (rule == FieldRule::Tolerance) {
      ++result.tolerance_fields;
      if (!b.is_number()) return differ(pointer, rule, &a, &b);
      const double x = a.get<double>(), y = b.get<double>();
      if (!(x == y || std::abs(x - y) <= options.relative_tolerance * std::max(std::abs(x), std::abs(y))))
        differ(pointer, rule, &a, &b);
      return;
    }
    ++result.exact_fields;
    bool same = a.type() == b.type() && a == b;
    // JSON numbers parse to the same double they were written from (shortest round trip);
    // compare them as doubles so that 1 and 1.0 written by the same program agree.
    if (!same && a.is_number() && b.is_number()) same = a.get<double>() == b.get<double>();
    if (!same) differ(pointer, rule, &a, &b);
  }
};

}  // namespace

std::string compiler_description() {
#if defined(__clang__)
  return std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  return std::string("gcc ") + __VERSION__;
#else
  return "unknown compiler";
#endif
}

std::string shell_command(const std::vector<std::string>& argv) {
  std::string out;
  for (const std::string& a : argv) {
    if (!out.empty()) out += ' ';
    const bool plain = !a.empty() && std::all_of(a.begin(), a.end(), [](unsigned char c) {
      return std::isalnum(c) || std::string_view("-_./=:,+@%").find(static_cast<char>(c)) != std::string_view::npos;
    });
    if (plain) {
      out += a;
    } else {
      out += '\'';
      for (char c : a) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
      out += '\'';
    }
  }
  return out;
}

std::string review_scenario_toml(const Configuration& configuration) { return configuration_to_toml(configuration); }

std::string review_command(const std::string& source, ReviewDepth depth, const std::set<ReviewStage>& skipped) {
  std::vector<std::string> argv{"sjacert", "review"};
  for (std::size_t from = 0; from <= source.size();) {
    const std::size_t plus = std::min(source.find(" + ", from), source.size());
    const std::string part = source.substr(from, plus - from);
    if (part.rfind("preset:", 0) == 0) {
      argv.insert(argv.end(), {"--preset", part.substr(7)});
    } else if (!part.empty()) {
      argv.insert(argv.end(), {"--config", part == "<stdin>" ? "-" : part});
    }
    from = plus + 3;
  }
  if (depth == ReviewDepth::Quick) argv.push_back("--quick");
  if (!skipped.empty()) {
    std::string stages;
    for (ReviewStage st : skipped) {
      if (!stages.empty()) stages += ',';
      stages += to_string(st);
    }
    argv.insert(argv.end(), {"--skip", stages});
  }
  return shell_command(argv);
}

/// The arrays the scenario took from files, from the lines "# from FILE, array 'NAME' (sha256
/// HEX)" that the reader writes above each imported key: the same in a review and in the
/// --verify of its certificate, which reads the embedded scenario (values inline, these lines
/// kept; the scenario's SHA-256 covers them).
json imports_json(const Configuration& c) {
  json out = json::array();
  static const std::regex line(R"(# from (.*?)(?:, array '(.*)')? \(sha256 ([0-9a-f]{64})\))");
  for (const auto& [key, text] : c.comments) {
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) {
      std::smatch m;
      if (std::regex_match(l, m, line))
        out.push_back({{"key", key}, {"file", m[1].str()}, {"name", m[2].str()}, {"sha256", m[3].str()}});
    }
  }
  return out;
}

json bottom_line_json(const BottomLine& b) {
  const auto pair = [](int hold, int fail) { return json{{"hold", hold}, {"fail", fail}}; };
  json changes = json::array();
  for (const std::string& c : b.changes) changes.push_back(c);
  return {{"status", b.certified ? "CERTIFIED" : "NOT CERTIFIED"},
          {"certified", b.certified},
          {"decided", b.decided},
          {"binding", b.binding},
          {"line", b.line},
          {"changes", changes},
          {"counts", {{"proofs", pair(b.counts.proofs_hold, b.counts.proofs_fail)},
                      {"sampled", pair(b.counts.sampled_hold, b.counts.sampled_fail)},
                      {"optimized", pair(b.counts.optimized_hold, b.counts.optimized_fail)},
                      {"not_covered", b.counts.not_covered}}}};
}

json certificate_json(const ReviewResult& r, const ReviewProvenance& provenance) {
  const Scenario& s = r.configuration.scenario;
  const std::string toml = review_scenario_toml(r.configuration);
  const std::string sha = sha256_hex(toml);
  json summary = json::array();
  json counts = {{"holds", 0}, {"fails", 0}, {"not_covered", 0}};
  for (const ConditionVerdict& v : r.verdicts) {
    summary.push_back(verdict_json(v));
    counts[std::string(to_string(v.status))] = counts[std::string(to_string(v.status))].get<int>() + 1;
  }

  json results;
  const std::set<ReviewStage>& skipped = r.skipped;
  results["point"] = r.point ? certification_json(s, *r.point) : not_run(ReviewStage::Point, skipped);
  results["step_stability"] = r.step ? step_json(*r.step) : not_run(ReviewStage::StepCheck, skipped);
  if (r.box) {
    CertifyReport report;
    report.box = r.box->analysis;
    report.p_star = r.box->p_star;
    report.p_star_beta = r.box->p_star_beta;
    report.p_star_certificate = r.box->p_star_certificate;
    report.disturbance_samples = r.box->disturbance_samples;
    // The configured box, named as `sjacert certify` names it.
    report.box_source = !s.uncertainty.source.empty() ? s.uncertainty.source
                                                      : fmt::format("the [uncertainty] section of {}", s.source);
    results["box"] = certify_json(s, report);
  } else {
    results["box"] = not_run(ReviewStage::Box, skipped);
  }
  results["envelope"] = r.envelope ? envelope_json(s, *r.envelope) : not_run(ReviewStage::Envelope, skipped);
  results["design"] = r.design ? design_json(s, *r.design) : not_run(ReviewStage::Design, skipped);
  results["monte_carlo"] = r.monte_carlo ? monte_carlo_json(s, *r.monte_carlo) : not_run(ReviewStage::MonteCarlo, skipped);
  // The region and the optimization blocks are what `sjacert region --json` and `sjacert optimize
  // --json` print for the plan's settings (review.plan.region.command, .optimization.command).
  results["region"] = r.region ? region_json(s, *r.region) : not_run(ReviewStage::Region, skipped);
  results["optimization"] =
      r.optimization ? gain_optimization_json(s, *r.optimization) : not_run(ReviewStage::Optimization, skipped);
  // The execution (threads, processes) is the machine's, not the review's: it goes to the
  // environment block, which --verify reports without comparing.
  json stage_threads = json::object();
  for (const char* stage : {"envelope", "monte_carlo", "region"}) {
    json& block = results[stage];
    if (!block.is_object()) continue;
    if (block.contains("threads")) stage_threads[stage] = block["threads"];
    block.erase("threads");
    block.erase("processes");
  }
  // Identification needs measured data: the verdict says so and names where the configured box
  // came from.
  results["identification"] = {{"status", "not_run"}, {"message", "not run"}};
  for (const ConditionVerdict& v : r.verdicts)
    if (v.condition == ReviewCondition::Identification) results["identification"]["message"] = v.message;

  json run_times = json::object();
  for (const StageTiming& t : r.timings) run_times[std::string(to_string(t.stage))] = t.seconds;
  run_times["report"] = provenance.report_seconds;
  run_times["total"] = r.total_seconds + provenance.report_seconds;
  json seeds = {{"monte_carlo", r.plan.monte_carlo.settings.seed},
                {"envelope", r.plan.envelope.seed},
                {"design_validation", r.plan.design.seed},
                {"region", r.plan.region.settings.seed},
                {"optimization_search", r.plan.optimization.seed},
                {"optimization_training", r.plan.optimization.problem.train_seed},
                {"optimization_validation", r.plan.optimization.problem.validate_seed}};

  json notes = json::array();
  for (const std::string& n : certification_warnings(s)) notes.push_back(n);

  return {{"format", kCertificateFormat},
          {"format_version", kCertificateFormatVersion},
          {"verdict", bottom_line_json(bottom_line(r))},
          {"summary", summary},
          {"counts", counts},
          {"scenario", {{"name", s.name},
                        {"description", s.description},
                        {"source", s.source},
                        {"notes", notes},
                        {"imports", imports_json(r.configuration)},
                        {"sha256", sha},
                        {"toml", toml}}},
          {"review", {{"depth", r.plan.depth},
                      {"plan", plan_json(r.plan)},
                      {"skipped", [&] {
                         json a = json::array();
                         for (ReviewStage st : r.skipped) a.push_back(st);
                         return a;
                       }()}}},
          {"results", results},
          {"reproduction", {{"command", review_command(s.source, r.plan.depth, r.skipped)},
                            {"verify_command", "sjacert review --verify certificate.json"},
                            {"sjacert_version", kVersion},
                            {"git_commit", kGitCommit},
                            {"seeds", seeds},
                            {"scenario_sha256", sha}}},
          {"environment", {{"command_line", shell_command(provenance.argv)},
                           {"argv", provenance.argv},
                           {"compiler", compiler_description()},
                           {"date", provenance.date},
                           {"threads", r.threads},
                           {"processes", provenance.processes},
                           {"stage_threads", stage_threads},
                           {"run_times", run_times}}},
          {"verification", {{"exact", "every string, boolean, integer and null, every verdict and count, and every "
                                      "floating-point number not listed under 'tolerance', bit for bit"},
                            {"tolerance", fmt::format("relative {:g}: floating-point numbers of sampled quantities "
                                                      "(Monte Carlo, simulations, the zeta-based beta bound and what "
                                                      "depends on it, sampled fractions, the region's radii, guard "
                                                      "levels and basins, every number of the gain optimization)",
                                                      VerificationOptions{}.relative_tolerance)},
                            {"reported", "/environment (the command line as typed, compiler, date, threads, processes, "
                                         "run times): reported, not compared; only its fields and their types must be "
                                         "a certificate's"}}}};
}

namespace {
[[noreturn]] void bad_certificate(const std::string& source, const std::string& key, const std::string& what) {
  throw InputError(source + ": " + key, what);
}
}  // namespace

namespace {
/// A certificate nests about ten levels; the comparison walks it recursively, so a document
/// nested deeper than this is refused rather than walked.
constexpr int kMaxCertificateDepth = 64;

/// Whether `j` nests more than `limit` levels deep (it looks no deeper than that).
bool deeper_than(const json& j, int limit) {
  if (!j.is_structured()) return false;
  if (limit == 0) return true;
  for (const json& v : j)
    if (deeper_than(v, limit - 1)) return true;
  return false;
}
}  // namespace

CertificateInput read_certificate_input(const json& c, const std::string& source) {
  if (!c.is_object()) bad_certificate(source, "(document)", "not a JSON object");
  if (deeper_than(c, kMaxCertificateDepth))
    bad_certificate(source, "(document)", fmt::format("nested more than {} levels deep (not a certificate)",
                                                      kMaxCertificateDepth));
  if (!c.contains("format") || !c["format"].is_string() || c["format"].get<std::string>() != kCertificateFormat)
    bad_certificate(source, "format", fmt::format("expected \"{}\" (not a review certificate)", kCertificateFormat));
  if (!c.contains("format_version") || !c["format_version"].is_number_integer() ||
      c["format_version"].get<int>() != kCertificateFormatVersion)
    bad_certificate(source, "format_version", fmt::format("this sjacert reads version {}", kCertificateFormatVersion));
  CertificateInput in;
  const json* scenario = c.contains("scenario") && c["scenario"].is_object() ? &c["scenario"] : nullptr;
  if (!scenario || !scenario->contains("toml") || !(*scenario)["toml"].is_string())
    bad_certificate(source, "scenario.toml", "missing (the embedded scenario)");
  in.toml = (*scenario)["toml"].get<std::string>();
  if (scenario->contains("sha256") && (*scenario)["sha256"].is_string()) in.recorded_sha256 = (*scenario)["sha256"];
  if (scenario->contains("source") && (*scenario)["source"].is_string()) in.source = (*scenario)["source"];
  const json* review = c.contains("review") && c["review"].is_object() ? &c["review"] : nullptr;
  if (!review || !review->contains("depth") || !(*review)["depth"].is_string())
    bad_certificate(source, "review.depth", "missing");
  const auto depth = enum_from_string<ReviewDepth>((*review)["depth"].get<std::string>());
  if (!depth) bad_certificate(source, "review.depth", fmt::format("unknown value (expected {})", enum_choices<ReviewDepth>()));
  in.depth = *depth;
  if (review->contains("skipped")) {
    const json& skipped = (*review)["skipped"];
    if (!skipped.is_array()) bad_certificate(source, "review.skipped", "not an array of stage names");
    for (const json& name : skipped) {
      const auto stage = name.is_string() ? enum_from_string<ReviewStage>(name.get<std::string>()) : std::nullopt;
      if (!stage)
        bad_certificate(source, "review.skipped",
                        fmt::format("{} is not a stage (expected {})", name.dump(), enum_choices<ReviewStage>()));
      in.skipped.insert(*stage);
    }
  }
  if (c.contains("reproduction") && c["reproduction"].is_object() && c["reproduction"].contains("sjacert_version") &&
      c["reproduction"]["sjacert_version"].is_string())
    in.sjacert_version = c["reproduction"]["sjacert_version"];
  return in;
}

FieldRule field_rule(const std::string& pointer, bool in_sampled_context, const json& value) {
  if (pointer == "/environment" || pointer.rfind("/environment/", 0) == 0) return FieldRule::Reported;
  if (in_sampled_context && value.is_number_float()) return FieldRule::Tolerance;
  return FieldRule::Exact;
}

VerificationResult verify_certificate(const json& recorded, const json& recomputed, const VerificationOptions& options) {
  VerificationResult result;
  // The recorded scenario must be the one its SHA-256 names: an edited scenario is a difference
  // even when the edit happens to leave every result unchanged.
  const json* scenario = recorded.contains("scenario") ? &recorded["scenario"] : nullptr;
  if (scenario && scenario->contains("toml") && (*scenario)["toml"].is_string()) {
    const std::string actual = sha256_hex((*scenario)["toml"].get<std::string>());
    const std::string stated = scenario->contains("sha256") && (*scenario)["sha256"].is_string()
                                   ? (*scenario)["sha256"].get<std::string>()
                                   : std::string();
    if (actual != stated)
      result.differences.push_back({"/scenario/sha256", FieldRule::Exact, json(stated).dump(),
                                    json(actual).dump() + " (the SHA-256 of the embedded scenario text)"});
  }
  Comparer{options, result}.walk("", recorded, recomputed, false);
  // One entry per field (the SHA-256 check and the walk may both name /scenario/sha256).
  std::set<std::string> seen;
  std::erase_if(result.differences, [&](const FieldDifference& d) { return !seen.insert(d.field).second; });
  result.status = result.differences.empty() ? VerificationStatus::Reproduced : VerificationStatus::Differs;
  result.message =
      result.differences.empty()
          ? fmt::format("reproduced: {} fields bit for bit, {} within relative {:g}, {} reported, not compared "
                        "(environment)",
                        result.exact_fields, result.tolerance_fields, options.relative_tolerance, result.reported_fields)
          : fmt::format("{} field(s) differ ({} compared bit for bit, {} within relative {:g}, {} reported, not "
                        "compared)",
                        result.differences.size(), result.exact_fields, result.tolerance_fields,
                        options.relative_tolerance, result.reported_fields);
  return result;
}

}  // namespace sjacert
