#include "analysis/fast_zeta.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sjacert {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

FastZetaData::FastZetaData(const DisturbanceSamples& s, Eigen::Index block)
    : status_bounded(s.status == DisturbanceStatus::Bounded), block_size(std::max<Eigen::Index>(1, block)) {
  // Centre and radius (max distance of a member sample to the centre) of consecutive ranges.
  auto ranges = [](const Eigen::MatrixXd& V, Eigen::Index size, Eigen::MatrixXd& centres, Eigen::VectorXd& radii) {
    const Eigen::Index K = V.cols(), nb = (K + size - 1) / size;
    centres.resize(V.rows(), nb);
    radii.resize(nb);
    for (Eigen::Index b = 0; b < nb; ++b) {
      const Eigen::Index k0 = b * size, len = std::min(size, K - k0);
      centres.col(b) = V.middleCols(k0, len).rowwise().mean();
      double r = 0.0;
      for (Eigen::Index k = k0; k < k0 + len; ++k) r = std::max(r, (V.col(k) - centres.col(b)).norm());
      // Rounded up (relative 1e-12 of the range's scale) so that the bound stays an upper bound.
      radii(b) = r * (1.0 + 1e-12) + 1e-12 * centres.col(b).norm();
    }
  };
  Nd = s.Nd;
  Nd_dot = s.Nd_dot;
  ranges(Nd, block_size, Nd_centres, Nd_radii);
  ranges(Nd_dot, block_size, Nd_dot_centres, Nd_dot_radii);
  ranges(Nd, block_size * kBlocksPerGroup, Nd_group_centres, Nd_group_radii);
  ranges(Nd_dot, block_size * kBlocksPerGroup, Nd_dot_group_centres, Nd_dot_group_radii);
  Nd_periodic = s.Nd_periodic;
  Nd_dot_periodic = s.Nd_dot_periodic;
  tail_Nd = s.tail_bound_Nd;
  tail_Nd_dot = s.tail_bound_Nd_dot;
}

FastZeta::FastZeta(const FastZetaData& data)
    : d_(&data), Mv_(data.Nd.rows()), MP_(data.Nd.rows(), 2),
      ub_(FastZetaData::kBlocksPerGroup),
      ubg_(std::max<Eigen::Index>(1, std::max(data.Nd_group_radii.size(), data.Nd_dot_group_radii.size()))),
      MC_(data.Nd.rows(), FastZetaData::kBlocksPerGroup),
      MG_(data.Nd.rows(), ubg_.size()),
      MB_(data.Nd.rows(), data.block_size) {}

namespace {
double sigma_two_columns(const Eigen::MatrixXd& P) {
  const double a = P.col(0).squaredNorm(), c = P.col(1).squaredNorm(), b = P.col(0).dot(P.col(1));
  const double h = 0.5 * (a - c);
  return std::sqrt(std::max(0.0, 0.5 * (a + c) + std::sqrt(h * h + b * b)));
}
}  // namespace

FastZeta::Values FastZeta::operator()(const Eigen::Ref<const Eigen::MatrixXd>& M, double sigma_bound) {
  Values v;
  if (!d_->status_bounded) {
    v.zeta_Nd1 = v.zeta_Nd1_dot = kInf;
    return v;
  }
  const double norm_F = M.norm();
  const Eigen::Index bs = d_->block_size;
  auto one = [&](const Eigen::MatrixXd& V, const Eigen::MatrixXd& C, const Eigen::VectorXd& R,
                 const Eigen::MatrixXd& CG, const Eigen::VectorXd& RG, const Eigen::MatrixXd& P, double tau) {
    MP_.noalias() = M * P;
    const double tail = sigma_two_columns(MP_) + norm_F * tau;
    // Upper bound of max over a range of ‖M v‖: ‖M c‖ + σ r.  Two levels: groups of blocks,
    // then the blocks of the groups that may still hold the max, then their samples.
    const Eigen::Index nb = R.size(), ng = RG.size(), K = V.cols(), G = FastZetaData::kBlocksPerGroup;
    MG_.leftCols(ng).noalias() = M * CG;
    Eigen::Index first = -1;
    double top = -1.0;
    for (Eigen::Index g = 0; g < ng; ++g) {
      ubg_(g) = MG_.col(g).norm() + sigma_bound * RG(g);
      if (ubg_(g) > top) { top = ubg_(g); first = g; }
    }
    double best2 = 0.0;
    long visited = 0;
    auto scan_group = [&](Eigen::Index g) {
      const Eigen::Index b0 = g * G, nbg = std::min(G, nb - b0);
      MC_.leftCols(nbg).noalias() = M * C.middleCols(b0, nbg);
      for (Eigen::Index i = 0; i < nbg; ++i) ub_(i) = MC_.col(i).norm() + sigma_bound * R(b0 + i);
      // The block with the largest bound first, so that the running max is high early.
      Eigen::Index order_first = 0;
      ub_.head(nbg).maxCoeff(&order_first);
      for (Eigen::Index t = -1; t < nbg; ++t) {
        const Eigen::Index i = t < 0 ? order_first : t;
        if (t >= 0 && i == order_first) continue;
        if (ub_(i) < std::max(std::sqrt(best2), tail)) continue;
        const Eigen::Index k0 = (b0 + i) * bs, len = std::min(bs, K - k0);
        MB_.leftCols(len).noalias() = M * V.middleCols(k0, len);
        best2 = std::max(best2, MB_.leftCols(len).colwise().squaredNorm().maxCoeff());
        visited += static_cast<long>(len);
      }
    };
    if (first >= 0) scan_group(first);
    for (Eigen::Index g = 0; g < ng; ++g)
      if (g != first && ubg_(g) >= std::max(std::sqrt(best2), tail)) scan_group(g);
    v.visited = std::max(v.visited, visited);
    return std::max(std::sqrt(best2), tail);
  };
  v.zeta_Nd1 = one(d_->Nd, d_->Nd_centres, d_->Nd_radii, d_->Nd_group_centres, d_->Nd_group_radii, d_->Nd_periodic,
                   d_->tail_Nd);
  v.zeta_Nd1_dot = one(d_->Nd_dot, d_->Nd_dot_centres, d_->Nd_dot_radii, d_->Nd_dot_group_centres,
                       d_->Nd_dot_group_radii, d_->Nd_dot_periodic, d_->tail_Nd_dot);
  return v;
}

}  // namespace sjacert
