#include "model/number_text.hpp"

#include <cmath>

#include <fmt/format.h>

namespace sjacert {

namespace {

std::string non_finite(double v, const NonFiniteNames& names) {
  return std::string(std::isnan(v) ? names.nan : v > 0 ? names.plus_inf : names.minus_inf);
}

}  // namespace

std::string format_number(double v, int digits, const NonFiniteNames& names) {
  if (!std::isfinite(v)) return non_finite(v, names);
  return fmt::format("{:.{}g}", v, digits);
}

std::string format_shortest(double v, const NonFiniteNames& names) {
  if (!std::isfinite(v)) return non_finite(v, names);
  return fmt::format("{}", v);
}

}  // namespace sjacert
