#include "armctl/control/tracking_law.hpp"

#include <fmt/format.h>

#include <cmath>

namespace armctl::control {

DesiredMotion DesiredMotion::RestAt(const Eigen::VectorXd& q) {
  return {q, Eigen::VectorXd::Zero(q.size()), Eigen::VectorXd::Zero(q.size())};
}

const char* ToString(TrackingLawStatus status) {
  switch (status) {
    case TrackingLawStatus::kSuccess:
      return "success";
    case TrackingLawStatus::kInvalidGains:
      return "invalid gains";
    case TrackingLawStatus::kNoSwitchingGain:
      return "no switching gain";
  }
  return "unknown";
}

void TrackingLaw::Rate(const DesiredMotion& /*d*/, const Eigen::VectorXd& /*x*/,
                       const Eigen::VectorXd& /*w*/, Eigen::VectorXd& wdot) {
  wdot.resize(0);
}

ModelTorques::ModelTorques(const model::SerialChain& arm) : dynamics_(arm) {
  const Eigen::Index n = dynamics_.dof();
  damping_.resize(n);
  coulomb_.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    damping_(i) = arm.joints[static_cast<size_t>(i)].damping;
    coulomb_(i) = arm.joints[static_cast<size_t>(i)].friction;
  }
  has_coulomb_ = (coulomb_.array() > 0.0).any();
  if (has_coulomb_) coulomb_scale_ = model::CoulombVelocityScales(dynamics_);
  zero_ = Eigen::VectorXd::Zero(n);
  b_.resize(n), t1_.resize(n), t2_.resize(n);
}

void ModelTorques::CoulombTorque(const Eigen::VectorXd& qd, Eigen::VectorXd& tau) const {
  if (!has_coulomb_) {
    tau.setZero(qd.size());
    return;
  }
  tau = coulomb_.cwiseProduct(qd.cwiseQuotient(coulomb_scale_).array().tanh().matrix());
}

void ModelTorques::InverseDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                   const Eigen::VectorXd& qdd, Eigen::VectorXd& tau) {
  dynamics_.InverseDynamics(q, qd, qdd, tau);
  if (has_coulomb_) {
    CoulombTorque(qd, t1_);
    tau += t1_;
  }
}

void ModelTorques::ReferenceTorque(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                   const Eigen::VectorXd& v, const Eigen::VectorXd& a,
                                   Eigen::VectorXd& tau) {
  // M a + G, then C(q, qd) v + D v / 2 by polarisation: ID(q, b, 0) = h(b) + D b + G.
  dynamics_.InverseDynamics(q, zero_, a, tau);
  b_ = qd + v;
  dynamics_.InverseDynamics(q, b_, zero_, t1_);
  b_ = qd - v;
  dynamics_.InverseDynamics(q, b_, zero_, t2_);
  tau += 0.25 * (t1_ - t2_);
  tau += 0.5 * damping_.cwiseProduct(v);
}

LinearisedLaw Linearise(TrackingLaw& law, const Eigen::VectorXd& q_star) {
  const Eigen::Index n = q_star.size();
  const DesiredMotion rest = DesiredMotion::RestAt(q_star);
  Eigen::VectorXd w = law.InitialState();
  const Eigen::Index m = w.size();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * n), up(n), um(n), rp(m), rm(m);
  x.head(n) = q_star;
  constexpr double h = 1e-6;
  LinearisedLaw out;
  law.Torque(rest, x, w, out.u_star);
  law.Rate(rest, x, w, out.r_star);
  out.r_star.resize(m);  // a law without a state writes none
  out.K.resize(n, 2 * n);
  out.Wx.resize(m, 2 * n);
  // Central differences in each coordinate z_j of x (or of w): -du/dz_j and dw'/dz_j.
  const auto column = [&](Eigen::VectorXd& z, Eigen::Index j, auto&& store) {
    const double zj = z(j);
    z(j) = zj + h;
    law.Torque(rest, x, w, up);
    if (m > 0) law.Rate(rest, x, w, rp);
    z(j) = zj - h;
    law.Torque(rest, x, w, um);
    if (m > 0) law.Rate(rest, x, w, rm);
    z(j) = zj;
    store(j);
  };
  for (Eigen::Index j = 0; j < 2 * n; ++j) {
    column(x, j, [&](Eigen::Index k) {
      out.K.col(k) = -(up - um) / (2.0 * h);
      if (m > 0) out.Wx.col(k) = (rp - rm) / (2.0 * h);
    });
  }
  out.Kw.resize(n, m);
  out.Ww.resize(m, m);
  for (Eigen::Index j = 0; j < m; ++j) {
    column(w, j, [&](Eigen::Index k) {
      out.Kw.col(k) = -(up - um) / (2.0 * h);
      out.Ww.col(k) = (rp - rm) / (2.0 * h);
    });
  }
  return out;
}

Eigen::MatrixXd LinearisedGain(TrackingLaw& law, const Eigen::VectorXd& q_star) {
  return Linearise(law, q_star).K;
}

model::SerialChain WithoutCoulombFriction(model::SerialChain arm) {
  for (model::ChainJoint& j : arm.joints) j.friction = 0.0;
  return arm;
}

bool ValidGains(const Eigen::VectorXd& v, Eigen::Index n, double max, const char* key,
                std::string* why) {
  if (v.size() != n) {
    *why = fmt::format("{}: needs {} entries, one per joint (got {})", key, n, v.size());
    return false;
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(std::isfinite(v(i)) && v(i) > 0.0 && v(i) <= max)) {
      *why = fmt::format("{}: entry {} must be in (0, {:g}] (got {})", key, i + 1, max, v(i));
      return false;
    }
  }
  return true;
}

}  // namespace armctl::control
