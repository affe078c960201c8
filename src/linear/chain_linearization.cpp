#include "armctl/linear/chain_linearization.hpp"

namespace armctl::linear {

ChainLinearization LinearizeChain(model::ChainDynamics& dynamics, const Eigen::VectorXd& q0) {
  const Eigen::Index n = dynamics.dof();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  ChainLinearization out;
  out.q0 = q0;
  dynamics.InverseDynamics(q0, zero, zero, out.u0);  // G(q0); checks q0's size
  Eigen::VectorXd qdd;
  model::ForwardDynamicsJacobians d;
  dynamics.ForwardDynamicsDerivatives(q0, zero, out.u0, qdd, d);
  StateSpace& sys = out.sys;
  sys.A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  sys.A.topRightCorner(n, n).setIdentity();
  sys.A.bottomLeftCorner(n, n) = d.dqdd_dq;
  sys.A.bottomRightCorner(n, n) = d.dqdd_dqd;
  sys.B = Eigen::MatrixXd::Zero(2 * n, n);
  sys.B.bottomRows(n) = d.dqdd_dtau;
  sys.C = Eigen::MatrixXd::Zero(n, 2 * n);
  sys.C.leftCols(n).setIdentity();
  sys.D = Eigen::MatrixXd::Zero(n, n);
  return out;
}

ArmLinearization AsArmLinearization(const ChainLinearization& lin) {
  const Eigen::Index n = lin.q0.size();
  ArmLinearization out;
  out.sys = lin.sys;
  out.x0 = Eigen::VectorXd::Zero(2 * n);
  out.x0.head(n) = lin.q0;
  out.u0 = lin.u0;
  out.residual = Eigen::VectorXd::Zero(2 * n);
  return out;
}

}  // namespace armctl::linear
