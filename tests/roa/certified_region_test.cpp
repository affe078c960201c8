// Certified regions of attraction: the LMI core on a case solved in closed form, the arm's
// vertex embedding against the forward dynamics, and every certified set's promises checked on
// the true nonlinear arm (V decreases at random points of the set, runs from its boundary
// converge, the set lies in its box).

#include "armctl/roa/certified_region.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "armctl/fuzzy/fuzzy_loop.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/model/arm_dynamics.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/sim/controller.hpp"
#include "armctl/sim/plant.hpp"
#include "armctl/sim/simulator.hpp"
#include "armctl/study/design.hpp"

namespace armctl::roa {
namespace {

using Eigen::MatrixXd;
using model::Vector4d;

TEST(CertifiedRegionTest, VolumeOfTheUnitBallsAndAnEllipsoid) {
  EXPECT_NEAR(EllipsoidVolume(MatrixXd::Identity(2, 2), 1.0), std::numbers::pi, 1e-12);
  EXPECT_NEAR(EllipsoidVolume(MatrixXd::Identity(4, 4), 1.0), std::pow(std::numbers::pi, 2) / 2,
              1e-12);
  // Semi-axes 2, 3 (P = diag(1/4, 1/9)) at level 1: pi * 6.
  EXPECT_NEAR(EllipsoidVolume(Eigen::Vector2d(0.25, 1.0 / 9.0).asDiagonal().toDenseMatrix(), 1.0),
              6.0 * std::numbers::pi, 1e-12);
}

// x' = -x in 2D with |x1| <= 1, |x2| <= 2: every X > 0 decreases V, so the largest trace is
// the bounds' sum 1 + 4 = 5 (tr X = X11 + X22 <= b1^2 + b2^2, equality for X = diag(b^2)).
TEST(CertifiedRegionTest, LargestTraceEllipsoidOfAStableLinearSystemFillsItsBox) {
  PolytopicLoop loop;
  loop.vertices = {-MatrixXd::Identity(2, 2)};
  loop.bounds = {{Eigen::RowVector2d(1, 0), 1.0, "|x1| <= 1"},
                 {Eigen::RowVector2d(0, 1), 2.0, "|x2| <= 2"}};
  const Certificate c = LargestInvariantEllipsoid(loop, {});
  ASSERT_TRUE(c.ok()) << c.message;
  const MatrixXd X = c.region->P.inverse() * c.region->level;
  EXPECT_NEAR(X.trace(), 5.0, 1e-2);  // the LMIs leave 1e-3 of each bound unused
  EXPECT_LE(X(0, 0), 1.0 + 1e-6);
  EXPECT_LE(X(1, 1), 4.0 + 1e-6);
  // An unstable vertex has no certificate.
  loop.vertices.push_back(MatrixXd::Identity(2, 2) * 0.1);
  const Certificate none = LargestInvariantEllipsoid(loop, {});
  EXPECT_FALSE(none.ok());
  EXPECT_FALSE(none.message.empty());
}

// x' = -x + x^3, whose region of attraction is (-1, 1) exactly: over |x| <= b it is the
// polytope x' in co{-x, (-1 + b^2) x}, certified for every b < 1 (then the whole interval, up
// to the LMIs' room) and for no b >= 1 (the vertex -1 + b^2 is not stable).
TEST(CertifiedRegionTest, ScalarCubicRegionApproachesItsExactInterval) {
  const auto certify = [](double b) {
    PolytopicLoop loop;
    loop.vertices = {MatrixXd::Constant(1, 1, -1.0), MatrixXd::Constant(1, 1, -1.0 + b * b)};
    loop.bounds = {{Eigen::RowVectorXd::Ones(1), b, "|x| <= b"}};
    return LargestInvariantEllipsoid(loop, {});
  };
  for (const double b : {0.5, 0.9, 0.99}) {
    const Certificate c = certify(b);
    ASSERT_TRUE(c.ok()) << b << ": " << c.message;
    // The set {p x^2 <= level} is the interval |x| <= sqrt(level / p): the whole box.
    EXPECT_NEAR(std::sqrt(c.region->level / c.region->P(0, 0)), b, 1e-9 * b) << b;
  }
  for (const double b : {1.0, 1.01, 2.0}) EXPECT_FALSE(certify(b).ok()) << b;
}

// The designs the arm's certificates are made for: a moderate LQR, a placement, a PDC on the
// exact model.
const scenario::Scenario& Designs() {
  static const scenario::Scenario s = scenario::ParseScenario(R"(
[[controller]]
name = "lqr"
type = "lqr"
Q = [100, 100, 1, 1]
R = [1, 1]

[[controller]]
name = "weak"
type = "lqr"
Q = [1, 1, 0.01, 0.01]
R = [10, 10]

[[controller]]
name = "place"
type = "place"
poles = [-8, -9, -10, -11]

[[controller]]
name = "pdc"
type = "ts-pdc"
model = "exact"
box = [0.5, 0.5, 3.5, 3.5]
decay = 0.5
input_bound = 500.0
x0 = [0.4, 0.4, 0, 0]
)",
                                                              "roa designs");
  return s;
}

study::ControllerDesign Designed(const std::string& name) {
  return study::DesignController(Designs().plant, *Designs().FindController(name));
}

// A(x) as the vertices' convex combination reproduces the arm's closed loop f(x, -K x) at
// random states of the box (the embedding is exact, not an approximation).
TEST(CertifiedRegionTest, VertexEmbeddingReproducesTheArmUnderStateFeedback) {
  const model::ArmParameters arm;
  const study::ControllerDesign d = Designed("lqr");
  const Eigen::Matrix<double, 2, 4> K = *d.K();
  const Vector4d box(0.6, 0.5, 3.0, 3.0);
  const std::vector<MatrixXd> vertices = StateFeedbackVertices(arm, K, box);
  ASSERT_EQ(vertices.size(), 64u);
  const fuzzy::TsModel model(arm, fuzzy::TsModelKind::kExact, box);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::array<double, 16> h{};
  for (int trial = 0; trial < 200; ++trial) {
    Vector4d x;
    for (int k = 0; k < 4; ++k) x(k) = box(k) * unit(rng);
    model.Weights(x, h.data());
    const std::array<double, 4> g = GravityWeights(box, x);
    Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
    for (size_t i = 0; i < 16; ++i) {
      for (size_t c = 0; c < 4; ++c) A += h[i] * g[c] * vertices[4 * i + c];
    }
    const Vector4d f = model::ForwardDynamics(arm, x, -K * x);
    EXPECT_LT((A * x - f).norm(), 1e-9 * std::max(1.0, f.norm())) << x.transpose();
  }
}

// What every certified set must satisfy on the true arm under its controller.
void ExpectRegionHolds(const Certificate& c, const sim::Controller& controller, const Vector4d& box,
                       const std::string& what) {
  ASSERT_TRUE(c.ok()) << what << ": " << c.message;
  const Eigen::Matrix4d P = c.region->P;
  const double level = c.region->level;
  const Eigen::Matrix4d Pinv = P.inverse();
  // Inside the box: max |x_k| on the set is sqrt(level (P^-1)_kk).
  for (int k = 0; k < 4; ++k) {
    EXPECT_LE(std::sqrt(level * Pinv(k, k)), box(k) * (1.0 + 1e-9)) << what << " state " << k;
  }
  EXPECT_GT(c.region->volume, 0.0);
  // V decreases at random points of the set on the true dynamics.
  const model::ArmParameters arm;
  const Eigen::Matrix4d L = Eigen::LLT<Eigen::Matrix4d>(Pinv).matrixL();  // x = sqrt(level) L z
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Vector4d> boundary;
  for (int trial = 0; trial < 2000; ++trial) {
    Vector4d z;
    for (int k = 0; k < 4; ++k) z(k) = normal(rng);
    z.normalize();
    const double radius = std::pow(unit(rng), 0.25);
    const Vector4d x = std::sqrt(level) * L * (radius * z);
    if (trial < 6) boundary.push_back(std::sqrt(level) * L * z);
    const Vector4d f = model::ForwardDynamics(arm, x, controller.Control(x));
    EXPECT_LT(2.0 * x.dot(P * f), 0.0) << what << " at " << x.transpose();
  }
  // Runs from the boundary converge.
  sim::NonlinearPlant plant(arm);
  sim::SimulationOptions o;
  o.t_end = 20.0;
  o.output_dt = 0.1;
  for (const Vector4d& x0 : boundary) {
    sim::ClosedLoop loop;
    loop.plant = static_cast<const sim::OdePlant*>(&plant);
    loop.controller = &controller;
    loop.x0 = x0;
    const sim::SimulationResult r = sim::Simulate(loop, o);
    ASSERT_TRUE(r.ok()) << what << ": " << r.message;
    EXPECT_LT(r.x.bottomRows(1).norm(), 1e-2 * x0.norm()) << what << " from " << x0.transpose();
  }
}

TEST(CertifiedRegionTest, LinearDesignsRegionsHoldOnTheArm) {
  for (const char* name : {"lqr", "place"}) {
    const study::ControllerDesign d = Designed(name);
    ASSERT_TRUE(d.ok());
    const Eigen::Matrix<double, 2, 4> K = *d.K();
    ArmLimits limits;
    limits.torque_limit = Eigen::Vector2d(200.0, 200.0);
    const Certificate c = CertifyStateFeedback(model::ArmParameters{}, K, limits, {});
    const sim::StateFeedbackController controller(K, Vector4d::Zero(), Eigen::Vector2d::Zero());
    ASSERT_TRUE(c.ok()) << name << ": " << c.message;
    ExpectRegionHolds(c, controller, limits.box, name);
    // The torque limit holds on the set: max |K_j x| = sqrt(level K_j P^-1 K_j').
    const Eigen::Matrix4d Pinv = c.region->P.inverse();
    for (int j = 0; j < 2; ++j) {
      EXPECT_LE(std::sqrt(c.region->level * (K.row(j) * Pinv * K.row(j).transpose())(0, 0)),
                200.0 * (1.0 + 1e-9));
    }
  }
}

TEST(CertifiedRegionTest, RiccatiLevelIsTheLargestCertifiedLevel) {
  // A weak design (gains of a few times gravity's stiffness): its level is set by the vertices.
  const study::ControllerDesign d = Designed("weak");
  const auto& lqr = std::get<control::LqrResult>(d.result);
  const Eigen::Matrix<double, 2, 4> K = *d.K();
  ArmLimits limits;
  limits.box = Vector4d(1.4, 1.4, 8.0, 8.0);  // wide: the vertex conditions stop the level
  const Certificate c = CertifyLevel(model::ArmParameters{}, K, lqr.P, limits);
  const sim::StateFeedbackController controller(K, Vector4d::Zero(), Eigen::Vector2d::Zero());
  ASSERT_TRUE(c.ok()) << c.message;
  ExpectRegionHolds(c, controller, limits.box, "riccati level");
  EXPECT_EQ(c.region->P, lqr.P);
  // The bisection's bracket: a level 1 % higher is not certified (unless the box stopped it).
  const Eigen::Matrix4d Pinv = lqr.P.inverse();
  double box_level = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k) {
    box_level = std::min(box_level, limits.box(k) * limits.box(k) / Pinv(k, k));
  }
  EXPECT_LT(c.region->level, 0.99 * box_level) << "the box, not the vertices, set the level";
  if (c.region->level < 0.99 * box_level) {
    const double higher = 1.01 * c.region->level;
    Vector4d b;
    for (int k = 0; k < 4; ++k) b(k) = std::min(std::sqrt(higher * Pinv(k, k)), limits.box(k));
    PolytopicLoop loop;
    loop.vertices = StateFeedbackVertices(model::ArmParameters{}, K, b);
    loop.bounds = StateBounds(b, std::nullopt);
    EXPECT_FALSE(CheckEllipsoid(loop, lqr.P, higher).ok());
  }
}

