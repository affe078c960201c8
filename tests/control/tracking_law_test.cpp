// The model-based tracking laws (control/computed_torque.hpp, sliding_mode.hpp, slotine_li.hpp)
// against what their theory promises on the exact model, each checked independently: the
// error's own linear ODE solved by a matrix exponential, the reaching time the sliding gains
// give, Christoffel symbols by finite differences of M, and the Lyapunov functions along runs.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "armctl/control/chain_pd_gravity.hpp"
#include "armctl/control/computed_torque.hpp"
#include "armctl/control/reference.hpp"
#include "armctl/control/sliding_mode.hpp"
#include "armctl/control/slotine_li.hpp"
#include "armctl/linear/discretization.hpp"
#include "armctl/model/urdf.hpp"
#include "armctl/sim/chain_simulator.hpp"
#include "armctl/study/tracking_controller.hpp"
#include "support/test_support.hpp"

namespace armctl::control {
namespace {

model::SerialChain Planar3() {
  return model::LoadUrdf(testing::SourceDir() + "/scenarios/arms/planar3.urdf");
}

model::SerialChain ThesisArm() { return model::ThesisChain(model::ArmParameters{}); }

sim::ChainSimulationOptions Exact(double t_end) {
  sim::ChainSimulationOptions o;
  o.t_end = t_end;
  o.output_dt = 1e-2;
  o.rel_tol = 1e-11;
  o.abs_tol = 1e-12;
  return o;
}

SinusoidReference Wave(Eigen::Index n) {
  SinusoidReference r;
  r.offset = Eigen::VectorXd::LinSpaced(n, 0.1, -0.1);
  r.amplitude = Eigen::VectorXd::LinSpaced(n, 0.3, 0.15);
  r.frequency = Eigen::VectorXd::LinSpaced(n, 0.5, 0.8);
  return r;
}

// The run of `law` on the exact model `arm` following `reference` from x0.
sim::ChainSimulationResult RunLaw(const model::SerialChain& arm, std::unique_ptr<TrackingLaw> law,
                                  const JointReference& reference, const Eigen::VectorXd& x0,
                                  const sim::ChainSimulationOptions& o) {
  model::ChainDynamics plant(arm);
  study::TrackingController controller(std::move(law), reference,
                                       Eigen::VectorXd::Zero(plant.dof()));
  return sim::SimulateChain(plant, controller, x0, o);
}

TEST(ReferenceTorqueTest, IsTheChristoffelFormOfTheManipulatorEquation) {
  const model::SerialChain arm = Planar3();
  ModelTorques model(arm);
  const Eigen::Index n = model.dof();
  model::ChainDynamics dyn(arm);
  const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(n, 0.3, -0.7),
                        qd = Eigen::VectorXd::LinSpaced(n, 1.1, -0.4),
                        v = Eigen::VectorXd::LinSpaced(n, -0.6, 0.9),
                        a = Eigen::VectorXd::LinSpaced(n, 2.0, -1.0);
  // dM/dq_k by central differences, then the Christoffel symbols of the first kind.
  std::vector<Eigen::MatrixXd> dM(static_cast<size_t>(n));
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp(k) += 1e-6;
    qm(k) -= 1e-6;
    Eigen::MatrixXd Mp, Mm;
    dyn.MassMatrix(qp, Mp);
    dyn.MassMatrix(qm, Mm);
    dM[static_cast<size_t>(k)] = (Mp - Mm) / 2e-6;
  }
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n), Mdot = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index k = 0; k < n; ++k) {
        const auto& d = dM;
        C(i, j) += 0.5 * (d[size_t(k)](i, j) + d[size_t(j)](i, k) - d[size_t(i)](j, k)) * qd(k);
      }
    }
  }
  for (Eigen::Index k = 0; k < n; ++k) Mdot += dM[static_cast<size_t>(k)] * qd(k);
  Eigen::MatrixXd M;
  dyn.MassMatrix(q, M);
  const Eigen::VectorXd G = model::GravityTorques(arm, q);
  Eigen::VectorXd D(n);
  for (Eigen::Index i = 0; i < n; ++i) D(i) = arm.joints[size_t(i)].damping;
  Eigen::VectorXd tau;
  model.ReferenceTorque(q, qd, v, a, tau);
  const Eigen::VectorXd expected = M * a + C * v + D.cwiseProduct(v) + G;
  EXPECT_LT((tau - expected).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + expected.norm()))
      << tau.transpose() << "\nexpected " << expected.transpose();
  // The property the passivity proofs rest on: dM/dt - 2 C skew-symmetric.
  const Eigen::MatrixXd N = Mdot - 2.0 * C;
  EXPECT_LT((N + N.transpose()).cwiseAbs().maxCoeff(), 1e-6);
  // v = qd gives the bias torques' velocity part: C qd = h(qd).
  Eigen::VectorXd h, id;
  model.ReferenceTorque(q, qd, qd, Eigen::VectorXd::Zero(n), h);
  dyn.InverseDynamics(q, qd, Eigen::VectorXd::Zero(n), id);
  EXPECT_LT((h - id).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + id.norm()));
}

