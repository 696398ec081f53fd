#pragma once
/// The public API of sjacert in one include: <sjacert/sjacert.hpp>.
///
///     #include <sjacert/sjacert.hpp>
///     const sjacert::Scenario s = sjacert::load_preset("bantam");
///     const sjacert::CertificationResult r = sjacert::certify(s, sjacert::nominal_point(s));
///
/// Link the CMake target sjacert::sjacert (find_package(sjacert CONFIG REQUIRED)).

#include "model/allocation.hpp"
#include "model/configuration.hpp"
#include "model/enum_names.hpp"
#include "model/gust.hpp"
#include "model/input_error.hpp"
#include "model/presets.hpp"
#include "model/reference.hpp"
#include "model/run_settings.hpp"
#include "model/scenario.hpp"
#include "model/scenario_io.hpp"
#include "model/sja_actuator.hpp"
#include "model/state_order.hpp"
#include "solvers/st_decomposition.hpp"
#include "analysis/batch_simulation.hpp"
#include "analysis/certification.hpp"
#include "analysis/design.hpp"
#include "analysis/envelope.hpp"
#include "analysis/failure_probability.hpp"
#include "analysis/monte_carlo.hpp"
#include "analysis/parameter_point.hpp"
#include "analysis/review.hpp"
#include "analysis/simulation.hpp"
#include "reports/version.hpp"
