// sjacert simulate | montecarlo
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <fmt/format.h>

#include "analysis/simulation/batch_simulation.hpp"
#include "analysis/simulation/failure_demonstration.hpp"
#include "analysis/simulation/monte_carlo.hpp"
#include "analysis/simulation/simulation.hpp"
#include "cli/common.hpp"
#include "model/input_error.hpp"
#include "solvers/distributed.hpp"
#include "reports/simulation_figures.hpp"
#include "reports/shard_file.hpp"
#include "reports/simulation_report.hpp"
#include "reports/version.hpp"

namespace sjacert::cli {

namespace {

struct SimulateCliOptions {
  ScenarioOptions scenario;
  OutputOptions out;
  bool allow_unstable_step = false;
  bool json = false;
  std::optional<std::int64_t> replay_case;
  std::optional<std::uint64_t> seed;
  std::optional<double> deviation;
};

struct MonteCarloCliOptions {
  ScenarioOptions scenario;
  OutputOptions out;
  bool allow_unstable_step = false;
  bool json = false;
  bool jsonl = false;  ///< JSON Lines: the study, then one line per case
  bool per_case_csv = false;
  bool fail_on_diverge = false;
  std::optional<std::int64_t> cases;
  std::optional<double> deviation;
  std::optional<std::uint64_t> seed;
  std::string shard;       ///< "K/S"
  std::string shard_file;
  std::optional<double> target_pfail;
  std::optional<double> confidence;
  MonteCarloOptions run;  ///< threads bound directly
};

/// "K/S" with 0 <= K < S, both decimal integers.
ShardSpec parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  ShardSpec spec;
  const auto index = slash == std::string::npos ? std::nullopt : parse_integer(text.substr(0, slash));
  const auto count = slash == std::string::npos ? std::nullopt : parse_integer(text.substr(slash + 1));
  if (!index || !count) throw InputError("--shard " + text, "expected K/S (shard K of S, 0 <= K < S)");
  spec.index = *index;
  spec.count = *count;
  if (spec.count < 1 || spec.index < 0 || spec.index >= spec.count)
    throw InputError("--shard " + text, "expected K/S with 0 <= K < S");
  return spec;
}

CLI::Option* add_deviation_option(CLI::App& cmd, std::optional<double>& deviation, const std::string& help) {
  return cmd.add_option("--deviation", deviation, help)
      ->check(CLI::Range(0.0, 1.0))
      ->check(kFinite)
      ->check(number_below(1.0, "must be below 1 (100 %)"));
}

/// The cost of a study: its integration steps, the case summaries, the time series of one slice
/// of the study (--out streams them through the figures) and their CSV text (--per-case-csv: a
/// sample's line at full precision is about three times its binary size).
WorkEstimate montecarlo_work(const Scenario& s, const MonteCarloOptions& mo, bool per_case_csv) {
  const MonteCarloWork work = estimate_work(s, mo);
  const double cases = static_cast<double>(mo.range ? mo.range->count : mo.settings.cases);
  const double cores = run_cores(mo.threads);
  WorkEstimate w;
  w.seconds = work.case_steps * kCaseStepSeconds / cores;
  // The JSON and CSV are written case by case (one entry in memory at a time), the per-case CSV
  // files as each slice finishes.
  w.bytes = work.result_bytes + work.series_bytes * (per_case_csv ? 4.0 : 1.0);
  w.what = fmt::format("{} cases x {:.0f} RK4 steps on {:.0f} cores", static_cast<long long>(cases),
                       work.case_steps / std::max(1.0, cases), cores);
  if (work.series_bytes > 0.0) w.what += fmt::format(", {:.3g} GB of time series for the figures", work.series_bytes / 1e9);
  const bool series = work.series_bytes * (per_case_csv ? 4.0 : 1.0) > 0.5 * w.bytes;
  w.option = series ? "--out" : mo.range ? "--shard" : "--cases";
  w.reduce = series
                 ? "use fewer cases, a larger simulation.record_interval, or no --out"
                 : "use fewer --cases (a larger study is split by seed), or raise SJACERT_MEMORY_BUDGET where the "
                   "memory is there";
  return w;
}

/// The symmetric box ±d for θ1 and θ2 of every array.
DeviationBox symmetric_box(const Scenario& s, double d) {
  const RelativeBounds b = RelativeBounds::symmetric(Eigen::VectorXd::Constant(s.m(), d));
  return {b, b};
}

}  // namespace