TEST(SlotineLiRegressorTest, TimesTheParametersIsTheReferenceTorqueOnFullAndBaseSets) {
  for (const model::SerialChain& arm : {Planar3(), ThesisArm()}) {
    model::ChainDynamics dyn(arm);
    ModelTorques model(arm);
    const Eigen::Index n = dyn.dof();
    const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(n, -0.4, 0.8),
                          qd = Eigen::VectorXd::LinSpaced(n, 0.7, -1.3),
                          v = Eigen::VectorXd::LinSpaced(n, 0.2, 0.5),
                          a = Eigen::VectorXd::LinSpaced(n, -1.5, 0.5);
    Eigen::MatrixXd Y;
    SlotineLiRegressor(dyn, q, qd, v, a, Y);
    Eigen::VectorXd tau;
    model.ReferenceTorque(q, qd, v, a, tau);
    const Eigen::VectorXd theta = model::ChainDynamicParameters(arm);
    EXPECT_LT((Y * theta - tau).cwiseAbs().maxCoeff(), 1e-10 * (1.0 + tau.norm()));
    const ident::ChainBaseParameters base = ident::FindBaseParameters(dyn);
    EXPECT_LT((base.Columns(Y) * base.Of(theta) - tau).cwiseAbs().maxCoeff(),
              1e-9 * (1.0 + tau.norm()))
        << arm.name;
  }
}

// e'' + Kd e' + Kp e = 0 (PD) or the third-order PID form, solved by exp(A t) per joint.
Eigen::VectorXd ErrorOdeSolution(const ComputedTorqueGains& g, Eigen::Index joint,
                                 const Eigen::VectorXd& e0, double t) {
  const bool pid = g.Ki.size() > 0;
  const Eigen::Index order = pid ? 3 : 2;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(order, order);
  A.topRightCorner(order - 1, order - 1).setIdentity();
  if (pid) {
    A.row(2) << -g.Ki(joint), -g.Kp(joint), -g.Kd(joint);
  } else {
    A.row(1) << -g.Kp(joint), -g.Kd(joint);
  }
  if (t == 0.0) return e0;
  const linear::DiscreteModel held = linear::ZeroOrderHold(A, Eigen::MatrixXd::Zero(order, 1), t);
  return held.Ad * e0;
}

TEST(ComputedTorqueTest, ErrorFollowsItsLinearOdeOnTheExactModel) {
  const model::SerialChain arm = Planar3();
  const Eigen::Index n = 3;
  const SinusoidReference wave = Wave(n);
  for (const bool pid : {false, true}) {
    ComputedTorqueGains g =
        ComputedTorqueGainsFrom(Eigen::Vector3d(8.0, 10.0, 12.0), Eigen::Vector3d(0.7, 1.0, 1.3));
    if (pid) g.Ki = Eigen::Vector3d(50.0, 100.0, 150.0);
    std::string why;
    ASSERT_EQ(CheckComputedTorqueGains(g, n, &why), TrackingLawStatus::kSuccess) << why;
    Eigen::VectorXd x0(2 * n);
    x0 << 0.4, -0.3, 0.2, 0.5, 0.0, -0.4;
    const sim::ChainSimulationResult r =
        RunLaw(arm, std::make_unique<ComputedTorqueLaw>(arm, g), wave, x0, Exact(2.0));
    ASSERT_TRUE(r.ok()) << r.message;
    double worst = 0.0;
    for (Eigen::Index k = 0; k < r.t.size(); ++k) {
      const DesiredMotion d = DesiredAt(JointReference(wave), r.t(k));
      const DesiredMotion d0 = DesiredAt(JointReference(wave), 0.0);
      for (Eigen::Index i = 0; i < n; ++i) {
        // The error's initial state: (z = 0,) e, e'.
        Eigen::VectorXd e0 = Eigen::VectorXd::Zero(pid ? 3 : 2);
        e0(pid ? 1 : 0) = x0(i) - d0.q(i);
        e0(pid ? 2 : 1) = x0(n + i) - d0.qd(i);
        const Eigen::VectorXd e = ErrorOdeSolution(g, i, e0, r.t(k));
        worst = std::max(worst, std::abs(r.x(k, i) - d.q(i) - e(pid ? 1 : 0)));
      }
    }
    EXPECT_LT(worst, 1e-6) << (pid ? "PID" : "PD");
  }
}

