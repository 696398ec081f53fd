#pragma once
/// Eigen ↔ JSON helpers shared by the report renderers.

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "model/enum_names.hpp"

namespace sjacert {

/// A vector as a JSON array; non-finite entries become null (JSON has no inf/NaN).
nlohmann::json to_json(const Eigen::VectorXd& v);
/// A matrix as an array of rows.
nlohmann::json to_json(const Eigen::MatrixXd& M);
/// A number, or null when it is not finite.
nlohmann::json number_or_null(double value);

/// Enums serialize as their stable identifier from the enum's one name table
/// (model/enum_names.hpp); nlohmann finds these by argument-dependent lookup.
template <NamedEnum E>
void to_json(nlohmann::json& j, E value) {
  j = std::string(to_string(value));
}
template <NamedEnum E>
void from_json(const nlohmann::json& j, E& value) {
  const auto v = enum_from_string<E>(j.get<std::string>());
  if (!v) throw nlohmann::json::other_error::create(501, "unknown enum value '" + j.get<std::string>() + "'", &j);
  value = *v;
}

}  // namespace sjacert
