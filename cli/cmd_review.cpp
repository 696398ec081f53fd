// sjacert review: the whole chain on one scenario, a self-contained report and a certificate;
// sjacert review --verify: recompute a certificate from its embedded scenario.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analysis/review/review.hpp"
#include "cli/common.hpp"
#include "model/enum_names.hpp"
#include "model/input_error.hpp"
#include "model/scenario_io.hpp"
#include "reports/certificate.hpp"
#include "reports/review_report.hpp"
#include "reports/version.hpp"
#include "solvers/distributed.hpp"

namespace sjacert::cli {

namespace {

struct ReviewCliOptions {
  ScenarioOptions scenario;
  OutputOptions out;
  bool allow_unstable_step = false;
  bool quick = false;
  bool json = false;
  std::vector<std::string> skip;  ///< stage names
  std::string verify;  ///< certificate to check
  int threads = 0;     ///< no number depends on it
};

std::set<ReviewStage> skipped_stages(const std::vector<std::string>& names) {
  std::set<ReviewStage> out;
  for (const std::string& name : names) {
    const auto stage = enum_from_string<ReviewStage>(name);
    if (!stage)
      throw InputError("--skip " + name, fmt::format("not a stage of the review (expected {})", enum_choices<ReviewStage>()));
    out.insert(*stage);
  }
  return out;
}


/// Progress of the review on stderr, per stage with the time left: a live line, shown only on
/// a terminal (as every command's progress; stderr of a redirected run holds errors only) and
/// never with --json.
class StageProgress {
 public:
  explicit StageProgress(ProgressDisplay display)
      : enabled_(display == ProgressDisplay::Terminal && isatty(STDERR_FILENO) != 0) {}

