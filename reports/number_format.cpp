#include "reports/number_format.hpp"

#include <cmath>

#include <fmt/format.h>

#include "model/validation.hpp"

namespace sjacert {

std::string format_json_value(const nlohmann::json& v, int digits) {
  if (v.is_null()) return "n/a";
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
  if (v.is_number()) {
    const double d = v.get<double>();
    if (std::isnan(d)) return "n/a";
    return fmt::format("{:.{}g}", d, digits);
  }
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

std::string toml_number(double v) {
  std::string s = format_value(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string toml_vector(const Eigen::VectorXd& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + toml_number(v(i));
  return out + "]";
}

}  // namespace sjacert
