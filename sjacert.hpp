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
#include "analysis/simulation/batch_simulation.hpp"
#include "analysis/certificate/certification.hpp"
#include "analysis/box/design.hpp"
#include "analysis/box/envelope.hpp"
#include "analysis/simulation/failure_probability.hpp"
#include "analysis/simulation/monte_carlo.hpp"
#include "analysis/certificate/parameter_point.hpp"
#include "analysis/review/review.hpp"
#include "analysis/simulation/simulation.hpp"
#include "reports/version.hpp"