TEST(ComputedTorqueTest, LinearisedLoopHasTheErrorPoles) {
  const model::SerialChain arm = ThesisArm();
  const ComputedTorqueGains g =
      ComputedTorqueGainsFrom(Eigen::Vector2d(6.0, 9.0), Eigen::Vector2d(0.8, 1.3));
  ComputedTorqueLaw law(arm, g);
  const Eigen::VectorXd q_star = Eigen::Vector2d(0.3, -0.2);
  const Eigen::MatrixXd K = LinearisedGain(law, q_star);
  // The plant's linearisation at rest at q*, formed here by central differences of FD.
  model::ChainDynamics dyn(arm);
  Eigen::VectorXd tau0 = model::GravityTorques(arm, q_star);
  const auto f = [&](const Eigen::VectorXd& z) {
    Eigen::VectorXd qdd;
    dyn.ForwardDynamics(z.head(2), z.segment(2, 2), tau0 + z.tail(2), qdd);
    Eigen::VectorXd out(4);
    out << z.segment(2, 2), qdd;
    return out;
  };
  Eigen::VectorXd z0 = Eigen::VectorXd::Zero(6);
  z0.head(2) = q_star;
  const Eigen::MatrixXd J = testing::NumericJacobian(f, z0);
  const Eigen::MatrixXd closed = J.leftCols(4) - J.rightCols(2) * K;
  Eigen::VectorXcd poles = closed.eigenvalues(), expected = ComputedTorqueErrorPoles(g);
  const auto by_real = [](std::complex<double> a, std::complex<double> b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  };
  std::sort(poles.begin(), poles.end(), by_real);
  std::sort(expected.begin(), expected.end(), by_real);
  EXPECT_LT((poles - expected).cwiseAbs().maxCoeff(), 1e-5)
      << poles.transpose() << "\nexpected " << expected.transpose();
}

TEST(ComputedTorqueTest, BadGainsAreAStatusNamingTheGain) {
  std::string why;
  ComputedTorqueGains g{Eigen::Vector2d(4.0, -1.0), Eigen::Vector2d(1.0, 1.0), {}};
  EXPECT_EQ(CheckComputedTorqueGains(g, 2, &why), TrackingLawStatus::kInvalidGains);
  EXPECT_NE(why.find("Kp: entry 2"), std::string::npos) << why;
  g = {Eigen::Vector2d(4.0, 4.0), Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(1.0, 5.0)};
  EXPECT_EQ(CheckComputedTorqueGains(g, 2, &why), TrackingLawStatus::kInvalidGains);
  EXPECT_NE(why.find("joint 2"), std::string::npos) << why;
  g.Ki = Eigen::Vector3d::Ones();
  EXPECT_EQ(CheckComputedTorqueGains(g, 2, &why), TrackingLawStatus::kInvalidGains);
  EXPECT_NE(why.find("Ki: needs 2"), std::string::npos) << why;
}

