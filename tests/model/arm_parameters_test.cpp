#include "armctl/model/arm_parameters.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace armctl::model {
namespace {

TEST(ArmParametersTest, DefaultsAreTable22AndValid) {
  const ArmParameters p;
  std::string why;
  EXPECT_TRUE(p.Validate(&why)) << why;
  EXPECT_DOUBLE_EQ(p.m1, 23.902);
  EXPECT_DOUBLE_EQ(p.m2, 3.88);
  EXPECT_DOUBLE_EQ(p.I1, 1.266);
  EXPECT_DOUBLE_EQ(p.d1, 5.0);
}

TEST(ArmParametersTest, FieldTableCoversEveryMemberOnce) {
  // Setting each field through the table to a distinct value must touch distinct members.
  ArmParameters p;
  double v = 1.0;
  for (const ParameterField& f : ArmParameterFields()) p.*f.member = v++;
  v = 1.0;
  for (const ParameterField& f : ArmParameterFields()) EXPECT_EQ(p.*f.member, v++) << f.name;
  EXPECT_EQ(ArmParameterFields().size(), 11u);
}

TEST(ArmParametersTest, ValidateNamesTheBadField) {
  struct Case {
    double ArmParameters::*member;
    double value;
    const char* expected;
  };
  const Case cases[] = {
      {&ArmParameters::m1, 0.0, "plant.m1: must be > 0"},
      {&ArmParameters::m2, -3.0, "plant.m2: must be > 0"},
      {&ArmParameters::l1, 0.0, "plant.l1: must be > 0"},
      {&ArmParameters::I2, -1e-3, "plant.I2: must be > 0"},
      {&ArmParameters::lc1, -0.1, "plant.lc1: must be >= 0"},
      {&ArmParameters::g, -9.81, "plant.g: must be >= 0"},
      {&ArmParameters::d2, -1.0, "plant.d2: must be >= 0"},
      {&ArmParameters::d1, std::numeric_limits<double>::quiet_NaN(), "plant.d1: must be a finite"},
      {&ArmParameters::I1, std::numeric_limits<double>::infinity(), "plant.I1: must be a finite"},
  };
  for (const Case& c : cases) {
    ArmParameters p;
    p.*c.member = c.value;
    std::string why;
    EXPECT_FALSE(p.Validate(&why));
    EXPECT_NE(why.find(c.expected), std::string::npos) << "message was: " << why;
  }
}

TEST(ArmParametersTest, ZeroIsAllowedWhereNonNegative) {
  ArmParameters p;
  p.lc1 = 0.0;
  p.g = 0.0;
  p.d1 = 0.0;
  p.d2 = 0.0;
  EXPECT_TRUE(p.Validate());
}

}  // namespace
}  // namespace armctl::model
