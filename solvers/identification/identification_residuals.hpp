#pragma once
/// Residual blocks of the SJA identification, differentiated automatically (ceres::Jet) from
/// the templated model of model/: the SJA curve (2) for bench samples and the sampled plant
/// (1), (2), (4) for flight logs.  This is the one place where solvers/ instantiates model/
/// templates (dependency-free headers: Eigen only); the header itself shows no Ceres type.

#include <memory>

#include <Eigen/Dense>

#include "model/open_loop_plant.hpp"
#include "solvers/least_squares.hpp"

namespace sjacert {

/// One bench sample (v, u) with weight w > 0, model (2); one parameter block [θ1, θ2]:
///     f = √w (u − (θ2 − θ1/v)).
std::shared_ptr<const ResidualFunction> sja_sample_residual(double v, double u, double weight);

/// One bench sample with errors in both variables, parameter blocks [θ1, θ2] and [v*] (the
/// sample's true voltage): with κ = σ_v²/σ_u² (the stated variance ratio),
///     f = √w [u − (θ2 − θ1/v*),  (v − v*)/√κ].
std::shared_ptr<const ResidualFunction> sja_sample_residual_eiv(double v, double u, double weight,
                                                                double variance_ratio);

/// One-step prediction error of a flight log: parameter blocks [θ1 (m)], [θ2 (m)], [s (1)];
/// residuals x̂_{k+1|k} − x_{k+1} for every interval k (n(K−1), interval-major), x̂ from
/// predict_one_step (model/open_loop_plant.hpp).
std::shared_ptr<const ResidualFunction> one_step_residual(std::shared_ptr<const SampledLog> log);

}  // namespace sjacert