  void operator()(const ReviewProgress& p) const {
    if (!enabled_) return;
    const std::string stage(to_string(p.stage));
    // Stages run side by side: the whole review's share, and the stage that reported last.
    std::fprintf(stderr, "\rreview %3.0f %% (%-12s %3.0f %%)  %5.1f s elapsed, ~%.0f s left   ", 100.0 * p.fraction,
                 stage.c_str(), 100.0 * p.stage_fraction, p.elapsed, p.seconds_left);
    if (p.fraction >= 1.0) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  bool enabled_;
};

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void run_review_command(const ReviewCliOptions& o) {
  check_output_target(o.out);
  const Configuration c = load_configuration(o.scenario);
  check_step(c.scenario, c.run.simulation, o.allow_unstable_step);
  StageProgress progress(progress_display(o.json));
  ReviewOptions ro;
  ro.depth = o.quick ? ReviewDepth::Quick : ReviewDepth::Full;
  ro.skip = skipped_stages(o.skip);
  ro.threads = o.threads;
  ro.progress = [&progress](const ReviewProgress& p) { progress(p); };
  // With --out the Monte Carlo cases stream through the figures as they are computed.
  std::optional<ReviewMonteCarloStream> streamed;
  if (o.out.requested()) {
    streamed.emplace(c.scenario, o.threads);
    ro.monte_carlo_series = streamed->sink();
  }
  const ReviewResult r = run_review(c, ro);

  ReviewProvenance provenance;
  provenance.argv = process_command_line({"sjacert", "review"});
  provenance.date = utc_timestamp();
  provenance.processes = process_count();
  const auto rendering = std::chrono::steady_clock::now();
  ReviewOutputs outputs;
  if (o.out.requested()) outputs = review_outputs(r, &*streamed);
  provenance.report_seconds = seconds_since(rendering);
  const nlohmann::json certificate = certificate_json(r, provenance);
  if (o.out.requested()) {
    OutputFiles files{{"report.html", review_html(r, certificate, outputs.figures)},
                      {"certificate.json", certificate.dump(2) + "\n"}};
    for (ReviewFigure& f : outputs.figures) files.emplace_back(f.file, std::move(f.svg));
    for (auto& d : outputs.data) files.push_back(std::move(d));
    write_outputs(o.out, files);
  }
  // Exit 1 when a condition fails (after the output is written and printed).
  // Exit 1 also when nothing fails but the design is not certified (a box row not covered).
  const bool negative = !certificate.at("verdict").at("certified").get<bool>() ||
                        std::any_of(r.verdicts.begin(), r.verdicts.end(),
                                    [](const ConditionVerdict& v) { return v.status == VerdictStatus::Fails; });
  if (o.json) {
    fmt::print("{}\n", certificate.dump(2));
    if (negative) throw CommandExit{kNegativeVerdict};
    return;
  }
  fmt::print("{}", review_text(certificate));
  if (o.out.requested()) {
    const std::string dir = o.out.directory;
    fmt::print("\nreport: {}/report.html\ncertificate: {}/certificate.json (check it with: sjacert review --verify "
               "{}/certificate.json)\n",
               dir, dir, dir);
  } else {
    fmt::print("\n(no --out: nothing written; --out DIR writes report.html, certificate.json, figures/ and data/)\n");
  }
  if (negative) throw CommandExit{kNegativeVerdict};
}

void run_verify_command(const ReviewCliOptions& o) {
  const std::string& path = o.verify;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("--verify " + path, "cannot open the certificate");
  std::stringstream buffer;
  buffer << in.rdbuf();
  nlohmann::json recorded;
  try {
    recorded = nlohmann::json::parse(buffer.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError("--verify " + path, fmt::format("not JSON (byte {}): {}", e.byte, e.what()));
  }
  const CertificateInput input = read_certificate_input(recorded, path);
  Configuration c = parse_configuration(input.toml, path + ": scenario.toml");
  // The scenario keeps the name of its original source (the resolved TOML states it).
  if (!input.source.empty()) c.scenario.source = input.source;
  StageProgress progress(progress_display(o.json));
  ReviewOptions ro;
  ro.depth = input.depth;
  ro.skip = input.skipped;
  ro.threads = o.threads;
  ro.progress = [&progress](const ReviewProgress& p) { progress(p); };
  const ReviewResult r = run_review(c, ro);
  ReviewProvenance provenance;
  provenance.argv = process_command_line({"sjacert", "review"});
  provenance.date = utc_timestamp();
  provenance.processes = process_count();
  VerificationResult v = verify_certificate(recorded, certificate_json(r, provenance));
  // The scenario hash and the verdicts first: what a reviewer reads before the numbers behind them.
  std::stable_partition(v.differences.begin(), v.differences.end(), [](const FieldDifference& f) {
    return f.field.rfind("/scenario", 0) == 0 || f.field.rfind("/summary", 0) == 0 || f.field.rfind("/counts", 0) == 0;
  });
  if (o.json) {
    nlohmann::json d = nlohmann::json::array();
    for (const FieldDifference& f : v.differences)
      d.push_back({{"field", f.field}, {"rule", f.rule}, {"recorded", f.recorded}, {"recomputed", f.recomputed}});
    fmt::print("{}\n", nlohmann::json{{"certificate", path},
                                      {"status", v.status},
                                      {"message", v.message},
                                      {"exact_fields", v.exact_fields},
                                      {"tolerance_fields", v.tolerance_fields},
                                      {"reported_fields", v.reported_fields},
                                      {"differences", d}}
                           .dump(2));
  } else {
    fmt::print("verify {}: {}\n", path, v.message);
    if (!input.sjacert_version.empty() && input.sjacert_version != kVersion)
      fmt::print("note: the certificate was written by sjacert {}, this is {}\n", input.sjacert_version, kVersion);
    constexpr std::size_t kShown = 50;
    for (std::size_t i = 0; i < v.differences.size() && i < kShown; ++i) {
      const FieldDifference& f = v.differences[i];
      fmt::print("  {} ({}): recorded {}, recomputed {}\n", f.field, to_string(f.rule), f.recorded, f.recomputed);
    }
    if (v.differences.size() > kShown) fmt::print("  ... and {} more\n", v.differences.size() - kShown);
  }
  if (v.status != VerificationStatus::Reproduced) throw CommandExit{kNegativeVerdict};
}

}  // namespace

void register_review(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "review", "The design review: every analysis on one scenario, a self-contained report.html and a "
                "certificate.json that --verify recomputes");
  auto o = std::make_shared<ReviewCliOptions>();
  add_scenario_options(*cmd, o->scenario);
  add_output_options(*cmd, o->out, "report.html, certificate.json, figures/*.svg and data/*.csv");
  add_unstable_step_option(*cmd, o->allow_unstable_step);
  auto* quick = cmd->add_flag("--quick", o->quick,
                              "Fewer samples, levels, evaluations and cases (labelled as such in the report): seconds");
  cmd->add_flag("--json", o->json, "Print certificate.json (with --verify: the comparison) on stdout instead of the summary");
  add_threads_option(*cmd, o->threads);
  auto* skip = cmd->add_option("--skip", o->skip,
                               fmt::format("Stages not to run, comma-separated ({}); their sections and verdicts say "
                                           "\"not run\"",
                                           enum_choices<ReviewStage>()))
                   ->delimiter(',');
  auto* verify = cmd->add_option("--verify", o->verify,
                                 "Recompute the certificate FILE from its embedded scenario: exit 0 when every number "
                                 "reproduces, 1 with the differing fields")
                     ->check(CLI::ExistingFile);
  verify->excludes(quick);
  verify->excludes(skip);
  for (const char* name : {"--preset", "--config", "--out", "--force", "--allow-unstable-step"})
    if (CLI::Option* opt = cmd->get_option_no_throw(name)) verify->excludes(opt);
  cmd->callback([o] {
    if (!o->verify.empty()) run_verify_command(*o);
    else run_review_command(*o);
  });
}

}  // namespace sjacert::cli
