#include "armctl/linear/linearization.hpp"

namespace armctl::linear {

ArmLinearization Linearize(const model::ArmParameters& p, const model::Vector4d& x0,
                           const Eigen::Vector2d& u0) {
  const model::DynamicsJacobian J = model::ForwardDynamicsJacobian(p, x0, u0);
  ArmLinearization lin;
  lin.sys.A = J.A;
  lin.sys.B = J.B;
  lin.sys.C = Eigen::MatrixXd::Zero(2, 4);
  lin.sys.C.leftCols<2>().setIdentity();
  lin.sys.D = Eigen::MatrixXd::Zero(2, 2);
  lin.x0 = x0;
  lin.u0 = u0;
  lin.residual = model::ForwardDynamics(p, x0, u0);
  return lin;
}

ArmLinearization LinearizeAtConfiguration(const model::ArmParameters& p,
                                          const Eigen::Vector2d& q0) {
  model::Vector4d x0;
  x0 << q0, 0.0, 0.0;
  return Linearize(p, x0, model::GravityVector(p, q0));
}

}  // namespace armctl::linear