TEST(CertifiedRegionTest, PdcRegionHoldsOnTheArmAndTheThesisModelIsRefused) {
  const study::ControllerDesign d = Designed("pdc");
  ASSERT_TRUE(d.ok()) << d.message();
  const study::FuzzyDesignOn& f = *d.pdc();
  const Certificate c = CertifyPdc(*f.ts_model, f.fuzzy.F, {}, {});
  const fuzzy::PdcController controller(f.ts_model, f.fuzzy.F);
  ASSERT_TRUE(c.ok()) << c.message;
  ExpectRegionHolds(c, controller, f.ts_model->box(), "pdc");
  const fuzzy::TsModel thesis(model::ArmParameters{}, fuzzy::TsModelKind::kThesis,
                              f.ts_model->box());
  const Certificate refused = CertifyPdc(thesis, f.fuzzy.F, {}, {});
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.message.find("exact"), std::string::npos) << refused.message;
}

TEST(CertifiedRegionTest, RiccatiLevelRefusesASingularP) {
  // An LQR with Q ~ 0 (the thesis's lqr2): its Riccati P has two eigenvalues of rounding size,
  // its level sets are unbounded cylinders. A status, never a NaN box or a throw.
  const study::ControllerDesign d = Designed("weak");
  Eigen::Matrix4d P = Eigen::Vector4d(1e3, 20.0, 1e-15, 1e-17).asDiagonal();
  const Certificate c = CertifyLevel(model::ArmParameters{}, *d.K(), P, ArmLimits{});
  EXPECT_FALSE(c.ok());
  EXPECT_NE(c.message.find("not positive definite to working precision"), std::string::npos)
      << c.message;
}

