// The base parameters and the regressor against the model's own dynamics, and the full arms
// that realise a base set.

#include "armctl/model/base_parameters.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "armctl/model/arm_dynamics.hpp"
#include "support/test_support.hpp"

namespace armctl::model {
namespace {

class BaseParametersTest : public ::testing::TestWithParam<ArmParameters> {};

// tau = Y pi at random states and accelerations: InverseDynamics, and ForwardDynamics
// (qdd of a torque, then Y pi is that torque again), to 1e-12 relative.
TEST_P(BaseParametersTest, RegressorTimesBaseParametersIsTheModelsTorque) {
  const ArmParameters p = GetParam();
  const BaseParameters pi = BaseOf(p);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> rate(-5.0, 5.0), torque(-50.0, 50.0);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector2d q(angle(rng), angle(rng)), qd(rate(rng), rate(rng));
    const Eigen::Vector2d qdd(rate(rng) * 4, rate(rng) * 4);
    const Eigen::Vector2d tau = InverseDynamics(p, q, qd, qdd);
    EXPECT_LE((Regressor(q, qd, qdd) * pi - tau).norm(), 1e-12 * std::max(1.0, tau.norm()));
    const Eigen::Vector2d u(torque(rng), torque(rng));
    const Vector4d x(q(0), q(1), qd(0), qd(1));
    const Eigen::Vector2d qdd_of_u = ForwardDynamics(p, x, u).tail<2>();
    EXPECT_LE((Regressor(q, qd, qdd_of_u) * pi - u).norm(), 1e-12 * std::max(1.0, u.norm()));
  }
}

// Realize gives back an arm with the same base parameters (so the same dynamics), and a
// physical one; the thesis's arm is realised as itself (its lc1, lc2 are admissible).
TEST_P(BaseParametersTest, RealizedArmHasTheSameBaseParameters) {
  const ArmParameters p = GetParam();
  std::string why;
  const auto realized = Realize(BaseOf(p), ArmParameters{}, &why);
  ASSERT_TRUE(realized) << why;
  EXPECT_TRUE(realized->Validate());
  EXPECT_LE((BaseOf(*realized) - BaseOf(p)).cwiseQuotient(BaseOf(p)).cwiseAbs().maxCoeff(), 1e-13);
  const auto itself = Realize(BaseOf(p), p);
  ASSERT_TRUE(itself);
  for (double ArmParameters::*field :
       {&ArmParameters::m1, &ArmParameters::m2, &ArmParameters::l1, &ArmParameters::lc1,
        &ArmParameters::lc2, &ArmParameters::I1, &ArmParameters::I2}) {
    EXPECT_NEAR((*itself).*field, p.*field, 1e-12 * std::max(1.0, p.*field));
  }
}

INSTANTIATE_TEST_SUITE_P(Arms, BaseParametersTest,
                         ::testing::Values(ArmParameters{}, testing::OtherArm()));

TEST(BaseParametersRealizeTest, BaseSetsOfNoPhysicalArmAreRefused) {
  const BaseParameters thesis = BaseOf(ArmParameters{});
  const auto refused = [&](int index, double value, const std::string& needle) {
    BaseParameters b = thesis;
    b(index) = value;
    std::string why;
    EXPECT_FALSE(Realize(b, ArmParameters{}, &why)) << index << " = " << value;
    EXPECT_NE(why.find(needle), std::string::npos) << why;
  };
  refused(0, -1.0, "J1");
  refused(2, 0.0, "J2");
  refused(5, -0.1, "d1");
  refused(0, 0.15, "no physical arm");  // J1 below link 2's own share
  refused(3, 0.5, "no physical arm");   // mg1 below link 2's share
  refused(4, std::nan(""), "mg2");
}

// The refusal names the parameter it is about, in the user's terms.
TEST(BaseParametersRealizeTest, TheRefusalNamesItsParameter) {
  const BaseParameters thesis = BaseOf(ArmParameters{});
  const auto key_of = [](const BaseParameters& b, const ArmParameters& like) {
    std::string why, key;
    EXPECT_FALSE(Realize(b, like, &why, &key));
    return key + ": " + why;
  };
  BaseParameters b = thesis;
  b(1) = -0.08;
  EXPECT_EQ(key_of(b, ArmParameters{}).rfind("J12: ", 0), 0u) << key_of(b, ArmParameters{});
  b = thesis;
  b(0) = 0.15;
  EXPECT_EQ(key_of(b, ArmParameters{}).rfind("J1: J1 = 0.15 is not above", 0), 0u);
  b = thesis;
  b(3) = 0.5;
  EXPECT_EQ(key_of(b, ArmParameters{}).rfind("mg1: ", 0), 0u);
  b = thesis;
  b(4) = 1e-300;  // link 2's mass underflows to 0
  EXPECT_NE(key_of(b, ArmParameters{}).find("mg2: mg2 = 1e-300 N m gives no arm"),
            std::string::npos)
      << key_of(b, ArmParameters{});
  ArmParameters flat;
  flat.g = 0.0;  // gravity moments give no mass without gravity
  EXPECT_EQ(key_of(thesis, flat).rfind("g: g = 0", 0), 0u) << key_of(thesis, flat);
}

}  // namespace
}  // namespace armctl::model
