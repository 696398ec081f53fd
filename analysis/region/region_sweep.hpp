#pragma once
/// The attraction region versus k_s (issue 8): for k_s = c·k_s0 over a log range of c (or one
/// diagonal entry at a time), the certified radius at the analysis point and its sampled worst
/// case over the box (analysis/region/attraction_region.hpp, the paper's (46) and the W test), the
/// basin found by simulation at the analysis point and at the box's worst point
/// (analysis/region/basin.hpp), the simulated guard limit (analysis/region/guard_clip.hpp) and
/// the ratio basin min / certified radius, and the peak |u| and clipped time of the scenario's own run.
///
/// One controller per scale: k_s(c) and one β for the whole sweep — the configured β, or with
/// beta_margin F, β_ii = F·β_required at the analysis point (β_required does not depend on k_s).
/// The box's points are analysed with that same β, so (33) can fail at some of them; the
/// sampled box maximum of β_required is reported so that the F the box needs is known.
///
/// What the derivation predicts (and what the results show, see the header of
/// attraction_region.hpp): with ρ_f = 0 neither c_guard nor V(0) depends on k_s, so the
/// certified radius is none outside the scalings where (46) (resp. W ≻ 0) holds and the same
/// number inside; with ρ_f > 0 the Lyapunov limit s* grows with λ_min(k_s) as (48) says until
/// the guard limit binds.  The exact ends of the scaling windows of (46) and W at the analysis
/// point come from analysis/certificate/gain_conditions (uniform scaling only, i.e. without axis).
///
/// Threads: the box points, the scales and the simulations (flattened: scale × point ×
/// direction) run through sjacert::parallel_for; results are identical for any thread count.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "analysis/region/attraction_region.hpp"
#include "analysis/region/basin.hpp"
#include "analysis/region/guard_clip.hpp"
#include "model/run_settings.hpp"
#include "model/scenario.hpp"

namespace sjacert {

/// Whether the sweep simulates the basins (Skip: certificates and the reference run only).
enum class RegionBasins { Simulate, Skip };
inline constexpr std::array<std::pair<RegionBasins, std::string_view>, 2> kRegionBasinsNames{
    {{RegionBasins::Simulate, "simulate"}, {RegionBasins::Skip, "skip"}}};
constexpr const auto& enum_names(RegionBasins) { return kRegionBasinsNames; }

struct RegionSweepOptions {
  RegionSettings settings;         ///< ρ_f, basin directions, seed, tolerances, box samples
  SimulationSettings simulation;   ///< integration of every simulation
  ConvergenceCriterion criterion;  ///< the Monte Carlo criterion
  double scale_min = 1.0;          ///< c of the first point (the configured k_s)
  double scale_max = 1e6;          ///< c of the last point
  int scale_steps = 13;            ///< log-spaced scales (scale_min alone when 1)
  std::optional<int> axis;         ///< 0-based: scale only k_s[axis]; nullopt: all of k_s
  std::optional<double> beta_margin;         ///< F > 1: β_ii = F·β_required (not the paper's β)
  std::optional<Eigen::VectorXd> deviation;  ///< analysis point θ̂∘(1 + d); nullopt: θ̂
  RegionBasins basins = RegionBasins::Simulate;
  /// The runs (basins, guard clips, reference runs) on the batched kernel wherever their method
  /// runs there (the default); false: one simulate() per run, the reference path (the same
  /// results, bit for bit; for tests and benchmarks).
  bool batched = true;
  int threads = 0;                 ///< 0: every hardware thread
  /// (done, total) over the box points, scales and simulation searches; never concurrently.
  std::function<void(std::int64_t, std::int64_t)> progress;