TEST(SlidingModeTest, ReachesItsBoundaryLayerWithinThePredictedTimeAndStays) {
  const model::SerialChain arm = Planar3();
  const Eigen::Index n = 3;
  const SlidingModeGains g{Eigen::Vector3d(5.0, 6.0, 7.0), Eigen::Vector3d(4.0, 6.0, 8.0),
                           Eigen::Vector3d(0.05, 0.05, 0.05)};
  std::string why;
  ASSERT_EQ(CheckSlidingModeGains(g, n, &why), TrackingLawStatus::kSuccess) << why;
  const SinusoidReference wave = Wave(n);
  Eigen::VectorXd x0(2 * n);
  x0 << 0.5, -0.4, 0.3, 0.0, 1.0, -1.0;
  sim::ChainSimulationOptions o = Exact(3.0);
  o.output_dt = 1e-3;
  const sim::ChainSimulationResult r =
      RunLaw(arm, std::make_unique<SlidingModeLaw>(arm, g), wave, x0, o);
  ASSERT_TRUE(r.ok()) << r.message;
  const Eigen::VectorXd s0 = SlidingSurface(g.lambda, DesiredAt(JointReference(wave), 0.0), x0);
  for (Eigen::Index i = 0; i < n; ++i) {
    ASSERT_GT(std::abs(s0(i)), g.boundary_layer(i)) << "joint " << i + 1 << " starts inside";
    const double predicted = (std::abs(s0(i)) - g.boundary_layer(i)) / g.eta(i);
    std::optional<double> reached;
    for (Eigen::Index k = 0; k < r.t.size(); ++k) {
      const Eigen::VectorXd x = r.x.row(k).transpose();
      const double s = SlidingSurface(g.lambda, DesiredAt(JointReference(wave), r.t(k)), x)(i);
      if (!reached && std::abs(s) <= g.boundary_layer(i) * (1.0 + 1e-6)) reached = r.t(k);
      if (reached) {
        EXPECT_LE(std::abs(s), g.boundary_layer(i) * (1.0 + 1e-6))
            << "joint " << i + 1 << " left the layer at t = " << r.t(k);
      }
    }
    ASSERT_TRUE(reached) << "joint " << i + 1;
    // On the exact model |s| falls at exactly eta: it arrives at the predicted instant.
    EXPECT_NEAR(*reached, predicted, o.output_dt + 1e-6) << "joint " << i + 1;
  }
}

// The arm with every link's mass (and inertia about its centre of mass) scaled.
model::SerialChain Heavier(model::SerialChain arm, const Eigen::VectorXd& factor) {
  for (size_t i = 0; i < arm.joints.size(); ++i) {
    arm.joints[i].inertia.mass *= factor(static_cast<Eigen::Index>(i));
    arm.joints[i].inertia.inertia *= factor(static_cast<Eigen::Index>(i));
  }
  return arm;
}

