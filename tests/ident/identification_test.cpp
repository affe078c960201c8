// Identification of the base parameters against independent references: data made by the
// model's own inverse dynamics along a known trajectory (noise-free: recovered to 1e-6; noisy:
// within 3 standard deviations, which shrink as the data grow), data that excite nothing, and
// files that are not motion data.

#include "armctl/ident/identification.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "armctl/model/arm_dynamics.hpp"
#include "support/test_support.hpp"

namespace armctl::ident {
namespace {

std::string Csv(const model::ArmParameters& arm, double seconds, double rate, double q_noise,
                double u_noise, std::uint64_t seed) {
  return testing::FourierMotionCsv(arm, seconds, rate, q_noise, u_noise, seed);
}

class IdentifyArmTest : public ::testing::TestWithParam<model::ArmParameters> {};

TEST_P(IdentifyArmTest, NoiseFreeDataGiveTheBaseParametersTo1e6) {
  const model::ArmParameters arm = GetParam();
  const MotionData data = ParseMotionCsv(Csv(arm, 10.0, 1000.0, 0.0, 0.0, 1), "clean.csv");
  const Identification id = Identify({data}, model::ArmParameters{});
  const model::BaseParameters truth = model::BaseOf(arm);
  EXPECT_LE((id.value - truth).cwiseQuotient(truth).cwiseAbs().maxCoeff(), 1e-6)
      << id.value.transpose() << "\n"
      << truth.transpose();
  EXPECT_FALSE(id.ill_conditioned) << fmt::format("{}", fmt::join(id.flags, "; "));
  EXPECT_TRUE(id.flags.empty());
  ASSERT_TRUE(id.arm);
  EXPECT_LE((model::BaseOf(*id.arm) - truth).cwiseQuotient(truth).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(id.half_windows[0], 3);  // noise-free: cross-validation takes the narrowest window
}

// With noise (angles 3e-5 rad, a 16-bit encoder's rounding; torques 0.05 N m), each parameter
// is within 3 of its standard deviations of the truth, and the deviations shrink as the data
// grow (about as 1/sqrt(samples): 4x the data, half the std).
TEST_P(IdentifyArmTest, NoisyDataWithinThreeSigmasAndSigmasShrinkWithData) {
  const model::ArmParameters arm = GetParam();
  const model::BaseParameters truth = model::BaseOf(arm);
  model::BaseParameters previous_std;
  for (const double seconds : {5.0, 20.0}) {
    SCOPED_TRACE(seconds);
    const MotionData data = ParseMotionCsv(Csv(arm, seconds, 500.0, 3e-5, 0.05, 7), "noisy.csv");
    const Identification id = Identify({data}, model::ArmParameters{});
    EXPECT_FALSE(id.ill_conditioned) << fmt::format("{}", fmt::join(id.flags, "; "));
    EXPECT_GT(id.half_windows[0], 3);  // noise widens the window
    for (int i = 0; i < model::kBaseParameterCount; ++i) {
      EXPECT_LE(std::abs(id.value(i) - truth(i)), 3.0 * id.std(i))
          << model::BaseParameterInfos()[static_cast<size_t>(i)].name << " = " << id.value(i)
          << " +- " << id.std(i) << ", truth " << truth(i);
      if (seconds == 20.0) {
        EXPECT_LT(id.std(i), 0.7 * previous_std(i)) << i;
      }
    }
    previous_std = id.std;
  }
}

// Angle noise far above an encoder's rounding (2e-4 and 5e-4 rad, at 500 Hz and 1 kHz): the
// accelerations in the regressor are noisy (errors in variables), which biased J1, J2 and mg2
// beyond 3 sigma in a fit sample by sample (2e-4 rad, 500 Hz); averaged over blocks, every
// parameter stays within 3 standard deviations.
TEST_P(IdentifyArmTest, NoisyAnglesDoNotBiasTheEstimateBeyondThreeSigmas) {
  const model::ArmParameters arm = GetParam();
  const model::BaseParameters truth = model::BaseOf(arm);
  for (const double q_noise : {2e-4, 5e-4}) {
    for (const double rate : {500.0, 1000.0}) {
      SCOPED_TRACE(fmt::format("{} rad at {} Hz", q_noise, rate));
      const Identification id =
          Identify({ParseMotionCsv(Csv(arm, 20.0, rate, q_noise, 0.05, 7), "noisy.csv")}, arm);
      EXPECT_FALSE(id.ill_conditioned) << fmt::format("{}", fmt::join(id.flags, "; "));
      for (int i = 0; i < model::kBaseParameterCount; ++i) {
        EXPECT_LE(std::abs(id.value(i) - truth(i)), 3.0 * id.std(i))
            << model::BaseParameterInfos()[static_cast<size_t>(i)].name << " = " << id.value(i)
            << " +- " << id.std(i) << ", truth " << truth(i);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Arms, IdentifyArmTest,
                         ::testing::Values(model::ArmParameters{}, testing::OtherArm()));

// An arm held still by a constant torque moves nothing but noise: reported as ill
// conditioned, never as a confident answer.
TEST(IdentifyTest, AConstantTorqueIsIllConditioned) {
  const model::ArmParameters arm;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  const Eigen::Vector2d q0(0.3, -0.2);
  const Eigen::Vector2d u0 = model::GravityVector(arm, q0);
  std::string csv = "t,q1,q2,u1,u2\n";
  for (int k = 0; k < 5000; ++k) {
    csv += fmt::format("{},{},{},{},{}\n", k * 1e-3, q0(0) + 1e-4 * normal(rng),
                       q0(1) + 1e-4 * normal(rng), u0(0) + 0.05 * normal(rng),
                       u0(1) + 0.05 * normal(rng));
  }
  const Identification id = Identify({ParseMotionCsv(csv, "still.csv")}, arm);
  EXPECT_TRUE(id.ill_conditioned);
  // The inertias and dampings multiply nothing but noise: none is told from zero.
  int undetermined = 0;
  for (const auto& flag : id.flags) {
    undetermined += flag.find("not distinguished from zero") != std::string::npos ||
                    flag.find("not identifiable") != std::string::npos;
  }
  EXPECT_GE(undetermined, 3) << fmt::format("{}", fmt::join(id.flags, "; "));
  for (int i = 0; i < model::kBaseParameterCount; ++i) {
    EXPECT_FALSE(std::isnan(id.value(i)));
    EXPECT_FALSE(std::isnan(id.std(i)));
  }
}

// A window that leaves fewer equations than the parameters need is bad input, named as such,
// never a fit of stacked rows that are not there.
TEST(IdentifyTest, AWindowTooWideForTheDataIsRefused) {
  const model::ArmParameters arm;
  const MotionData data = ParseMotionCsv(Csv(arm, 1.0, 1000.0, 0.0, 0.0, 5), "short.csv");
  const long n = data.t.size();
  IdentifyOptions options;
  for (const long m : {(n - 10) / 2, (n - 14) / 2, (n - 16) / 2}) {  // 20, 28, 32 equations
    options.half_window = static_cast<int>(m);
    try {
      (void)Identify({data}, arm, options);
      ADD_FAILURE() << "half window " << m << " of " << n << " samples was accepted";
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find("use a narrower window"), std::string::npos) << e.what();
    }
  }
  // A window that leaves enough equations fits.
  options.half_window = 20;
  EXPECT_NO_THROW((void)Identify({data}, arm, options));
}

// Two files identify one arm together: the samples add up and the estimate holds.
TEST(IdentifyTest, TwoFilesTogether) {
  const model::ArmParameters arm = testing::OtherArm();
  const MotionData a = ParseMotionCsv(Csv(arm, 4.0, 500.0, 2e-4, 0.05, 11), "a.csv");
  const MotionData b = ParseMotionCsv(Csv(arm, 4.0, 500.0, 2e-4, 0.05, 12), "b.csv");
  const Identification one = Identify({a}, arm), both = Identify({a, b}, arm);
  EXPECT_GT(both.samples, one.samples + a.t.size() / 2);
  EXPECT_LT(both.std.maxCoeff() / one.std.maxCoeff(), 0.85);
  // Files of two rates share no window in samples: refused, naming both.
  const MotionData slow = ParseMotionCsv(Csv(arm, 4.0, 250.0, 2e-4, 0.05, 13), "slow.csv");
  try {
    Identify({a, slow}, arm);
    FAIL() << "two rates were accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("slow.csv: sampled every 0.004 s, a.csv every 0.002 s"),
              std::string::npos)
        << e.what();
  }
}

struct BadCsv {
  const char* label;
  std::string text;
  const char* expected;
};

class MotionCsvRefusalTest : public ::testing::TestWithParam<BadCsv> {};

TEST_P(MotionCsvRefusalTest, NamesFileLineAndColumn) {
  try {
    ParseMotionCsv(GetParam().text, "run.csv");
    FAIL() << "accepted";
  } catch (const DataError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(GetParam().expected), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

std::string Rows(int n, const std::string& extra_row = "", int at = -1) {
  std::string s = "t,q1,q2,u1,u2\n";
  for (int k = 0; k < n; ++k) {
    s += k == at ? extra_row : fmt::format("{},0.1,0.2,1,2\n", k * 0.01);
  }
  return s;
}

// A file with velocities whose row `bad` has an infinite dq2.
std::string VelocityRows(int n, int bad) {
  std::string s = "t,q1,q2,u1,u2,dq1,dq2\n";
  for (int k = 0; k < n; ++k) {
    s += fmt::format("{},0.1,0.2,1,2,0.5,{}\n", k * 0.01, k == bad ? "inf" : "0.5");
  }
  return s;
}

INSTANTIATE_TEST_SUITE_P(
    Files, MotionCsvRefusalTest,
    ::testing::Values(
        BadCsv{"empty", "", "run.csv: empty"},
        BadCsv{"missing column", "t,q1,q2,u1\n0,0,0,0\n", "run.csv:1: missing column 'u2'"},
        BadCsv{"unknown column without a required one", "t,q1,q2,u1,tau\n",
               "run.csv:1: missing column 'u2' (the header needs t,q1,q2,u1,u2; it has 1 other, "
               "first 'tau')"},
        BadCsv{"unnamed column", "t,q1,,u1,u2\n", "run.csv:1: column 3: a column without a name"},
        BadCsv{"repeated unknown column", "t,q1,q2,u1,u2,x,x\n",
               "run.csv:1: column 7: 'x' appears twice"},
        BadCsv{"repeated column", "t,q1,q1,u1,u2\n", "run.csv:1: column 3: 'q1' appears twice"},
        BadCsv{"one velocity", "t,q1,q2,u1,u2,dq1\n", "give both dq1 and dq2"},
        BadCsv{"a single row", Rows(1), "run.csv: 1 samples: at least 50"},
        BadCsv{"NaN", Rows(60, "0.2,nan,0.2,1,2\n", 20),
               "run.csv:22: column q1: nan is not finite"},
        BadCsv{"NaN in a later column", Rows(60, "0.2,0.1,nan,1,2\n", 20),
               "run.csv:22: column q2: nan is not finite"},
        BadCsv{"infinite velocity", VelocityRows(60, 20),
               "run.csv:22: column dq2: inf is not finite"},
        BadCsv{"text", Rows(60, "0.2,0.1,0.2,x,2\n", 20),
               "run.csv:22: column u1: 'x' is not a number"},
        BadCsv{"short row", Rows(60, "0.2,0.1,0.2,1\n", 20),
               "run.csv:22: 4 fields where the header has 5"},
        BadCsv{"time going back", Rows(60, "0.1,0.1,0.2,1,2\n", 20),
               "run.csv:22: column t: 0.1 does not increase"},
        BadCsv{"uneven rate", Rows(60, "0.205,0.1,0.2,1,2\n", 20),
               "run.csv:22: column t: a step of"}));

TEST(MotionCsvTest, ReadsColumnsInAnyOrderWithVelocities) {
  std::string s = "u2 , q1,t,dq2,q2,u1,dq1\r\n";
  for (int k = 0; k < 60; ++k)
    s += fmt::format("{},{},{},{},{},{},{}\r\n", 2, 0.1, k * 0.01, 4, 0.2, 1, 3);
  const MotionData d = ParseMotionCsv(s, "any.csv");
  EXPECT_EQ(d.t.size(), 60);
  EXPECT_DOUBLE_EQ(d.t(59), 0.59);
  EXPECT_EQ(d.q.row(0), Eigen::RowVector2d(0.1, 0.2));
  EXPECT_EQ(d.u.row(0), Eigen::RowVector2d(1, 2));
  ASSERT_TRUE(d.qd);
  EXPECT_EQ(d.qd->row(0), Eigen::RowVector2d(3, 4));
  EXPECT_THROW(ReadMotionCsv("/nonexistent/run.csv"), DataError);
  EXPECT_THROW(ReadMotionCsv("/tmp"), DataError);
}

}  // namespace
}  // namespace armctl::ident
