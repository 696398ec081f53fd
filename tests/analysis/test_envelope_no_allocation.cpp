// The hot loops of the box analysis do not allocate: the interval LDU enclosure (every box of
// the branch and bound) and the ζ evaluator (the point path: test_point_no_allocation.cpp).
// Allocations are counted by tests/support/allocation_counter.cpp.
#include <catch2/catch.hpp>

#include "support/allocation_counter.hpp"

#include "analysis/box/envelope.hpp"
#include "model/allocation.hpp"
#include "model/scenario_io.hpp"
#include "solvers/interval_ldu.hpp"

using namespace sjacert;

TEST_CASE("interval LDU enclosures and the zeta evaluator do not allocate", "[envelope][alloc]") {
  const Scenario s = load_preset("bantam");
  const EnvelopeAnalyzer an(s);
  IntervalLdu ldu(s.B, allocation_matrix(s));
  ZetaEvaluator zeta(an.zeta_blocks());
  Eigen::VectorXd lo = Eigen::VectorXd::Constant(s.m(), 0.9), hi = Eigen::VectorXd::Constant(s.m(), 1.1);
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(s.n(), s.n()) * 1.3;
  zeta(M);  // warm-up
  double sink = 0.0;
  const long before = heap_allocations();
  for (int k = 0; k < 200; ++k) {
    lo(k % s.m()) = 0.9 + 0.0001 * k;
    sink += ldu.enclose(lo.data(), hi.data(), SInverse::Enclose).epsilon.lo;
    sink += zeta(M).zeta_Nd1;
  }
  CHECK(heap_allocations() - before == 0);
  CHECK(std::isfinite(sink));
}