// eta derived from the links' masses 20 % off (control::DeriveSwitchingGain) makes |s| fall at
// least at (1 - 1 / margin) eta on each of those arms, so the layer is reached in the time that
// rate predicts; a far lighter arm, or none that differs, has no such gain.
TEST(SlidingModeTest, AGainDerivedFromTheModelErrorReachesTheLayerOnEveryArm) {
  const model::SerialChain model = Planar3();
  const Eigen::Index n = 3;
  std::vector<model::SerialChain> arms = {model};
  for (const Eigen::Vector3d& f :
       {Eigen::Vector3d(1.2, 1.2, 1.2), Eigen::Vector3d(0.8, 0.8, 0.8),
        Eigen::Vector3d(1.2, 0.8, 1.2), Eigen::Vector3d(0.8, 1.2, 0.8)}) {
    arms.push_back(Heavier(model, f));
  }
  const Eigen::Vector3d lambda(5.0, 5.0, 5.0), speed(5.0, 5.0, 5.0);
  // Regulation (q_d constant): the law's acceleration before switching is -Lambda qd.
  const SwitchingRegion region{Eigen::VectorXd::Constant(n, -std::numbers::pi),
                               Eigen::VectorXd::Constant(n, std::numbers::pi), speed,
                               lambda.cwiseProduct(speed)};
  const SwitchingGainDesign derived = DeriveSwitchingGain(model, arms, region);
  ASSERT_EQ(derived.status, TrackingLawStatus::kSuccess) << derived.message;
  EXPECT_GT(derived.inertia_error, 0.0);
  EXPECT_LT(derived.inertia_error, 1.0);
  EXPECT_EQ(derived.arms * derived.states, 5 * kSwitchingStates);

  Eigen::VectorXd x0(2 * n);
  x0 << 0.6, -0.5, 0.4, 0.0, 0.0, 0.0;
  const QuinticReference hold{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), 1.0};
  sim::ChainSimulationOptions o = Exact(4.0);
  o.output_dt = 1e-3;
  // The joints of arm `a` under the gain `eta` that reach the layer within the time the derived
  // gain's margin guarantees, (|s_i(0)| - phi) / ((1 - 1 / margin) eta_i).
  const auto in_time = [&](size_t a, const Eigen::VectorXd& eta) {
    const SlidingModeGains g{lambda, eta, Eigen::Vector3d::Constant(0.05)};
    const sim::ChainSimulationResult r =
        RunLaw(arms[a], std::make_unique<SlidingModeLaw>(model, g), hold, x0, o);
    EXPECT_TRUE(r.ok()) << r.message;
    const Eigen::VectorXd s0 = SlidingSurface(lambda, DesiredAt(JointReference(hold), 0.0), x0);
    int joints = 0;
    for (Eigen::Index i = 0; i < n && r.ok(); ++i) {
      const double worst = (std::abs(s0(i)) - g.boundary_layer(i)) /
                           ((1.0 - 1.0 / kSwitchingMargin) * derived.eta(i));
      for (Eigen::Index k = 0; k < r.t.size() && r.t(k) <= worst + o.output_dt; ++k) {
        const double s = SlidingSurface(lambda, DesiredAt(JointReference(hold), r.t(k)),
                                        r.x.row(k).transpose())(i);
        if (std::abs(s) <= g.boundary_layer(i)) {
          ++joints;
          break;
        }
      }
    }
    // The run stays within the region's speeds the gain was derived for.
    EXPECT_LE(r.x.rightCols(n).cwiseAbs().maxCoeff(), speed.maxCoeff()) << "arm " << a;
    return joints;
  };
  for (size_t a = 1; a < arms.size(); ++a) {
    EXPECT_EQ(in_time(a, derived.eta), n) << "arm " << a;
  }
  // A fifth of the gain misses that time on some joint (the check above can fail).
  EXPECT_LT(in_time(1, 0.2 * derived.eta), n);

  const SwitchingGainDesign light =
      DeriveSwitchingGain(model, {Heavier(model, Eigen::Vector3d::Constant(0.3))}, region);
  EXPECT_EQ(light.status, TrackingLawStatus::kNoSwitchingGain);
  EXPECT_NE(light.message.find("inertia error"), std::string::npos) << light.message;
  const SwitchingGainDesign same = DeriveSwitchingGain(model, {model}, region);
  EXPECT_EQ(same.status, TrackingLawStatus::kNoSwitchingGain);
  EXPECT_NE(same.message.find("adds nothing"), std::string::npos) << same.message;
}

TEST(PassivityTest, StorageFunctionDecreasesAlongTrackingRuns) {
  const model::SerialChain arm = Planar3();
  const Eigen::Index n = 3;
  const PassivityGains g{Eigen::Vector3d(4.0, 5.0, 6.0), Eigen::Vector3d(3.0, 2.0, 1.0)};
  std::string why;
  ASSERT_EQ(CheckPassivityGains(g, n, &why), TrackingLawStatus::kSuccess) << why;
  const SinusoidReference wave = Wave(n);
  Eigen::VectorXd x0(2 * n);
  x0 << 0.5, -0.4, 0.3, 0.0, 1.0, -1.0;
  const sim::ChainSimulationResult r =
      RunLaw(arm, std::make_unique<PassivityLaw>(arm, g), wave, x0, Exact(4.0));
  ASSERT_TRUE(r.ok()) << r.message;
  model::ChainDynamics dyn(arm);
  double previous = INFINITY, first = 0.0, last = 0.0;
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    const double V =
        PassivityStorage(dyn, g, DesiredAt(JointReference(wave), r.t(k)), r.x.row(k).transpose());
    if (k == 0) first = V;
    EXPECT_LE(V, previous * (1.0 + 1e-7) + 1e-12) << "V rose at t = " << r.t(k);
    previous = last = V;
  }
  EXPECT_LT(last, 1e-3 * first);
}

