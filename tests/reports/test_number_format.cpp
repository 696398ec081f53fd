// The number formatting of every report: printf's %g digits, the names of NaN and ±∞ per
// style, the shortest round trip, and JSON values as the review report reads them.
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include <catch2/catch.hpp>

#include "reports/number_format.hpp"

using namespace sjacert;

namespace {
/// printf's own %.*g: the definition format_number follows.
std::string printf_g(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}
}  // namespace

TEST_CASE("format_number writes printf's %g and names the non-finite values", "[number_format]") {
  for (const double v : {0.0, 1.0, -2.5, 0.1, 1.0 / 3.0, 123456789.0, 1e-7, -6.02e23, 5e-324})
    for (const int digits : {1, 3, 4, 6, 10, 17}) {
      INFO(v << " with " << digits << " digits");
      CHECK(format_number(v, digits) == printf_g(v, digits));
      CHECK(format_number(v, digits, kCellNonFinite) == printf_g(v, digits));
    }
  CHECK(format_number(1.0 / 3.0) == "0.333333");  // six digits unless told
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(format_number(nan) == "n/a");
  CHECK(format_number(inf) == "+inf");
  CHECK(format_number(-inf) == "-inf");
  CHECK(format_number(nan, 4, kCellNonFinite) == "-");
  CHECK(format_number(inf, 4, kCellNonFinite) == "inf");
  CHECK(format_number(-inf, 4, kCellNonFinite) == "-inf");
}

TEST_CASE("format_shortest reads back to the same double", "[number_format]") {
  for (const double v : {0.1, 1.0 / 3.0, 2.0 / 3.0 * 1e-300, 1e21, -123.456}) {
    const std::string s = format_shortest(v);
    CHECK(std::stod(s) == v);
    CHECK(s.size() <= printf_g(v, 17).size());  // never longer than 17 digits
  }
  CHECK(format_shortest(0.1) == "0.1");
  CHECK(format_shortest(std::numeric_limits<double>::quiet_NaN(), kCellNonFinite) == "-");
}

TEST_CASE("format_json_value: null, booleans, integers, numbers, strings, structures", "[number_format]") {
  using nlohmann::json;
  CHECK(format_json_value(json(nullptr)) == "n/a");
  CHECK(format_json_value(json(true)) == "yes");
  CHECK(format_json_value(json(false)) == "no");
  CHECK(format_json_value(json(12345678901LL)) == "12345678901");  // integers exactly, not %g
  CHECK(format_json_value(json(7u)) == "7");
  CHECK(format_json_value(json(1.0 / 3.0), 4) == printf_g(1.0 / 3.0, 4));
  CHECK(format_json_value(json(std::numeric_limits<double>::quiet_NaN())) == "n/a");
  CHECK(format_json_value(json("text")) == "text");
  CHECK(format_json_value(json::array({1, 2})) == "[1,2]");
}
