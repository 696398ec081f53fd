#include "reports/certificate.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <iterator>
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
#include "reports/falsification_report.hpp"
#include "reports/gain_optimization_report.hpp"
#include "reports/json_util.hpp"
#include "reports/margins_report.hpp"
#include "reports/region_report.hpp"
#include "reports/robustness_report.hpp"
#include "model/sha256.hpp"
#include "reports/simulation_report.hpp"
#include "reports/version.hpp"

namespace sjacert {

namespace {

using nlohmann::json;

json not_run(ReviewStage stage, const ReviewResult& r) {
  if (!review_stage_available(stage))
    return {{"status", "not_available"}, {"message", "not available in this build of sjacert"}};
  if (const auto it = r.not_run.find(stage); it != r.not_run.end())
    return {{"status", "not_run"}, {"message", "not run: " + it->second}};
  return {{"status", "not_run"},
          {"message", r.skipped.count(stage) ? "not run (skipped on request)" : "not run"}};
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

/// The commands that run the review's robustness stage alone on the same configuration.
std::string falsification_command(const ReviewPlan& p) {
  return fmt::format("sjacert falsify --measure {} --budget {}", to_string(p.falsification.measure),
                     p.falsification.budget);
}
std::string margins_command(const ReviewPlan& p) {
  return fmt::format("sjacert margins --frequencies {}", p.margins.frequencies);
}
std::string sampled_data_command(const ReviewPlan& p) {
  return fmt::format("sjacert robustness --cases {} --bisections {}", p.sampled_data.cases, p.sampled_data.bisections);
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
                            {"command", optimization_command(p)}}},
          {"robustness",
           {{"falsification", {{"measure", p.falsification.measure},
                               {"budget", p.falsification.budget},
                               {"seed", p.falsification.seed},
                               {"gust_factor", p.falsification.gust_factor},
                               {"initial_error", p.falsification.initial_error},
                               {"reference_factor", p.falsification.reference_factor},
                               {"command", falsification_command(p)}}},
            {"margins", {{"frequencies", p.margins.frequencies},
                         {"max_corners", p.margins.max_corners},
                         {"command", margins_command(p)}}},
            {"sampled_data", {{"cases", p.sampled_data.cases},
                              {"bisections", p.sampled_data.bisections},
                              {"seed", p.sampled_data.monte_carlo.settings.seed},
                              {"command", sampled_data_command(p)}}}}}};
}

/// The configuration options that load `source` ("preset:bantam + extra.toml").
std::vector<std::string> source_arguments(const std::string& source) {
  std::vector<std::string> argv;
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
  return argv;
}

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

std::string review_falsify_replay(const std::string& source) {
  std::vector<std::string> argv{"sjacert", "simulate"};
  for (std::string& a : source_arguments(source)) argv.push_back(std::move(a));
  argv.insert(argv.end(), {"--config", kReviewFalsifyLayer});
  return shell_command(argv) + " (review --out writes the layer; worst.toml holds its text)";
}

std::string review_scenario_toml(const Configuration& configuration) { return configuration_to_toml(configuration); }

std::string review_command(const std::string& source, ReviewDepth depth, const std::set<ReviewStage>& skipped) {
  std::vector<std::string> argv{"sjacert", "review"};
  for (std::string& a : source_arguments(source)) argv.push_back(std::move(a));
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

std::vector<std::string> process_command_line(std::vector<std::string> fallback) {
  std::vector<std::string> argv;
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t from = 0;
  for (std::size_t p; (p = all.find('\0', from)) != std::string::npos; from = p + 1) argv.push_back(all.substr(from, p - from));
  return argv.empty() ? fallback : argv;
}

std::string utc_timestamp() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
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

json certificate_sampled_fields() {
  return {{"/results/point", certification_sampled_fields().to_json()},
          {"/results/box", certify_sampled_fields().to_json()},
          {"/results/envelope", envelope_sampled_fields().to_json()},
          {"/results/design", design_sampled_fields().to_json()},
          {"/results/monte_carlo", monte_carlo_sampled_fields().to_json()},
          {"/results/region", region_sampled_fields().to_json()},
          {"/results/optimization", gain_optimization_sampled_fields().to_json()},
          {"/results/robustness/falsification", falsify_sampled_fields().to_json()},
          {"/results/robustness/margins", margins_sampled_fields().to_json()},
          {"/results/robustness/sampled_data", robustness_sampled_fields().to_json()}};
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
  results["point"] = r.point ? certification_json(s, *r.point) : not_run(ReviewStage::Point, r);
  results["step_stability"] = r.step ? step_json(*r.step) : not_run(ReviewStage::StepCheck, r);
  if (r.box) {
    results["box"] = certify_json(s, *r.box);
  } else {
    results["box"] = not_run(ReviewStage::Box, r);
  }
  results["envelope"] = r.envelope ? envelope_json(s, *r.envelope) : not_run(ReviewStage::Envelope, r);
  results["design"] = r.design ? design_json(s, *r.design) : not_run(ReviewStage::Design, r);
  results["monte_carlo"] = r.monte_carlo ? monte_carlo_json(s, *r.monte_carlo) : not_run(ReviewStage::MonteCarlo, r);
  // The region and the optimization blocks are what `sjacert region --json` and `sjacert optimize
  // --json` print for the plan's settings (review.plan.region.command, .optimization.command).
  results["region"] = r.region ? region_json(s, *r.region) : not_run(ReviewStage::Region, r);
  results["optimization"] =
      r.optimization ? gain_optimization_json(s, *r.optimization) : not_run(ReviewStage::Optimization, r);
  // The robustness blocks are what `sjacert falsify --json` and `sjacert margins --json` print
  // for the plan's settings (review.plan.robustness.*.command), the replay command aside (it
  // names the layer the review writes).  A further part of the stage is one more block here.
  if (r.robustness) {
    results["robustness"] = {
        {"status", "completed"},
        {"falsification", falsify_json(s, r.plan.falsification, r.robustness->falsification,
                                       review_falsify_replay(s.source))},
        {"margins", margins_json(s, r.robustness->margins)},
        {"sampled_data", robustness_json(s, r.robustness->sampled_data)}};
  } else {
    results["robustness"] = not_run(ReviewStage::Robustness, r);
  }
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
                {"optimization_validation", r.plan.optimization.problem.validate_seed},
                {"falsification_search", r.plan.falsification.seed}};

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
          {"verification", {{"sampled", certificate_sampled_fields()},
                            {"exact", "every string, boolean, integer and null, every verdict and count, and every "
                                      "floating-point number not listed under 'tolerance', bit for bit"},
                            {"tolerance", fmt::format("relative {:g}: floating-point numbers of sampled quantities "
                                                      "(Monte Carlo, simulations, the zeta-based beta bound and what "
                                                      "depends on it, sampled fractions, the region's radii, guard "
                                                      "levels and basins, every number of the gain optimization and "
                                                      "of the falsification search and of the sampled-data search)",
                                                      VerificationOptions{}.relative_tolerance)},
                            {"reported", "/environment (the command line as typed, compiler, date, threads, processes, "
                                         "run times): reported, not compared; only its fields and their types must be "
                                         "a certificate's"}}}};
}

}  // namespace sjacert