// Takegaki-Arimoto: V = 1/2 qd' M qd + 1/2 e' Kp e has V' = -qd' (Kd + D) qd on the exact model
// (dM/dt - 2C skew), so from hanging down (q1 = pi, at rest) V never rises and the arm comes up
// to its target, for the 2-link thesis arm and the planar 3-link arm.
TEST(ChainPdGravityTest, ComesUpFromHangingDownWithItsEnergyNeverRising) {
  for (const model::SerialChain& arm : {ThesisArm(), Planar3()}) {
    const Eigen::Index n = arm.dof();
    SCOPED_TRACE(n);
    const ChainPdGains g{Eigen::VectorXd::LinSpaced(n, 150.0, 40.0),
                         Eigen::VectorXd::LinSpaced(n, 30.0, 8.0)};
    std::string why;
    ASSERT_EQ(CheckChainPdGains(g, n, &why), TrackingLawStatus::kSuccess) << why;
    const Eigen::VectorXd target = Eigen::VectorXd::LinSpaced(n, 0.2, -0.1);
    model::ChainDynamics plant(arm);
    study::TrackingController controller(std::make_unique<ChainPdGravityLaw>(arm, g), std::nullopt,
                                         target);
    Eigen::VectorXd x0 = Eigen::VectorXd::Zero(2 * n);
    x0(0) = std::numbers::pi;
    const sim::ChainSimulationResult r = sim::SimulateChain(plant, controller, x0, Exact(20.0));
    ASSERT_TRUE(r.ok()) << r.message;
    double previous = INFINITY, first = 0.0, last = 0.0;
    Eigen::MatrixXd M;
    for (Eigen::Index k = 0; k < r.t.size(); ++k) {
      const Eigen::VectorXd x = r.x.row(k).transpose(), e = x.head(n) - target;
      plant.MassMatrix(x.head(n), M);
      const double V = 0.5 * x.tail(n).dot(M * x.tail(n)) + 0.5 * e.dot(g.kp.cwiseProduct(e));
      if (k == 0) first = V;
      EXPECT_LE(V, previous * (1.0 + 1e-7) + 1e-12) << "V rose at t = " << r.t(k);
      previous = last = V;
    }
    EXPECT_LT(last, 1e-10 * first);
    EXPECT_LT((r.x.bottomRows(1).leftCols(n).transpose() - target).cwiseAbs().maxCoeff(), 1e-5);
  }
}

TEST(AdaptiveTest, TracksFromAZeroEstimateWithANonIncreasingLyapunovFunction) {
  const model::SerialChain arm = ThesisArm();
  model::ChainDynamics dyn(arm);
  const ident::ChainBaseParameters base = ident::FindBaseParameters(dyn);
  const Eigen::Index n = 2, r = base.rank;
  AdaptiveGains g;
  g.lambda = Eigen::Vector2d(10.0, 10.0);
  g.Kd = Eigen::Vector2d(20.0, 5.0);
  g.gamma = Eigen::VectorXd::Constant(r, 200.0);
  g.theta0 = Eigen::VectorXd::Zero(r);
  std::string why;
  ASSERT_EQ(CheckAdaptiveGains(g, n, r, &why), TrackingLawStatus::kSuccess) << why;
  const SinusoidReference wave = Wave(n);
  Eigen::VectorXd x0(2 * n);
  x0 << 0.2, -0.1, 0.0, 0.0;
  const double t_end = 12.0, converged_by = 4.0;
  const sim::ChainSimulationResult run =
      RunLaw(arm, std::make_unique<AdaptiveLaw>(arm, base, g), wave, x0, Exact(t_end));
  ASSERT_TRUE(run.ok()) << run.message;
  ASSERT_EQ(run.w.cols(), r);
  // V = 1/2 s' M s + e' Lambda Kd e + 1/2 theta~' Gamma^-1 theta~ never rises.
  const Eigen::VectorXd theta = base.Of(model::ChainDynamicParameters(arm));
  const PassivityGains pg{g.lambda, g.Kd};
  double previous = INFINITY, worst_late = 0.0;
  for (Eigen::Index k = 0; k < run.t.size(); ++k) {
    const DesiredMotion d = DesiredAt(JointReference(wave), run.t(k));
    const Eigen::VectorXd x = run.x.row(k).transpose();
    const Eigen::VectorXd miss = run.w.row(k).transpose() - theta;
    const double V = PassivityStorage(dyn, pg, d, x) + 0.5 * miss.dot(miss.cwiseQuotient(g.gamma));
    EXPECT_LE(V, previous * (1.0 + 1e-7) + 1e-12) << "V rose at t = " << run.t(k);
    previous = V;
    if (run.t(k) >= converged_by) {
      worst_late = std::max(worst_late, (x.head(n) - d.q).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst_late, 1e-3) << "tracking error after " << converged_by << " s";
}

}  // namespace
}  // namespace armctl::control