void register_simulate(CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", "Simulate the closed loop for the scenario's true parameters");
  auto o = std::make_shared<SimulateCliOptions>();
  add_scenario_options(*cmd, o->scenario);
  add_output_options(*cmd, o->out, "the CSV time series and SVG figures");
  add_unstable_step_option(*cmd, o->allow_unstable_step);
  cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  auto* replay = cmd->add_option("--case", o->replay_case,
                                 "Replay Monte Carlo case K (with the same --seed and --deviation as the study)")
                     ->check(integer_in(0, std::numeric_limits<std::int64_t>::max(), "[0, 2^63-1]"));
  add_setting_option(*cmd, "--seed", "montecarlo.seed", o->seed, "Seed of the study to replay")->needs(replay);
  add_deviation_option(*cmd, o->deviation, "Deviation bound of the study to replay (default: the scenario's box)")
      ->needs(replay);
  cmd->callback([o] {
    check_output_target(o->out);
    const Configuration c = load_configuration(o->scenario);
    const Scenario& s = c.scenario;
    SimulationOptions so;
    so.settings = c.run.simulation;
    so.tail_fraction = c.run.montecarlo.criterion.tail_fraction;
    so.recording = o->out.requested() ? SeriesRecording::Record : SeriesRecording::Off;
    check_step(s, so.settings, o->allow_unstable_step);
    SjaParameters theta = s.theta_true;
    nlohmann::json replay;  // which study the case is of
    if (o->replay_case) {
      const DeviationBox box = o->deviation ? symmetric_box(s, *o->deviation) : scenario_deviation_box(s);
      const std::uint64_t seed = o->seed.value_or(c.run.montecarlo.seed);
      theta = draw_case(s, box, seed, static_cast<std::uint64_t>(*o->replay_case));
      const std::string box_text = o->deviation ? fmt::format("--deviation {}", *o->deviation)
                                                : "the box of the configuration's [uncertainty]";
      replay = {{"case", *o->replay_case},
                {"seed", seed},
                {"deviation", o->deviation ? nlohmann::json(*o->deviation) : nlohmann::json(nullptr)},
                {"configuration", s.source},
                {"message", fmt::format("replay of Monte Carlo case {} of the study of seed {}{} over {}, configuration "
                                        "{}",
                                        *o->replay_case, seed, o->seed ? "" : " (the configuration's)", box_text,
                                        s.source)}};
    }
    // As `simulate` runs a case (the batched kernel for a replayed Monte Carlo case).
    const SimulationResult r = simulate_case(s, theta, so);
    if (o->out.requested()) {
      OutputFiles files{{"simulation.csv", time_series_csv(r.series)}};
      for (auto& figure : simulation_figures(s, r)) files.push_back(std::move(figure));
      write_outputs(o->out, files);
    }
    if (o->json) {
      nlohmann::json j = simulation_json(s, r);
      if (!replay.is_null()) j["replay"] = replay;
      fmt::print("{}\n", json_text(j));
    } else {
      if (!replay.is_null()) fmt::print("{}\n", replay["message"].get<std::string>());
      fmt::print("{}", simulation_text(s, r));
    }
  });
}