// ---- PD plus gravity: the energy certificate ---------------------------------------------------

// u = G(q) - Kp (q - q*) - Kd dq as the simulator runs it.
sim::StateFeedbackController PdGravityController(const model::ArmParameters& arm,
                                                 const Eigen::Vector2d& kp,
                                                 const Eigen::Vector2d& kd,
                                                 const Eigen::Vector2d& target) {
  Eigen::Matrix<double, 2, 4> K = Eigen::Matrix<double, 2, 4>::Zero();
  K.leftCols<2>() = kp.asDiagonal();
  K.rightCols<2>() = kd.asDiagonal();
  Vector4d x0;
  x0 << target, 0.0, 0.0;
  return sim::StateFeedbackController(K, x0, arm);
}

TEST(CertifiedRegionTest, PdGravityWithoutLimitsIsCertifiedEverywhereAndItsEnergyFalls) {
  const model::ArmParameters arm;
  const Eigen::Vector2d kp(80.0, 15.0), kd(20.0, 3.0), target(0.6, -0.4);
  ArmLimits limits;
  limits.box = Vector4d(1.5, 1.5, 4.0, 4.0);
  const Certificate c = CertifyPdGravity(arm, kp, kd, target, limits);
  ASSERT_TRUE(c.ok()) << c.message;
  ASSERT_TRUE(c.energy.has_value());
  EXPECT_TRUE(std::isinf(c.Level()));
  EXPECT_TRUE(c.energy->whole_box);
  EXPECT_DOUBLE_EQ(c.Volume(), 16.0 * limits.box.prod());
  // The promise on the nonlinear arm, from random states of a box far wider than the linear
  // designs': V never rises along the run, and the run ends at the target.
  const auto controller = PdGravityController(arm, kp, kd, target);
  const sim::NonlinearPlant plant(arm);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Vector4d x_star;
  x_star << target, 0.0, 0.0;
  for (int n = 0; n < 12; ++n) {
    Vector4d dx;
    for (int k = 0; k < 4; ++k) dx(k) = 2.0 * limits.box(k) * unit(rng);  // beyond the box too
    sim::ClosedLoop loop;
    loop.plant = static_cast<const sim::OdePlant*>(&plant);
    loop.controller = &controller;
    loop.x0 = x_star + dx;
    sim::SimulationOptions o;
    o.t_end = 20.0;
    o.output_dt = 0.01;
    const sim::SimulationResult r = sim::Simulate(loop, o);
    ASSERT_TRUE(r.ok()) << r.message;
    double previous = c.Value(dx);
    for (Eigen::Index k = 1; k < r.t.size(); ++k) {
      const double v = c.Value(Vector4d(r.x.row(k).transpose() - x_star));
      EXPECT_LE(v, previous * (1.0 + 1e-7) + 1e-12) << "V rose at t = " << r.t(k);
      previous = v;
    }
    EXPECT_LT((r.x.bottomRows(1).transpose() - x_star).norm(), 1e-3) << "from " << dx.transpose();
  }
}

