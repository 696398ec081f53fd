#include "analysis/rigorous_bounders.hpp"

#include <algorithm>
#include <limits>

namespace sjacert {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

DominanceBounder::DominanceBounder(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K)
    : ldu_(B, K), m_(static_cast<int>(B.cols())) {}

void DominanceBounder::operator()(const double* lo, const double* hi, BoxBound& out) {
  const LduBoxEnclosure& e = ldu_.enclose(lo, hi, SInverse::Skip);
  if (e.pivots == PivotStatus::Positive) {
    out.lower = e.epsilon.lo;
    for (int j = 0; j < m_; ++j) {
      bool up = true, down = true;
      for (int i = 0; i + 1 < e.n; ++i) {
        const Interval& g = e.margin_gradient[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
        up = up && g.lo >= 0.0;
        down = down && g.hi <= 0.0;
      }
      out.monotone[static_cast<std::size_t>(j)] = (up && e.n > 1) ? 1 : (down && e.n > 1) ? -1 : 0;
    }
  } else {
    out.lower = -kInf;
  }
  const LduBoxEnclosure& p = ldu_.enclose(out.point.data(), out.point.data(), SInverse::Skip);
  out.upper = p.pivots == PivotStatus::Positive ? p.epsilon.hi
              : p.pivots == PivotStatus::NotPositive ? -kInf : kInf;
}

const LduBoxEnclosure& DominanceBounder::at_point(const Eigen::VectorXd& lambda) {
  return ldu_.enclose(lambda.data(), lambda.data(), SInverse::Skip);
}

BetaBounder::BetaBounder(const Eigen::MatrixXd& B, const Eigen::MatrixXd& K, const ZetaBlocks& blocks, double gamma)
    : ldu_(B, K), zeta_(blocks), gamma_(gamma), Mc_(B.rows(), B.rows()) {}

Interval BetaBounder::beta_range(const LduBoxEnclosure& e) {
  const int n = e.n;
  Interval rf2(0.0);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const Interval& s = e.S_inv_at(a, b);
      const double c = s.mid();
      Mc_(a, b) = c;
      const double r = next_up(std::max(s.hi - c, c - s.lo));
      rf2 += sqr(Interval(r));
    }
  const Interval rf = sqrt(rf2);
  const ZetaEvaluator::Values z = zeta_(Mc_);
  const Interval rel(1.0 - kZetaRoundingAllowance, 1.0 + kZetaRoundingAllowance);
  const Interval z1 = Interval(z.zeta_Nd1) * rel + Interval(-1.0, 1.0) * (rf * Interval(zeta_.blocks().Nd.lipschitz));
  const Interval z2 =
      Interval(z.zeta_Nd1_dot) * rel + Interval(-1.0, 1.0) * (rf * Interval(zeta_.blocks().Nd_dot.lipschitz));
  const Interval zz1{std::max(0.0, z1.lo), z1.hi}, zz2{std::max(0.0, z2.lo), z2.hi};
  return (zz1 + zz2 / gamma_) / e.epsilon;
}

void BetaBounder::operator()(const double* lo, const double* hi, BoxBound& out) {
  const LduBoxEnclosure& e = ldu_.enclose(lo, hi, SInverse::Enclose);
  out.lower = (e.pivots == PivotStatus::Positive && e.epsilon.lo > 0.0) ? -beta_range(e).hi : -kInf;
  const LduBoxEnclosure& p = ldu_.enclose(out.point.data(), out.point.data(), SInverse::Enclose);
  if (p.pivots == PivotStatus::NotPositive) out.upper = -kInf;
  else if (p.pivots == PivotStatus::Unknown) out.upper = kInf;
  else if (p.epsilon.hi <= 0.0) out.upper = -kInf;  // ε ≤ 0 proven: β_required undefined
  else if (p.epsilon.lo <= 0.0) out.upper = kInf;
  else out.upper = -beta_range(p).lo;
}

}  // namespace sjacert
