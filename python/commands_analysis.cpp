// sjacert._core: simulate, montecarlo, analyze, certify, envelope, design and region (no mathematics here; see python/module.cpp).
#include "commands.hpp"

namespace sjacert::python {


SimulateOutput run_simulate(const Configuration& c, bool record, bool allow_unstable_step,
                            std::optional<std::int64_t> replay_case, std::optional<std::uint64_t> seed,
                            std::optional<double> deviation, const py::object& progress) {
  if ((seed || deviation) && !replay_case) throw InputError(seed ? "seed" : "deviation", "needs case (a replay)");
  if (replay_case && *replay_case < 0) throw InputError("case", fmt::format("{} is negative", *replay_case));
  if (deviation && !(*deviation >= 0.0 && *deviation < 1.0))
    throw InputError("deviation", fmt::format("{} must lie in [0, 1)", *deviation));
  const Scenario& s = c.scenario;
  SimulationOptions so;
  so.settings = c.run.simulation;
  so.tail_fraction = c.run.montecarlo.criterion.tail_fraction;
  so.recording = record ? SeriesRecording::Record : SeriesRecording::Off;
  const std::string warning = check_step(s, so.settings, allow_unstable_step);
  return run_released<SimulateOutput>(
      [c, so, warning, replay_case, seed, deviation](Progress&) {
        const Scenario& s = c.scenario;
        SjaParameters theta = s.theta_true;
        nlohmann::json replay;
        if (replay_case) {
          const DeviationBox box = deviation ? symmetric_box(s, *deviation) : scenario_deviation_box(s);
          const std::uint64_t study_seed = seed.value_or(c.run.montecarlo.seed);
          theta = draw_case(s, box, study_seed, static_cast<std::uint64_t>(*replay_case));
          const std::string box_text =
              deviation ? fmt::format("--deviation {}", *deviation) : "the box of the configuration's [uncertainty]";
          replay = {{"case", *replay_case},
                    {"seed", study_seed},
                    {"deviation", deviation ? nlohmann::json(*deviation) : nlohmann::json(nullptr)},
                    {"configuration", s.source},
                    {"message", fmt::format("replay of Monte Carlo case {} of the study of seed {}{} over {}, "
                                            "configuration {}",
                                            *replay_case, study_seed, seed ? "" : " (the configuration's)", box_text,
                                            s.source)}};
        }
        // As `simulate` runs a case (the batched kernel for a replayed Monte Carlo case).
        const SimulationResult r = simulate_case(s, theta, so);
        nlohmann::json j = simulation_json(s, r);
        if (!replay.is_null()) j["replay"] = replay;
        return SimulateOutput{json_text(j), std::move(r.series), warning};
      },
      progress);
}

Output run_monte_carlo_command(const Configuration& c, std::optional<std::int64_t> cases,
                               std::optional<std::uint64_t> seed, std::optional<double> deviation, int threads,
                               bool allow_unstable_step, std::optional<double> target_pfail,
                               std::optional<double> confidence, bool figures, const py::object& progress) {
  if (target_pfail && cases) throw InputError("cases", "not with target_pfail (the target decides the cases)");
  if (confidence && !target_pfail) throw InputError("confidence", "needs target_pfail");
  if (cases && (*cases < 1 || *cases > MonteCarloSettings::kMaxCases))
    throw InputError("cases", fmt::format("{} must lie in [1, {}]", *cases, MonteCarloSettings::kMaxCases));
  if (deviation && !(*deviation >= 0.0 && *deviation < 1.0))
    throw InputError("deviation", fmt::format("{} must lie in [0, 1)", *deviation));
  if (threads < 0) throw InputError("threads", fmt::format("{} is negative (0: every core)", threads));
  const Scenario& s = c.scenario;
  MonteCarloOptions mo = monte_carlo_options(c.run);
  mo.threads = threads;
  if (cases) mo.settings.cases = *cases;
  if (seed) mo.settings.seed = *seed;
  if (deviation) mo.box = symmetric_box(s, *deviation);
  mo.recording = figures ? SeriesRecording::Record : SeriesRecording::Off;
  // With figures the series stream through them slice by slice (set in the run below).
  if (figures) mo.series_sink = [](std::span<const MonteCarloCase>) {};
  check_step(s, mo.simulation, allow_unstable_step);
  FailureDemonstrationOptions demo;
  if (target_pfail) {
    demo.target = *target_pfail;
    demo.confidence = confidence.value_or(demo.confidence);
    demo.validate(s);
    mo.settings.cases = cases_to_demonstrate(demo.target, demo.confidence);
  }
  mo.validate(s);
  return run_released<Output>(
      [c, mo, demo, target_pfail, figures](Progress& p) mutable {
        const Scenario& s = c.scenario;
        mo.progress = [&p](std::int64_t done, std::int64_t total) {
          p(static_cast<double>(done), static_cast<double>(total));
        };
        std::unique_ptr<MonteCarloFigureStream> stream;
        if (figures) {
          stream = std::make_unique<MonteCarloFigureStream>(s);
          mo.series_sink = [&stream, threads = mo.threads](std::span<const MonteCarloCase> slice) {
            stream->add(slice, threads);
          };
        }
        std::optional<FailureDemonstration> demonstration;
        MonteCarloResult r;
        if (target_pfail) {
          demo.monte_carlo = mo;
          demonstration = demonstrate_failure_probability(s, demo);
          r = std::move(demonstration->study);
        } else {
          r = run_monte_carlo(s, mo);
        }
        nlohmann::json j = monte_carlo_json(s, r);
        if (demonstration) j["demonstration"] = failure_demonstration_json(*demonstration);
        Output out{json_text(j), {}};
        if (figures) {
          out.files = {{"montecarlo_cases.csv", monte_carlo_cases_csv(r)}, {"montecarlo.json", out.json + "\n"}};
          for (auto& f : stream->figures(r.simulation.horizon)) out.files.push_back(std::move(f));
        }
        return out;
      },
      progress);
}

Output run_analyze(const Configuration& c, const std::vector<double>& deviation, const std::vector<double>& theta1,
                   const std::vector<double>& theta2) {
  const Scenario& s = c.scenario;
  if (!deviation.empty() && (!theta1.empty() || !theta2.empty()))
    throw InputError("deviation", "not with theta1 and theta2 (give one point)");
  if (theta1.empty() != theta2.empty()) throw InputError(theta1.empty() ? "theta2" : "theta1", "needs theta1 and theta2");
  SjaParameters theta = nominal_point(s);
  if (!deviation.empty()) {
    theta = point_from_deviation(s, vector_of(deviation), "deviation");
  } else if (!theta1.empty()) {
    theta.theta1 = vector_of(theta1);
    theta.theta2 = vector_of(theta2);
    validate_point(s, theta, "theta1", "theta2");
  }
  return run_released<Output>(
      [c, theta](Progress&) { return Output{json_text(certification_json(c.scenario, analyze(c.scenario, theta))), {}}; },
      py::none());
}

Output run_certify(const Configuration& c, std::optional<double> deviation, double tolerance, long max_boxes,
                   const py::object& progress) {
  if (deviation && !(*deviation >= 0.0 && *deviation <= 0.999999))
    throw InputError("deviation", fmt::format("{} must lie in [0, 0.999999]", *deviation));
  if (!(tolerance >= 1e-12 && tolerance <= 0.5))
    throw InputError("tolerance", fmt::format("{} must lie in [1e-12, 0.5]", tolerance));
  if (max_boxes < 1 || max_boxes > 1'000'000'000)
    throw InputError("max_boxes", fmt::format("{} must lie in [1, 1000000000]", max_boxes));
  return run_released<Output>(
      [c, deviation, tolerance, max_boxes](Progress& p) {
        const Scenario& s = c.scenario;
        BoxCertificationOptions bo;
        bo.deviation = deviation;
        bo.p_star.tolerance = tolerance;
        bo.p_star.max_boxes = max_boxes;
        bo.progress = [&p](int done, int total) { p(done, total); };
        return Output{json_text(certify_json(s, certify(EnvelopeAnalyzer(s), bo))), {}};
      },
      progress);
}

Output run_envelope(const Configuration& c, std::optional<double> max_deviation, std::optional<int> steps,
                    std::optional<long> samples, std::optional<std::uint64_t> seed, bool simulate_levels,
                    std::optional<int> cases, int threads, bool allow_unstable_step, const py::object& progress) {
  EnvelopeOptions eo;
  if (max_deviation) {
    if (!(*max_deviation > 0.0 && *max_deviation < 1.0))
      throw InputError("max_deviation", fmt::format("{} must lie in (0, 1)", *max_deviation));
    eo.max_deviation = *max_deviation;
  }
  if (steps) {
    if (*steps < 1 || *steps > 10'000) throw InputError("steps", fmt::format("{} must lie in [1, 10000]", *steps));
    eo.steps = *steps;
  }
  if (samples) {
    if (*samples < 1) throw InputError("samples", fmt::format("{} must be positive", *samples));
    eo.samples = *samples;
  }
  if (seed) eo.seed = *seed;
  if (cases && !simulate_levels) throw InputError("cases", "needs simulate=True");
  if (cases) {
    if (*cases < 1) throw InputError("cases", fmt::format("{} must be positive", *cases));
    eo.simulation_cases = *cases;
  }
  if (threads < 0) throw InputError("threads", fmt::format("{} is negative (0: every core)", threads));
  eo.simulate = simulate_levels;
  eo.threads = threads;
  eo.run = c.run;
  if (eo.simulate) check_step(c.scenario, eo.run.simulation, allow_unstable_step);
  eo.p_star.max_deviation = std::max(eo.p_star.max_deviation, eo.max_deviation);
  return run_released<Output>(
      [c, eo](Progress& p) mutable {
        const Scenario& s = c.scenario;
        const EnvelopeAnalyzer analyzer(s);
        eo.progress = [&p](int done, int total) { p(done, total); };
        const EnvelopeResult r = analyzer.sweep(eo);
        return Output{json_text(envelope_json(s, r)), {}};
      },
      progress);
}

Output run_design(const Configuration& c, bool orderings, bool allocation, bool validate, std::optional<int> cases,
                  std::optional<std::uint64_t> seed, std::optional<int> evaluations, int threads,
                  bool allow_unstable_step, const py::object& progress) {
  if (!orderings && !allocation) throw InputError("orderings/allocation", "at least one of the two searches");
  if (evaluations && !allocation)
    throw InputError("evaluations", "only with the allocation search: the orderings alone make no evaluations");
  if (cases && !validate) throw InputError("cases", "needs validate=True");
  DesignOptions d;
  d.orderings = orderings;
  d.allocation = allocation;
  d.validate = validate;
  if (cases) {
    if (*cases < 1 || *cases > 1'000'000) throw InputError("cases", fmt::format("{} must lie in [1, 1000000]", *cases));
    d.validation_cases = *cases;
  }
  if (seed) d.seed = *seed;
  if (evaluations) {
    if (*evaluations < 1) throw InputError("evaluations", fmt::format("{} must be positive", *evaluations));
    d.optimizer.global_max_evaluations = *evaluations;
  }
  if (threads < 0) throw InputError("threads", fmt::format("{} is negative (0: every core)", threads));
  d.threads = threads;
  d.run = c.run;
  if (d.validate) check_step(c.scenario, d.run.simulation, allow_unstable_step);
  return run_released<Output>(
      [c, d](Progress& p) mutable {
        const Scenario& s = c.scenario;
        d.progress = [&p](int done, int total) { p(done, total); };
        const DesignResult r = design(s, d);
        Output out{json_text(design_json(s, r)), {}};
        out.files = {{"scenario.toml", configuration_to_toml(design_configuration(c, r))}, {"design.json", out.json}};
        return out;
      },
      progress);
}

Output run_region(const Configuration& c, std::optional<std::tuple<double, double, int>> ks_scale,
                  std::optional<int> axis, std::optional<int> directions, std::optional<double> beta_margin,
                  const std::vector<double>& deviation, int threads, bool basin, const py::object& progress) {
  const Scenario& s = c.scenario;
  RegionSweepOptions ro = region_sweep_options(c.run);
  if (ks_scale) std::tie(ro.scale_min, ro.scale_max, ro.scale_steps) = *ks_scale;
  if (axis) {
    if (*axis < 1 || *axis > s.n()) throw InputError("axis", fmt::format("{} is not a state index (1..{})", *axis, s.n()));
    ro.axis = *axis - 1;
  }
  if (directions && !basin) throw InputError("directions", "not with basin=False (no basin search)");
  if (directions) {
    if (*directions < 1 || *directions > 100'000)
      throw InputError("directions", fmt::format("{} must lie in [1, 100000]", *directions));
    ro.settings.directions = *directions;
  }
  if (beta_margin && !(*beta_margin > 1.0)) throw InputError("beta_margin", fmt::format("{} must be above 1", *beta_margin));
  ro.beta_margin = beta_margin;
  if (!deviation.empty()) ro.deviation = vector_of(deviation);
  if (threads < 0) throw InputError("threads", fmt::format("{} is negative (0: every core)", threads));
  ro.threads = threads;
  ro.basins = basin ? RegionBasins::Simulate : RegionBasins::Skip;
  ro.validate(s);
  return run_released<Output>(
      [c, ro](Progress& p) mutable {
        const Scenario& s = c.scenario;
        ro.progress = [&p](std::int64_t done, std::int64_t total) {
          p(static_cast<double>(done), static_cast<double>(total));
        };
        const RegionSweepResult r = sweep_region(s, ro);
        Output out{json_text(region_json(s, r)), {}};
        out.files = {{"region.json", out.json}, {"region.csv", region_csv(r)}};
        for (auto& f : region_figures(s, r)) out.files.push_back(std::move(f));
        return out;
      },
      progress);
}

}  // namespace sjacert::python
