// The uncertain arm's polytope: its ranges hold every arm of the parameter box, and its vertex
// model reproduces the arm's own forward dynamics (model/arm_dynamics.hpp) at random states of
// random arms in the box, with and without the nominal gravity compensation.

#include "armctl/fuzzy/uncertain_model.hpp"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/model/arm_dynamics.hpp"

namespace armctl::fuzzy {
namespace {

using model::ArmParameters;
using model::Vector4d;

ArmParameters Scaled(const ArmParameters& p, double f, double damping) {
  ArmParameters a = p;
  for (double* v : {&a.m1, &a.m2, &a.lc1, &a.lc2, &a.I1, &a.I2}) *v *= f;
  a.d1 = a.d2 = damping;
  return a;
}

// A box of arms: every mass, centre of mass and inertia +-20 %, damping in [1, 9], a payload in
// [0, 2] kg (l1 and l2, the payload's lever arms, certain).
ArmRanges BoxOfArms(const ArmParameters& p) {
  return ArmRanges::Between(p, Scaled(p, 0.8, 1.0), Scaled(p, 1.2, 9.0), {0.0, 2.0});
}

struct RandomArm {
  ArmParameters link;  // without payload
  double payload = 0.0;
  ArmParameters arm() const { return model::WithPayload(link, payload); }
};

RandomArm Draw(std::mt19937& rng, const ArmParameters& p) {
  std::uniform_real_distribution<double> rel(0.8, 1.2), damping(1.0, 9.0), payload(0.0, 2.0);
  RandomArm a{p, payload(rng)};
  for (double* v : {&a.link.m1, &a.link.m2, &a.link.lc1, &a.link.lc2, &a.link.I1, &a.link.I2}) {
    *v *= rel(rng);
  }
  a.link.d1 = damping(rng);
  a.link.d2 = damping(rng);
  return a;
}

TEST(UncertainModelTest, RangesHoldEveryArmOfTheBox) {
  const ArmParameters p;
  const ArmRanges r = BoxOfArms(p);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 2000; ++trial) {
    const RandomArm a = Draw(rng, p);
    EXPECT_TRUE(r.Contains(a.link, a.payload));
  }
  EXPECT_FALSE(r.Contains(Scaled(p, 1.3, 5.0), 0.0));
  EXPECT_FALSE(r.Contains(p, 2.5));
  EXPECT_THROW(ArmRanges::Between(p, Scaled(p, 1.2, 9.0), Scaled(p, 0.8, 1.0)),
               std::invalid_argument);
  // det M's bound holds for every arm at every q2, and is the nominal arm's own det M(0).
  for (int trial = 0; trial < 2000; ++trial) {
    const ArmParameters arm = Draw(rng, p).arm();
    const double q2 = std::uniform_real_distribution<double>(-3.1, 3.1)(rng);
    EXPECT_GE(model::MassMatrix(arm, {0.0, q2}).determinant(), r.det_lower_bound);
  }
  EXPECT_NEAR(ArmRanges::Nominal(p).det_lower_bound, model::MassMatrix(p, {0.0, 0.0}).determinant(),
              1e-12);
}

// sum_s sum_u lambda_s mu_u (A_su x + B_u v) = f(arm, x, G_c(q) + v) for arms and states in the
// boxes: the embedding is exact.
TEST(UncertainModelTest, VerticesReproduceEveryArmsDynamics) {
  const ArmParameters p;
  const ArmRanges r = BoxOfArms(p);
  const Vector4d box(0.6, 0.5, 3.0, 4.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const GravityCompensation g : {GravityCompensation::kNone, GravityCompensation::kNominal}) {
    const UncertainArmModel m(r, box, g);
    EXPECT_EQ(m.unshared_corners(), 2048);  // every unshared premise varies here
    for (int trial = 0; trial < 300; ++trial) {
      const RandomArm arm = Draw(rng, p);
      Vector4d x;
      for (int k = 0; k < 4; ++k) x(k) = box(k) * unit(rng);
      const Eigen::Vector2d v(40.0 * unit(rng), 40.0 * unit(rng));
      double shared[4];
      std::vector<double> unshared;
      m.Weights(x, arm.link, arm.payload, shared, &unshared);
      Vector4d blended = Vector4d::Zero();
      double total = 0.0;
      for (int s = 0; s < 4; ++s) {
        for (int u = 0; u < m.unshared_corners(); ++u) {
          const double w = shared[s] * unshared[static_cast<size_t>(u)];
          EXPECT_GE(w, 0.0);
          total += w;
          blended += w * (m.vertex(s, u).A * x + m.vertex(s, u).B * v);
        }
      }
      EXPECT_NEAR(total, 1.0, 1e-12);
      const Vector4d truth = model::ForwardDynamics(arm.arm(), x, m.Compensation(x.head<2>()) + v);
      EXPECT_LT((blended - truth).norm(), 1e-9 * (1.0 + truth.norm())) << trial;
    }
  }
}

// A box of base parameters (an identified arm's intervals): every arm realised from a point of
// the box lies in its ranges, the embedding reproduces its dynamics exactly, det M's bound holds;
// a box reaching singular mass matrices is refused.
TEST(UncertainModelTest, BaseParameterBoxHoldsEveryArmItRealises) {
  const ArmParameters p;
  const model::BaseParameters nominal = model::BaseOf(p);
  model::BaseParameters lo = nominal, hi = nominal;
  for (int i = 0; i < model::kBaseParameterCount; ++i) {
    lo(i) *= 0.95;
    hi(i) *= 1.05;
  }
  const ArmRanges r = ArmRanges::FromBase(p, lo, hi);
  const Vector4d box(0.6, 0.5, 3.0, 4.0);
  const UncertainArmModel m(r, box, GravityCompensation::kNominal);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), share(0.0, 1.0);
  int realised = 0;
  for (int trial = 0; trial < 300; ++trial) {
    model::BaseParameters pi;
    for (int i = 0; i < model::kBaseParameterCount; ++i)
      pi(i) = lo(i) + share(rng) * (hi(i) - lo(i));
    const auto arm = model::Realize(pi, p);
    if (!arm) continue;
    ++realised;
    EXPECT_TRUE(r.Contains(*arm, 0.0)) << trial;
    const double q2 = 3.1 * unit(rng);
    EXPECT_GE(model::MassMatrix(*arm, {0.0, q2}).determinant(), r.det_lower_bound);
    Vector4d x;
    for (int k = 0; k < 4; ++k) x(k) = box(k) * unit(rng);
    const Eigen::Vector2d v(40.0 * unit(rng), 40.0 * unit(rng));
    double shared[4];
    std::vector<double> unshared;
    m.Weights(x, *arm, 0.0, shared, &unshared);
    Vector4d blended = Vector4d::Zero();
    for (int s = 0; s < 4; ++s) {
      for (int u = 0; u < m.unshared_corners(); ++u) {
        const double w = shared[s] * unshared[static_cast<size_t>(u)];
        blended += w * (m.vertex(s, u).A * x + m.vertex(s, u).B * v);
      }
    }
    const Vector4d truth = model::ForwardDynamics(*arm, x, m.Compensation(x.head<2>()) + v);
    EXPECT_LT((blended - truth).norm(), 1e-9 * (1.0 + truth.norm())) << trial;
  }
  EXPECT_GT(realised, 250);
  model::BaseParameters outside = nominal;
  outside(1) *= 1.2;
  EXPECT_FALSE(r.Contains(*model::Realize(outside, p), 0.0));
  // The bound is reached: at J1 lo, J12 hi and an end of J2's interval, cos q2 = 1.
  double reached = 1e9;
  for (const double j2 : {lo(2), hi(2)}) {
    model::BaseParameters corner = lo;
    corner(1) = hi(1);
    corner(2) = j2;
    reached =
        std::min(reached, model::MassMatrix(*model::Realize(corner, p), {0.0, 0.0}).determinant());
  }
  EXPECT_NEAR(reached, r.det_lower_bound, 1e-12);
  // J12 so large that J2 (J1 - J2) - J12^2 vanishes.
  model::BaseParameters wide = hi;
  wide(1) = 1.0;
  EXPECT_THROW(ArmRanges::FromBase(p, lo, wide), std::invalid_argument);
  EXPECT_THROW(ArmRanges::FromBase(p, hi, lo), std::invalid_argument);
}

// Certain parameters add no vertices: the nominal arm alone has the premises of q alone
// (1/det M and cos q2, and gravity when it is not compensated). A payload that varies with an
// uncertain lever arm is refused.
TEST(UncertainModelTest, CertainParametersAddNoVertices) {
  const ArmRanges r = ArmRanges::Nominal({});
  const Vector4d box(0.5, 0.5, 3.5, 3.5);
  EXPECT_EQ(UncertainArmModel(r, box, GravityCompensation::kNominal).unshared_corners(), 4);
  EXPECT_EQ(UncertainArmModel(r, box, GravityCompensation::kNone).unshared_corners(), 16);
  EXPECT_THROW(UncertainArmModel(r, Vector4d(0.5, 1.6, 1, 1), GravityCompensation::kNone),
               std::invalid_argument);
  ArmParameters longer;
  longer.l2 *= 1.1;
  EXPECT_THROW(ArmRanges::Between({}, {}, longer, {0.0, 1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace armctl::fuzzy