TEST(CertifiedRegionTest, PdGravityUnderLimitsKeepsThemInsideItsSet) {
  const model::ArmParameters arm;
  const Eigen::Vector2d kp(80.0, 15.0), kd(20.0, 3.0), target(0.2, 0.1);
  ArmLimits limits;
  limits.box = Vector4d(0.5, 0.5, 3.5, 3.5);
  limits.velocity_limit = Eigen::Vector2d::Constant(2.0);
  limits.torque_limit = Eigen::Vector2d(250.0, 60.0);
  const Certificate c = CertifyPdGravity(arm, kp, kd, target, limits);
  ASSERT_TRUE(c.ok()) << c.message;
  ASSERT_TRUE(std::isfinite(c.Level()));
  // Every state of the set, sampled by rejection from a wide box: the law's torque and the
  // velocities within the limits (what keeps the law and the model the argument's).
  const auto controller = PdGravityController(arm, kp, kd, target);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Vector4d x_star;
  x_star << target, 0.0, 0.0;
  // The set lies in |e_j| <= sqrt(2 c / Kp_j) (V >= 1/2 e' Kp e): sampled there, and at every
  // velocity up to twice the limit (so that a set that let them through would show it).
  const Vector4d span(std::sqrt(2.0 * c.Level() / kp(0)), std::sqrt(2.0 * c.Level() / kp(1)),
                      2.0 * (*limits.velocity_limit)(0), 2.0 * (*limits.velocity_limit)(1));
  int inside = 0;
  for (int n = 0; n < 200000 && inside < 2000; ++n) {
    Vector4d dx;
    for (int k = 0; k < 4; ++k) dx(k) = span(k) * unit(rng);
    if (!c.Contains(dx)) continue;
    ++inside;
    EXPECT_LE(dx.tail<2>().cwiseAbs().maxCoeff(), limits.velocity_limit->minCoeff())
        << dx.transpose();
    const Eigen::Vector2d u = controller.Control(x_star + dx);
    EXPECT_LE(std::abs(u(0)), (*limits.torque_limit)(0)) << dx.transpose();
    EXPECT_LE(std::abs(u(1)), (*limits.torque_limit)(1)) << dx.transpose();
  }
  EXPECT_GT(inside, 100);
  // The volume inside the box: of the set, not more than the box, and the whole box only when
  // the set holds it.
  EXPECT_GT(c.Volume(), 0.0);
  EXPECT_LE(c.Volume(), 16.0 * limits.box.prod());
  EXPECT_EQ(c.energy->whole_box, c.Volume() == 16.0 * limits.box.prod());
  // A torque limit below the largest gravity torque leaves no set.
  limits.torque_limit = Eigen::Vector2d(1.0, 60.0);
  const Certificate none = CertifyPdGravity(arm, kp, kd, target, limits);
  EXPECT_FALSE(none.ok());
  EXPECT_NE(none.message.find("largest gravity torque"), std::string::npos) << none.message;
}

