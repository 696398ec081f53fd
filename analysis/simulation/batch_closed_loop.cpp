#include "analysis/simulation/batch_closed_loop.hpp"

#include <cassert>

#include "model/allocation.hpp"

namespace sjacert {

namespace {

std::vector<double> row_major(const Eigen::MatrixXd& M) {
  std::vector<double> v(static_cast<std::size_t>(M.size()));
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(v.data(), M.rows(), M.cols()) = M;
  return v;
}

std::vector<double> values(const Eigen::VectorXd& x) { return {x.data(), x.data() + x.size()}; }

}  // namespace

BatchClosedLoop::BatchClosedLoop(const Scenario& s)
    : n_(s.n()),
      m_(s.m()),
      gamma_(s.gains.gamma),
      A_(row_major(s.A)),
      B_(row_major(s.B)),
      A_m_(row_major(s.reference.A_m)),
      B_m_(values(s.reference.B_m)),
      K_(row_major(allocation_matrix(s))),
      theta1_hat_(values(s.theta_hat.theta1)),
      theta2_hat_(values(s.theta_hat.theta2)),
      u_limit_(values(s.u_limit)),
      v_limit_(values(s.v_limit)) {
  const double sign = s.controller.mu1_sign == Mu1Sign::Convergent ? 1.0 : -1.0;
  for (int i = 0; i < n_; ++i) {
    // The same expressions as ClosedLoop, so that the values are the same bits.
    ks_plus_one_.push_back(s.gains.k_s(i) + 1.0);
    e0_.push_back(s.x0(i) - s.xm0(i));
    signed_beta_.push_back(sign * s.gains.beta(i));
    signed_beta_zero_.push_back(sign * s.gains.beta(i) * 0.0);
    gust_direction_.push_back(s.gust.enabled ? s.gust.direction(i) : 0.0);
  }
  for (int j = 0; j < m_; ++j) ceiling_.push_back(s.theta_hat.theta2(j) - s.controller.epsilon_sat);
  y0_.assign(static_cast<std::size_t>(4 * n_), 0.0);
  for (int i = 0; i < n_; ++i) {
    y0_[static_cast<std::size_t>(i)] = s.x0(i);
    y0_[static_cast<std::size_t>(n_ + i)] = s.xm0(i);
  }
}

void BatchClosedLoop::append_case(const SjaParameters& theta, std::vector<double>& lambda,
                                  std::vector<double>& theta2) const {
  assert(theta.theta1.size() == m_ && theta.theta2.size() == m_);
  for (int j = 0; j < m_; ++j) {
    lambda.push_back(theta.theta1(j) / theta1_hat_[static_cast<std::size_t>(j)]);
    theta2.push_back(theta.theta2(j));
  }
}

void BatchClosedLoop::append_initial_state(const Eigen::VectorXd& x0, std::vector<double>& y0,
                                           std::vector<double>& e0) const {
  assert(x0.size() == n_);
  for (int c = 0; c < 4 * n_; ++c) y0.push_back(c < n_ ? x0(c) : y0_[static_cast<std::size_t>(c)]);
  for (int i = 0; i < n_; ++i) e0.push_back(x0(i) - y0_[static_cast<std::size_t>(n_ + i)]);
}

batch_kernel::Model BatchClosedLoop::view() const {
  batch_kernel::Model v;
  v.n = n_;
  v.m = m_;
  v.A = A_.data();
  v.B = B_.data();
  v.A_m = A_m_.data();
  v.B_m = B_m_.data();
  v.K = K_.data();
  v.ks_plus_one = ks_plus_one_.data();
  v.e0 = e0_.data();
  v.signed_beta = signed_beta_.data();
  v.signed_beta_zero = signed_beta_zero_.data();
  v.gust_direction = gust_direction_.data();
  v.ceiling = ceiling_.data();
  v.theta1_hat = theta1_hat_.data();
  v.theta2_hat = theta2_hat_.data();
  v.y0 = y0_.data();
  v.u_limit = u_limit_.empty() ? nullptr : u_limit_.data();
  v.v_limit = v_limit_.empty() ? nullptr : v_limit_.data();
  v.gamma = gamma_;
  return v;
}

}  // namespace sjacert