  /// Throws InputError naming the field (the scenario gives the sizes).
  void validate(const Scenario& scenario) const;
};

/// The options of a configuration's run settings.
RegionSweepOptions region_sweep_options(const RunSettings& run);

/// The scenario's own run (its x0) at the analysis point with the scale's gains.
struct ReferenceRun {
  SimulationStatus status = SimulationStatus::Completed;
  bool converged = false;
  double peak_u = 0.0;        ///< deg
  double clipped_time = 0.0;  ///< s during which the guard clipped some array
  double tail_max_error = 0.0;
  double step = 0.0;          ///< step used, s
  Integrator method = Integrator::Rk4;  ///< integrator used (basin_step)
};

struct RegionScalePoint {
  double scale = 1.0;
  Eigen::VectorXd k_s;
  CertifiedSet point_paper, point_W;   ///< at the analysis point
  BoxRegionResult box_paper, box_W;    ///< sampled worst case over the box
  std::int64_t worst_index = -1;       ///< box point of the worst case (W test ranking)
  SjaParameters worst_theta;
  std::optional<BasinResult> basin;        ///< at the analysis point
  std::optional<BasinResult> basin_worst;  ///< at the box's worst point
  std::optional<ReferenceRun> reference;   ///< nullopt: even the exponential step exceeds the run budget
  /// How conservative the certificate is: basin min / certified radius at the analysis point, for
  /// the (46) and the W set (nullopt where either is missing; a basin at the search limit makes
  /// the ratio a lower bound, conservatism_lower_bound).
  std::optional<double> conservatism_paper, conservatism_W;
  bool conservatism_lower_bound = false;
  /// The simulated guard limit at the analysis point (analysis/region/guard_clip.hpp), along the
  /// basin's directions; nullopt where the basin was not simulated.
  std::optional<GuardClipResult> guard_clip;
};

enum class RegionSweepStatus {
  Certified,     ///< some scale has a certified set at the analysis point (either test)
  NotCertified,  ///< no scale does
};
inline constexpr std::array<std::pair<RegionSweepStatus, std::string_view>, 2> kRegionSweepStatusNames{
    {{RegionSweepStatus::Certified, "certified"}, {RegionSweepStatus::NotCertified, "not_certified"}}};
constexpr const auto& enum_names(RegionSweepStatus) { return kRegionSweepStatusNames; }

/// The exact scaling window of one test at the analysis point (uniform scaling, ρ_f(0) = 0).
struct ScaleThreshold {
  bool available = false;  ///< false with axis or ρ_f(0) > 0 (then only the grid says)
  double lower = 0.0;      ///< the test passes for c in (lower, upper)
  double upper = 0.0;      ///< +∞ when unbounded
  bool none = false;       ///< no c passes
  std::string message;
};

struct RegionSweepResult {
  RegionSweepStatus status = RegionSweepStatus::NotCertified;
  std::string message;
  SjaParameters theta;               ///< the analysis point
  RegionPoint point;                 ///< its k_s-independent certificate
  Eigen::VectorXd k_s0;              ///< the scenario's k_s
  /// The scenario's controller is sampled (controller.sample_period, delay): the certificate and
  /// the basin are of the continuous controller, which its reports say.
  bool sampled_controller = false;
  Eigen::VectorXd beta;              ///< the β analysed and simulated
  BetaSource beta_source = BetaSource::Configured;
  double beta_margin = 0.0;          ///< F (0 when Configured)
  double beta_required = 0.0;        ///< (33) at the analysis point
  double beta_required_box_max = 0.0;  ///< sampled max over the box (+∞ if some point has ε ≤ 0)
  std::int64_t box_vertices = 0, box_uniform = 0;
  std::uint64_t seed = 0;
  std::optional<int> axis;
  std::vector<double> rho_f;
  std::vector<RegionScalePoint> points;
  /// The smallest grid scale with a certified set at the analysis point (paper / W test).
  std::optional<double> first_certified_scale, first_certified_scale_W;
  std::optional<double> first_certified_scale_box, first_certified_scale_box_W;
  ScaleThreshold threshold_paper, threshold_W;  ///< exact windows of (46) and W at the point
  /// The grid scale that maximizes the basin minimum at the analysis point (the smallest one on
  /// ties); nullopt when the basins were skipped.
  std::optional<double> best_scale;
  double best_basin_min = 0.0;
  bool best_beyond_limit = false;    ///< that minimum is the search limit (the basin is larger)
  RadiusMethod radius_method = RadiusMethod::SignPatterns;
  std::string sampling_message;      ///< how ζ was sampled in time
  Eigen::Index time_samples = 0;
  int threads_used = 0;
  BasinOptions basin_options;        ///< how the basins were searched
};

/// Runs the sweep.  Throws InputError for invalid options.  `prepared`, when given, is
/// `scenario` prepared with the default sampling (prepare_scenario): the certificates are views
/// of it (a review shares its own) instead of a preparation of their own, with the same numbers.
RegionSweepResult sweep_region(const Scenario& scenario, const RegionSweepOptions& options,
                               std::shared_ptr<const PreparedScenario> prepared = nullptr);

/// The grid c_k of the options (log-spaced).
std::vector<double> region_scales(const RegionSweepOptions& options);
/// k_s0 scaled by c (all entries, or only `axis`).
Eigen::VectorXd scaled_ks(const Eigen::VectorXd& k_s0, double c, std::optional<int> axis);

}  // namespace sjacert
