#include "model/validation.hpp"

#include <cmath>

#include <fmt/format.h>

#include "model/input_error.hpp"

namespace sjacert {

std::string format_value(double value) { return fmt::format("{}", value); }

void fail_constraint(std::string_view where, std::string_view key, std::string_view value,
                     std::string_view constraint) {
  if (where.empty()) throw InputError::option(std::string(key), fmt::format(" = {}: {}", value, constraint));
  throw InputError(std::string(where), fmt::format("{} = {}: {}", key, value, constraint));
}

void fail_constraint(std::string_view where, std::string_view key, double value, std::string_view constraint) {
  fail_constraint(where, key, format_value(value), constraint);
}

void require_positive(std::string_view where, std::string_view key, double value) {
  if (!(value > 0.0 && std::isfinite(value))) fail_constraint(where, key, value, "must be positive and finite");
}

void require_non_negative(std::string_view where, std::string_view key, double value) {
  if (!(value >= 0.0 && std::isfinite(value))) fail_constraint(where, key, value, "must be >= 0 and finite");
}

void require_finite(std::string_view where, std::string_view key, double value) {
  if (!std::isfinite(value)) fail_constraint(where, key, value, "must be finite");
}

void require_at_least(std::string_view where, std::string_view key, double value, double minimum) {
  if (!(value >= minimum)) fail_constraint(where, key, value, fmt::format("must be >= {}", format_value(minimum)));
}

void require_in(std::string_view where, std::string_view key, double value, double lo, double hi,
                std::string_view interval_text) {
  if (!(value > lo && value <= hi)) fail_constraint(where, key, value, interval_text);
}

}  // namespace sjacert