TEST(CertifiedRegionTest, PdGravityWholeBoxOnlyWhenEveryStateOfTheBoxIsInTheSet) {
  // "whole_box" rests on an upper bound of V over the box (its corners in dq, the ends of cos q2's
  // range): at the smallest velocity limit (so level) for which it is claimed, a dense grid of
  // the box must lie in the set. Targets near q2 = +-pi, where cos q2's range has an interior
  // extreme.
  const model::ArmParameters arm;
  const Eigen::Vector2d kp(80.0, 15.0), kd(20.0, 3.0);
  for (const Eigen::Vector2d& target :
       {Eigen::Vector2d(0.3, 3.0), Eigen::Vector2d(-0.2, -3.1), Eigen::Vector2d(0.1, 0.05)}) {
    ArmLimits limits;
    limits.box = Vector4d(0.4, 0.5, 2.0, 3.0);
    double lo = 0.1, hi = 100.0;  // whole_box false at lo, true at hi
    const auto whole = [&](double v) {
      limits.velocity_limit = Eigen::Vector2d::Constant(v);
      const Certificate c = CertifyPdGravity(arm, kp, kd, target, limits);
      return c.ok() && c.energy->whole_box;
    };
    ASSERT_FALSE(whole(lo));
    ASSERT_TRUE(whole(hi));
    for (int k = 0; k < 16; ++k) {
      const double mid = 0.5 * (lo + hi);
      if (whole(mid)) {
        hi = mid;
      } else {
        lo = mid;
      }
    }
    limits.velocity_limit = Eigen::Vector2d::Constant(hi);
    const Certificate c = CertifyPdGravity(arm, kp, kd, target, limits);
    ASSERT_TRUE(c.energy->whole_box);
    const int n = 13;
    double largest = 0.0;
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) {
        for (int d = 0; d < n; ++d) {
          for (int e = 0; e < n; ++e) {
            const Vector4d u(a, b, d, e);
            const Vector4d unit = (2.0 * u / (n - 1)).array() - 1.0;  // in [-1, 1]
            const Vector4d dx = limits.box.cwiseProduct(unit);
            largest = std::max(largest, c.Value(dx));
          }
        }
      }
    }
    EXPECT_LE(largest, c.Level()) << "q* = " << target.transpose();
  }
}

TEST(CertifiedRegionTest, EnergyRegionVolumeIsTheFractionOfGridCellsInside) {
  const model::ArmParameters arm;
  const EnergyFunction V{arm, Eigen::Vector2d(50.0, 10.0), Eigen::Vector2d::Zero()};
  const Vector4d box(0.5, 0.5, 2.0, 2.0);
  const double whole = 16.0 * box.prod();
  EXPECT_DOUBLE_EQ(EnergyRegionVolume(V, std::numeric_limits<double>::infinity(), box), whole);
  EXPECT_DOUBLE_EQ(EnergyRegionVolume(V, 0.0, box), 0.0);
  // Monotone in the level, and on a finer grid within a few cells' worth of the coarse one.
  const double a = EnergyRegionVolume(V, 2.0, box, 16), b = EnergyRegionVolume(V, 4.0, box, 16);
  EXPECT_LT(a, b);
  EXPECT_NEAR(EnergyRegionVolume(V, 2.0, box, 32), a, 0.1 * a);
}

}  // namespace
}  // namespace armctl::roa