void register_montecarlo(CLI::App& app) {
  auto* cmd = app.add_subcommand("montecarlo",
                                 "Monte Carlo over the uncertain SJA parameters (the paper's 20-case study)");
  auto o = std::make_shared<MonteCarloCliOptions>();
  add_scenario_options(*cmd, o->scenario);
  add_setting_option(*cmd, "--cases", "montecarlo.cases", o->cases, "Number of cases");
  add_deviation_option(*cmd, o->deviation,
                       "Relative deviation bound for theta1 and theta2, e.g. 0.357 (default: the scenario's box)");
  add_setting_option(*cmd, "--seed", "montecarlo.seed", o->seed, "Seed; case k draws from the stream (seed, k) only");
  add_threads_option(*cmd, o->run.threads);
  add_output_options(*cmd, o->out, "montecarlo_cases.csv and the SVG figures");
  add_unstable_step_option(*cmd, o->allow_unstable_step);
  cmd->add_flag("--per-case-csv", o->per_case_csv, "With --out, also one case_NNN.csv time series per case");
  cmd->add_flag("--fail-on-diverge", o->fail_on_diverge, "Exit 1 when a case diverges or does not converge");
  auto* json_flag = cmd->add_flag("--json", o->json, "One JSON document on stdout instead of the table");
  cmd->add_flag("--jsonl", o->jsonl,
                "JSON Lines on stdout instead of the table, written line by line: the study (--json without "
                "\"cases\", and \"case_lines\"), then one line per case")
      ->excludes(json_flag);
  cmd->add_option("--shard", o->shard,
                  "Run only shard K of S of the study (K/S, 0 <= K < S) and write it to --shard-file; "
                  "'sjacert merge' joins the shards");
  cmd->add_option("--shard-file", o->shard_file, "The shard file --shard writes (refused if it exists, unless --force)")
      ->check([](const std::string& f) { return f.empty() ? "an empty file name" : std::string(); });
  cmd->add_option("--target-pfail", o->target_pfail,
                  "Run in rounds until the one-sided Clopper-Pearson bound on the failure probability is below P, "
                  "or a case fails (exit 1); the case count follows from P and --confidence")
      ->check(CLI::Range(0.0, 1.0))->check(kFinite);
  cmd->add_option("--confidence", o->confidence, "Confidence of the --target-pfail bound (default 0.95)")
      ->check(CLI::Range(0.0, 1.0))->check(kFinite);
  name_option_flags(*cmd, {{"target", "--target-pfail"}, {"confidence", "--confidence"}});
  cmd->callback([o] {
    const bool sharded = !o->shard.empty();
    if (o->per_case_csv && !o->out.requested()) throw InputError("--per-case-csv", "needs --out");
    if (sharded && o->shard_file.empty()) throw InputError("--shard", "needs --shard-file (where the shard is written)");
    if (!sharded && !o->shard_file.empty()) throw InputError("--shard-file", "needs --shard");
    if (sharded && o->out.requested())
      throw InputError("--out", "not with --shard: a shard holds the case summaries; 'sjacert merge SHARDS --out DIR' "
                                "writes the study's files");
    if (sharded && o->target_pfail) throw InputError("--target-pfail", "not with --shard (the rounds need the whole study)");
    if (o->target_pfail && o->cases) throw InputError("--cases", "not with --target-pfail (the target decides the cases)");
    if (o->confidence && !o->target_pfail) throw InputError("--confidence", "needs --target-pfail");
    const ShardSpec spec = sharded ? parse_shard(o->shard) : ShardSpec{};
    check_output_target(o->out);
    if (sharded) check_output_file("--shard-file", o->shard_file, o->out.force);
    const Configuration c = load_configuration(o->scenario);
    const Scenario& s = c.scenario;
    MonteCarloOptions mo = monte_carlo_options(c.run);
    mo.threads = o->run.threads;
    if (o->cases) mo.settings.cases = *o->cases;
    if (o->seed) mo.settings.seed = *o->seed;
    if (o->deviation) mo.box = symmetric_box(s, *o->deviation);
    if (sharded) mo.range = shard_cases(mo.settings.cases, spec.index, spec.count);
    mo.recording = o->out.requested() ? SeriesRecording::Record : SeriesRecording::Off;
    check_step(s, mo.simulation, o->allow_unstable_step);

    FailureDemonstrationOptions demo;
    if (o->target_pfail) {
      demo.target = *o->target_pfail;
      demo.confidence = o->confidence.value_or(demo.confidence);
      demo.validate(s);
      mo.settings.cases = cases_to_demonstrate(demo.target, demo.confidence);
    }
    if (o->jsonl && sharded) throw InputError("--jsonl", "not with --shard (a shard prints one line; --json formats it)");
    // With --out the cases stream through the figures (and --per-case-csv files) as they are
    // computed: the series of one slice of the study are in memory at a time.
    std::unique_ptr<MonteCarloFigureStream> figures;
    std::unique_ptr<StagedOutput> staged;
    if (o->out.requested()) {
      figures = std::make_unique<MonteCarloFigureStream>(s);
      mo.series_sink = [&figures, &staged, per_case = o->per_case_csv, threads = mo.threads](
                           std::span<const MonteCarloCase> slice) {
        figures->add(slice, threads);
        if (per_case)
          for (const MonteCarloCase& k : slice)
            staged->write(fmt::format("case_{:03d}.csv", k.index), time_series_csv(k.simulation.series));
      };
    }
    check_work("montecarlo", montecarlo_work(s, mo, o->per_case_csv));
    Progress progress("montecarlo", progress_display(o->json || o->jsonl));
    mo.progress = [&progress](std::int64_t done, std::int64_t total) { progress(done, total); };
    if (o->out.requested()) staged = std::make_unique<StagedOutput>(o->out);

    std::optional<FailureDemonstration> demonstration;
    MonteCarloResult r;
    if (o->target_pfail) {
      demo.monte_carlo = mo;
      demonstration = demonstrate_failure_probability(s, demo);
      r = std::move(demonstration->study);
    } else {
      r = run_monte_carlo(s, mo);
    }

    if (sharded) {
      write_output_file("--shard-file", o->shard_file, shard_file_text(c, r, spec), o->out.force);
      const std::string line = fmt::format("shard {}/{} of '{}' ({} cases, seed {}): cases {}..{}, converged {}/{}, "
                                           "diverged {}; written to {}",
                                           spec.index, spec.count, s.name, r.study_cases, r.seed, mo.range->first,
                                           mo.range->first + mo.range->count - 1, r.converged, r.total, r.diverged,
                                           o->shard_file);
      if (o->json)
        fmt::print("{}\n", json_text({{"shard", {{"index", spec.index}, {"count", spec.count}}},
                                      {"first_case", mo.range->first},
                                      {"cases", r.total},
                                      {"converged", r.converged},
                                      {"diverged", r.diverged},
                                      {"shard_file", o->shard_file},
                                      {"message", line}}));
      else fmt::print("{}\n", line);
      if (o->fail_on_diverge && r.converged < r.total) throw CommandExit{kNegativeVerdict};
      return;
    }
    // Under MPI every rank holds the result; rank 0 alone renders and writes it.
    if (process_rank() == 0) {
      // The JSON document (several kB a case) is written case by case, never whole in memory.
      nlohmann::json summary = monte_carlo_summary_json(s, r);
      if (demonstration) summary["demonstration"] = failure_demonstration_json(*demonstration);
      const auto entry = [&](std::int64_t i) { return monte_carlo_case_json(s, r, r.cases[static_cast<std::size_t>(i)]); };
      const auto count = static_cast<std::int64_t>(r.cases.size());
      if (staged) {
        staged->append("montecarlo_cases.csv", monte_carlo_cases_csv_header(r));
        for (const MonteCarloCase& k : r.cases) staged->append("montecarlo_cases.csv", monte_carlo_case_csv_row(r, k));
        write_json_text(summary, "cases", count, entry,
                        [&staged](std::string_view text) { staged->append("montecarlo.json", text); });
        staged->append("montecarlo.json", "\n");
        for (auto& [name, svg] : figures->figures(r.simulation.horizon)) staged->write(name, svg);
        staged->commit();
      }
      if (o->jsonl) {
        // One line at a time to stdout: the study, then each case.
        const nlohmann::json version = {{"sjacert", {{"version", kVersion}, {"commit", kGitCommit}}}};
        nlohmann::json extra = version;
        if (demonstration) extra["demonstration"] = failure_demonstration_json(*demonstration);
        write_monte_carlo_jsonl(s, r, extra, [](const std::string& line) { fmt::print("{}\n", line); });
      } else if (o->json) {
        write_json_text(summary, "cases", count, entry, [](std::string_view text) { fmt::print("{}", text); });
        fmt::print("\n");
      } else {
        fmt::print("{}", monte_carlo_text(s, r, scenario_arguments(o->scenario)));
        if (demonstration) fmt::print("target failure probability: {}\n", demonstration->message);
      }
    }
    if (demonstration && demonstration->status != DemonstrationStatus::Demonstrated) throw CommandExit{kNegativeVerdict};
    if (o->fail_on_diverge && r.converged < r.total) throw CommandExit{kNegativeVerdict};
  });
}

