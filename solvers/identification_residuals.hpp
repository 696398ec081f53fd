#pragma once
/// Residual blocks of the SJA identification, differentiated automatically (ceres::Jet) from
/// the templated model of model/: the SJA curve (2) for bench samples and the open-loop plant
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

/// Output error of one log segment: parameter blocks [θ1 (m)], [θ2 (m)], [s (1)], [x(t_0) (n)];
/// residuals x̂(t_k) − x_k for every sample k of the segment (K·n, sample-major), x̂ from
/// predict_open_loop (model/open_loop_plant.hpp).  `x_measured` is K×n.
std::shared_ptr<const ResidualFunction> open_loop_segment_residual(
    std::shared_ptr<const OpenLoopSegment> segment, Eigen::MatrixXd x_measured);

}  // namespace sjacert
