#pragma once
/// Eigen ↔ JSON helpers shared by the report renderers.

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

namespace sjacert {

/// A vector as a JSON array; non-finite entries become null (JSON has no inf/NaN).
nlohmann::json to_json(const Eigen::VectorXd& v);
/// A matrix as an array of rows.
nlohmann::json to_json(const Eigen::MatrixXd& M);
/// A number, or null when it is not finite.
nlohmann::json number_or_null(double value);

}  // namespace sjacert