namespace {

struct MergeCliOptions {
  std::vector<std::string> files;
  OutputOptions out;
  bool json = false;
  bool fail_on_diverge = false;
};

std::string read_shard_text(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, not a shard file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, fmt::format("cannot read: {}", std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, "cannot read");
  return text.str();
}

}  // namespace

void register_merge(CLI::App& app) {
  auto* cmd = app.add_subcommand("merge",
                                 "Join the shard files of one Monte Carlo study (montecarlo --shard K/S) into its result");
  auto o = std::make_shared<MergeCliOptions>();
  cmd->add_option("files", o->files, "The shard files, every shard 0..S-1 of one study exactly once, in any order")
      ->required();
  add_output_options(*cmd, o->out, "montecarlo_cases.csv and montecarlo.json (as the unsharded run writes them)");
  cmd->add_flag("--fail-on-diverge", o->fail_on_diverge, "Exit 1 when a case diverges or does not converge");
  cmd->add_flag("--json", o->json, "One JSON document on stdout (as montecarlo --json) instead of the table");
  cmd->callback([o] {
    if (o->out.force && !o->out.requested()) throw InputError("--force", "needs --out (merge writes nothing else)");
    check_output_target(o->out);
    std::vector<ShardFile> shards;
    for (const std::string& f : o->files) shards.push_back(parse_shard_file(read_shard_text(f), f));
    const MergedStudy merged = merge_shards(std::move(shards));
    const Scenario& s = merged.configuration.scenario;
    const MonteCarloResult& r = merged.result;
    const nlohmann::json summary = monte_carlo_summary_json(s, r);
    const auto entry = [&](std::int64_t i) { return monte_carlo_case_json(s, r, r.cases[static_cast<std::size_t>(i)]); };
    const auto count = static_cast<std::int64_t>(r.cases.size());
    if (o->out.requested()) {
      StagedOutput staged(o->out);
      staged.append("montecarlo_cases.csv", monte_carlo_cases_csv_header(r));
      for (const MonteCarloCase& k : r.cases) staged.append("montecarlo_cases.csv", monte_carlo_case_csv_row(r, k));
      write_json_text(summary, "cases", count, entry, [&staged](std::string_view text) { staged.append("montecarlo.json", text); });
      staged.append("montecarlo.json", "\n");
      staged.commit();
    }
    if (o->json) {
      write_json_text(summary, "cases", count, entry, [](std::string_view text) { fmt::print("{}", text); });
      fmt::print("\n");
    }
    else
      fmt::print("{}(replay: STUDY.toml is the study's resolved configuration, the \"configuration\" string of the "
                 "\"study\" object of any of the shard files)\n",
                 monte_carlo_text(s, merged.result, " --config STUDY.toml"));
    if (o->fail_on_diverge && merged.result.converged < merged.result.total) throw CommandExit{kNegativeVerdict};
  });
}

}  // namespace sjacert::cli
