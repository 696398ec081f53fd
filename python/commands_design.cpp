// sjacert._core: falsify, optimize, identify and review (no mathematics here; see python/module.cpp).
#include "commands.hpp"

namespace sjacert::python {

Output run_falsify(const Configuration& c, const std::string& measure, std::optional<int> budget,
                   std::optional<std::uint64_t> seed, std::optional<double> gust_factor,
                   std::optional<double> initial_error, std::optional<double> reference_factor,
                   bool allow_unstable_step) {
  const Scenario& s = c.scenario;
  FalsifyOptions fo = falsify_options(c.run);
  const auto m = enum_from_string<FalsifyMeasure>(measure);
  if (!m) throw InputError("measure " + measure, fmt::format("expected one of {}", enum_choices<FalsifyMeasure>()));
  fo.measure = *m;
  if (budget) fo.budget = *budget;
  if (seed) fo.seed = *seed;
  if (gust_factor) fo.gust_factor = *gust_factor;
  if (initial_error) fo.initial_error = *initial_error;
  if (reference_factor) fo.reference_factor = *reference_factor;
  fo.validate(s);
  check_step(s, fo.simulation, allow_unstable_step);
  return run_released<Output>(
      [c, fo](Progress&) {
        const Scenario& s = c.scenario;
        const FalsifyResult r = falsify(s, fo, c.run.montecarlo.criterion);
        const std::string replay =
            "sjacert simulate --config SCENARIO.toml --config falsify_worst.toml (SCENARIO.toml: this scenario's "
            "to_toml(); falsify_worst.toml: worst.toml)";
        Output out{json_text(falsify_json(s, fo, r, replay)), {}};
        out.files = {{"falsify.json", out.json}, {"falsify_worst.toml", falsify_worst_layer(s, r)}};
        for (auto& f : simulation_figures(r.worst, r.worst_run)) out.files.push_back(std::move(f));
        return out;
      },
      py::none());
}

Output run_optimize(const Configuration& c, std::optional<int> budget, std::optional<std::int64_t> train_cases,
                    std::optional<std::int64_t> validate_cases, std::optional<std::uint64_t> validate_seed,
                    std::optional<double> deviation, std::optional<std::string> algorithm, std::optional<std::uint64_t> seed, int threads,
                    bool allow_unstable_step, const py::object& progress) {
  const Scenario& s = c.scenario;
  check_step(s, c.run.simulation, allow_unstable_step);
  GainOptimizationOptions go = gain_optimization_options(c.run);
  if (budget) go.budget = *budget;
  if (seed) go.seed = *seed;
  if (threads < 0) throw InputError("threads", fmt::format("{} is negative (0: every core)", threads));
  go.threads = threads;
  if (algorithm) {
    // GLOBAL+LOCAL, or one stage alone (as the command's --algorithm).
    const auto plus = algorithm->find('+');
    std::optional<GlobalAlgorithm> g;
    std::optional<LocalAlgorithm> l;
    if (plus != std::string::npos) {
      g = enum_from_string<GlobalAlgorithm>(algorithm->substr(0, plus));
      l = enum_from_string<LocalAlgorithm>(algorithm->substr(plus + 1));
    } else if (*algorithm != "none") {
      if ((g = enum_from_string<GlobalAlgorithm>(*algorithm))) l = LocalAlgorithm::None;
      else if ((l = enum_from_string<LocalAlgorithm>(*algorithm))) g = GlobalAlgorithm::None;
    }
    if (!g || !l)
      throw InputError("algorithm", fmt::format("'{}' is not GLOBAL+LOCAL or one stage alone (GLOBAL: {}; LOCAL: {})",
                                                *algorithm, enum_choices<GlobalAlgorithm>(),
                                                enum_choices<LocalAlgorithm>()));
    go.global = *g;
    go.local = *l;
  }
  if (seed && !uses_seed(go.global))
    throw InputError("seed", fmt::format("{}+{} is deterministic: the seed changes nothing (it seeds {}, {})",
                                         to_string(go.global), to_string(go.local), to_string(GlobalAlgorithm::Crs2),
                                         to_string(GlobalAlgorithm::Isres)));
  if (train_cases) go.problem.train_cases = *train_cases;
  if (validate_cases) go.problem.validate_cases = *validate_cases;
  if (validate_seed) go.problem.validate_seed = *validate_seed;
  if (deviation) {
    if (!(*deviation >= 0.0 && *deviation < 1.0))
      throw InputError("deviation", fmt::format("{} must lie in [0, 1)", *deviation));
    go.problem.validate_deviation = *deviation;
  }
  go.validate(s);
  return run_released<Output>(
      [c, go](Progress& p) mutable {
        const Scenario& s = c.scenario;
        const double budget = go.budget;
        go.progress = [&p, budget](const GainOptimizationProgress& g) {
          if (g.stage == GainOptimizationStage::Validation) p(budget + g.validation_done, budget + 2.0);
          else p(std::min<double>(g.evaluations, budget), budget + 2.0);
        };
        const GainOptimizationResult r = optimize_gains(s, go);
        Output out{json_text(gain_optimization_json(s, r)), {}};
        out.files = {{"gains.toml", gains_toml(s, r)},
                     {"optimize.json", out.json + "\n"},
                     {"optimize.txt", gain_optimization_text(s, r)}};
        for (auto& f : gain_optimization_figures(s, r)) out.files.push_back(std::move(f));
        return out;
      },
      progress);
}


Output run_identify(const Configuration& c, const IdentifyArguments& a) {
  if (a.bench.empty() == a.flight.empty())
    throw InputError("bench/flight", "give exactly one data source: bench=... or flight=...");
  const bool bench = !a.bench.empty();
  auto reject_unless = [](bool allowed, const char* option, bool given, const char* reason) {
    if (given && !allowed) throw InputError(option, reason);
  };
  reject_unless(bench, "loss", a.loss.has_value(), "only for bench data (the flight fit has no robust loss)");
  reject_unless(bench, "loss_scale", a.loss_scale.has_value(), "only for bench data");
  reject_unless(bench, "variance_ratio", a.variance_ratio.has_value(), "only for bench data");
  reject_unless(!bench, "theta2", a.theta2.has_value(), "only for a flight log");
  reject_unless(!bench, "gust_scale", a.gust_scale.has_value(), "only for a flight log");
  const Scenario& s = c.scenario;
  std::function<IdentificationResult()> fit;
  std::string command;
  if (bench) {
    BenchIdentificationOptions bo;
    if (a.loss) bo.loss = parse_enum<RobustLoss>("loss", *a.loss, "loss");
    if (a.loss_scale) {
      if (bo.loss == RobustLoss::None) throw InputError("loss_scale", "needs loss='huber' or loss='cauchy'");
      if (!(*a.loss_scale > 0.0)) throw InputError("loss_scale", fmt::format("{:g} must be positive", *a.loss_scale));
      bo.loss_scale = *a.loss_scale;
    }
    if (a.level) bo.level = *a.level;
    if (a.variance_ratio) {
      if (!(*a.variance_ratio > 0.0))
        throw InputError("variance_ratio", fmt::format("{:g} must be positive", *a.variance_ratio));
      bo.variance_ratio = *a.variance_ratio;
    }
    const BenchData data = load_bench_csv(a.bench, s.m());
    fit = [data, bo] { return identify_bench(data, bo); };
    command = "identify --bench " + a.bench;
  } else {
    FlightIdentificationOptions fo;
    fo.max_step = c.run.simulation.step;
    fo.max_steps = c.run.simulation.max_steps;
    if (a.level) fo.level = *a.level;
    if (a.theta2) fo.theta2 = parse_enum<FitChoice>("theta2", *a.theta2, "choice");
    if (a.gust_scale) fo.gust_scale = parse_enum<FitChoice>("gust_scale", *a.gust_scale, "choice");
    const FlightLog log = load_flight_csv(a.flight, s.n(), s.m());
    fit = [s, log, fo] { return identify_flight(s, log, fo); };
    command = "identify --flight " + a.flight;
  }
  const bool with_box = a.box;
  return run_released<Output>(
      [c, fit, command, with_box](Progress&) {
        const IdentificationResult r = fit();
        nlohmann::json json = identification_json(r);
        Output out;
        if (with_box) {
          const IdentifiedBox box = identified_box(r, c.scenario, command);
          json["box"] = {{"status", box.status}, {"message", box.message}, {"source", box.uncertainty.source}};
          if (box.status == BoxStatus::Formed) out.files = {{"box.toml", identified_box_toml(box)}};
        }
        out.json = json_text(json);
        return out;
      },
      py::none());
}


Output run_review_command(const Configuration& c, bool quick, const std::vector<std::string>& skip, int threads,
                          bool files, bool allow_unstable_step, const py::object& progress) {
  check_step(c.scenario, c.run.simulation, allow_unstable_step);
  ReviewOptions ro;
  ro.depth = quick ? ReviewDepth::Quick : ReviewDepth::Full;
  for (const std::string& name : skip) {
    const auto stage = enum_from_string<ReviewStage>(name);
    if (!stage)
      throw InputError("skip " + name, fmt::format("not a stage of the review (expected {})", enum_choices<ReviewStage>()));
    ro.skip.insert(*stage);
  }
  if (threads < 0) throw InputError("threads", fmt::format("{} is negative (0: every core)", threads));
  ro.threads = threads;
  return run_released<Output>(
      [c, ro, files](Progress& p) mutable {
        ro.progress = [&p](const ReviewProgress& r) { p(r.fraction * r.stages, r.stages); };
        std::optional<ReviewMonteCarloStream> streamed;
        if (files) {
          streamed.emplace(c.scenario, ro.threads);
          ro.monte_carlo_series = streamed->sink();
        }
        const ReviewResult r = run_review(c, ro);
        ReviewProvenance provenance;
        provenance.argv = process_command_line({"python3"});
        provenance.date = utc_timestamp();
        provenance.processes = process_count();
        const auto rendering = std::chrono::steady_clock::now();
        ReviewOutputs outputs;
        if (files) outputs = review_outputs(r, &*streamed);
        provenance.report_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - rendering).count();
        const nlohmann::json certificate = certificate_json(r, provenance);
        Output out{certificate.dump(2), {}};
        if (files) {
          out.files = {{"report.html", review_html(r, certificate, outputs.figures)}, {"certificate.json", out.json + "\n"}};
          for (ReviewFigure& f : outputs.figures) out.files.emplace_back(f.file, std::move(f.svg));
          for (auto& d : outputs.data) out.files.push_back(std::move(d));
        }
        return out;
      },
      progress);
}

}  // namespace sjacert::python
