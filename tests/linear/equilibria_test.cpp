#include "armctl/linear/equilibria.hpp"

#include <gtest/gtest.h>

#include "support/test_support.hpp"

namespace armctl::linear {
namespace {

TEST(EquilibriaTest, FourPointsWithZeroGravityTorque) {
  for (const auto& p : {model::ArmParameters{}, testing::OtherArm()}) {
    const EquilibriumSet set = ZeroInputEquilibria(p);
    ASSERT_EQ(set.points.size(), 4u);
    EXPECT_FALSE(set.continuum);
    int stable = 0;
    for (const Equilibrium& e : set.points) {
      EXPECT_NEAR(model::ForwardDynamics(p, e.x, Eigen::Vector2d::Zero()).norm(), 0.0, 1e-12)
          << e.description;
      stable += e.stability == Stability::kAsymptoticallyStable;
    }
    // Only the hanging position is stable; the thesis's list (section 3.1) says otherwise,
    // because it reads q2 as an absolute angle there.
    EXPECT_EQ(stable, 1);
    EXPECT_EQ(set.points[2].stability, Stability::kAsymptoticallyStable);
    EXPECT_EQ(set.points[0].stability, Stability::kUnstable);
  }
}

TEST(EquilibriaTest, UndampedHangingArmIsMarginal) {
  model::ArmParameters p;
  p.d1 = p.d2 = 0.0;
  EXPECT_EQ(ZeroInputEquilibria(p).points[2].stability, Stability::kMarginal);
}

TEST(EquilibriaTest, NoGravityIsAContinuum) {
  model::ArmParameters p;
  p.g = 0.0;
  const EquilibriumSet set = ZeroInputEquilibria(p);
  EXPECT_TRUE(set.continuum);
  EXPECT_FALSE(set.note.empty());
}

}  // namespace
}  // namespace armctl::linear
