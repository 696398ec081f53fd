// The name tables of the solvers and analysis enums (model/enum_names.hpp protocol): one entry
// per enumerator, in enumerator order, identifiers unique and lower-case, and each round-trips
// through enum_from_string.
#include <catch2/catch.hpp>

#include <set>
#include <string>

#include "analysis/certificate/certification.hpp"
#include "analysis/box/design.hpp"
#include "analysis/box/envelope.hpp"
#include "model/enum_names.hpp"
#include "solvers/branch_and_bound.hpp"
#include "solvers/global_minimize.hpp"
#include "solvers/interval_ldu.hpp"
#include "solvers/ldu_recurrence.hpp"
#include "solvers/matrix_exponential.hpp"
#include "solvers/st_decomposition.hpp"

using namespace sjacert;

namespace {
template <class E>
void check_table() {
  const auto& table = enum_names(E{});
  std::set<std::string_view> seen;
  for (std::size_t i = 0; i < table.size(); ++i) {
    const auto& [value, name] = table[i];
    INFO(std::string(name));
    CHECK(static_cast<std::size_t>(value) == i);
    CHECK(seen.insert(name).second);
    CHECK(!name.empty());
    CHECK(name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") == std::string_view::npos);
    CHECK(to_string(value) == name);
    CHECK(enum_from_string<E>(name) == value);
  }
}
}  // namespace

TEST_CASE("every enum of solvers/ and of the certification analyses has a complete name table", "[enums]") {
  check_table<StStatus>();
  check_table<PivotStatus>();
  check_table<SInverse>();
  check_table<ExponentialMethod>();
  check_table<BranchAndBoundStatus>();
  check_table<GlobalAlgorithm>();
  check_table<LocalAlgorithm>();
  check_table<GlobalMinimizeStatus>();
  check_table<DisturbanceStatus>();
  check_table<DominanceStatus>();
  check_table<ScalingStatus>();
  check_table<CertificationStatus>();
  check_table<CertificationCondition>();
  check_table<BoxMethod>();
  check_table<BoxQuantity>();
  check_table<BoxCondition>();
  check_table<BoxCheck>();
  check_table<VerifyStatus>();
  check_table<PStarStatus>();
  check_table<DesignStatus>();
  check_table<DesignKind>();
}
