#include "armctl/ident/chain_base_parameters.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "armctl/linalg/decompositions.hpp"

namespace armctl::ident {

namespace {

// "link3.m", "link3.hx", ..., "joint3.damping": a parameter's name by its index in theta.
std::string ParameterName(int index, int joints) {
  static constexpr const char* kLink[] = {"m",   "hx",  "hy",  "hz",  "Ixx",
                                          "Ixy", "Ixz", "Iyy", "Iyz", "Izz"};
  const int p = model::kParametersPerLink;
  if (index < p * joints) return fmt::format("link{}.{}", index / p + 1, kLink[index % p]);
  return fmt::format("joint{}.damping", index - p * joints + 1);
}

// The regressor stacked over random states.
Eigen::MatrixXd StackedRegressor(model::ChainDynamics& dynamics, const BaseParameterOptions& o) {
  const Eigen::Index n = dynamics.dof();
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::MatrixXd W(n * o.samples, (model::kParametersPerLink + 1) * n), Y;
  Eigen::VectorXd q(n), qd(n), qdd(n);
  for (int s = 0; s < o.samples; ++s) {
    for (int i = 0; i < n; ++i) {
      const model::JointLimits& l = dynamics.chain().joints[i].limits;
      const double lo = l.lower.value_or(-M_PI), hi = l.upper.value_or(M_PI);
      q(i) = lo + (hi - lo) * 0.5 * (unit(rng) + 1.0);
      qd(i) = o.rate * unit(rng);
      qdd(i) = o.acceleration * unit(rng);
    }
    dynamics.InverseDynamicsRegressor(q, qd, qdd, Y);
    W.middleRows(n * s, n) = Y;
  }
  return W;
}

}  // namespace

Eigen::VectorXd ChainBaseParameters::Of(const Eigen::VectorXd& theta) const {
  Eigen::VectorXd theta1(rank), theta2(static_cast<int>(dependent.size()));
  for (int k = 0; k < rank; ++k) theta1(k) = theta(independent[k]);
  for (int k = 0; k < theta2.size(); ++k) theta2(k) = theta(dependent[k]);
  return theta1 + beta * theta2;
}

Eigen::MatrixXd ChainBaseParameters::Columns(const Eigen::MatrixXd& Y) const {
  Eigen::MatrixXd out(Y.rows(), rank);
  for (int k = 0; k < rank; ++k) out.col(k) = Y.col(independent[k]);
  return out;
}

ChainBaseParameters FindBaseParameters(model::ChainDynamics& dynamics,
                                       const BaseParameterOptions& o) {
  if (o.samples < 1 || !(o.rank_tolerance > 0.0 && o.rank_tolerance < 1.0)) {
    throw std::invalid_argument("base parameters: samples >= 1 and rank_tolerance in (0, 1)");
  }
  const int n = dynamics.dof();
  const Eigen::MatrixXd W = StackedRegressor(dynamics, o);
  // QR with column pivoting: W P = Q R, |R11| decreasing.
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(W);
  const Eigen::MatrixXd R = qr.matrixR().triangularView<Eigen::Upper>();
  const double largest = std::abs(R(0, 0));
  int rank = 0;
  while (rank < std::min(R.rows(), R.cols()) &&
         std::abs(R(rank, rank)) > o.rank_tolerance * largest) {
    ++rank;
  }
  ChainBaseParameters out;
  out.rank = rank;
  const auto& perm = qr.colsPermutation().indices();
  for (int k = 0; k < W.cols(); ++k)
    (k < rank ? out.independent : out.dependent).push_back(perm(k));
  // beta = R11^-1 R12.
  const int rest = static_cast<int>(W.cols()) - rank;
  out.beta = R.topLeftCorner(rank, rank)
                 .triangularView<Eigen::Upper>()
                 .solve(R.block(0, rank, rank, rest));
  for (int k : out.independent) out.names.push_back(ParameterName(k, n));
  return out;
}

RegressorModel ChainRegressorModel(model::ChainDynamics& dynamics,
                                   const ChainBaseParameters& base) {
  RegressorModel m;
  m.joints = dynamics.dof();
  m.names = base.names;
  m.regressor = [&dynamics, base, full = Eigen::MatrixXd()](
                    const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                    Eigen::MatrixXd& Y) mutable {
    dynamics.InverseDynamicsRegressor(q, qd, qdd, full);
    Y = base.Columns(full);
  };
  return m;
}

ExcitationModel ChainExcitationModel(model::ChainDynamics& dynamics,
                                     const ChainBaseParameters& base) {
  ExcitationModel m;
  m.regressor = ChainRegressorModel(dynamics, base);
  // The feedforward a drive must give: the chain's inverse dynamics and its joints' Coulomb
  // friction (as the nonlinear plant smooths it; the regressor does not model it).
  Eigen::VectorXd friction(dynamics.dof());
  for (Eigen::Index j = 0; j < friction.size(); ++j) {
    friction(j) = dynamics.chain().joints[static_cast<size_t>(j)].friction;
  }
  m.inverse_dynamics = [&dynamics, friction, scale = model::CoulombVelocityScales(dynamics)](
                           const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                           const Eigen::VectorXd& qdd, Eigen::VectorXd& tau) {
    dynamics.InverseDynamics(q, qd, qdd, tau);
    tau += friction.cwiseProduct(qd.cwiseQuotient(scale).array().tanh().matrix());
  };
  return m;
}

ExcitationLimits ChainExcitationLimits(const model::SerialChain& chain,
                                       const Eigen::VectorXd& efforts) {
  const auto n = static_cast<Eigen::Index>(chain.joints.size());
  ExcitationLimits limits;
  limits.q_min = Eigen::VectorXd::Constant(n, -1.0);
  limits.q_max = Eigen::VectorXd::Constant(n, 1.0);
  limits.qd_max = Eigen::VectorXd::Constant(n, 3.0);
  limits.u_max = efforts;
  for (Eigen::Index j = 0; j < n; ++j) {
    const model::JointLimits& l = chain.joints[static_cast<size_t>(j)].limits;
    if (l.lower && l.upper) {  // within [-2 pi, 2 pi]: a joint of more travel turns freely
      limits.q_min(j) = std::max(*l.lower, -2.0 * std::numbers::pi);
      limits.q_max(j) = std::min(*l.upper, 2.0 * std::numbers::pi);
    }
    if (l.velocity) limits.qd_max(j) = *l.velocity;
  }
  return limits;
}

}  // namespace armctl::ident
