#include "armctl/scenario/scenario.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <numbers>

#include "armctl/model/base_parameters.hpp"
#include "support/test_support.hpp"

namespace armctl::scenario {
namespace {

// The kind-specific part of a spec.
template <typename Spec>
const LqrSpec& Lqr(const Spec& spec) {
  return std::get<LqrSpec>(spec.kind);
}
template <typename Spec>
const PlaceSpec& Place(const Spec& spec) {
  return std::get<PlaceSpec>(spec.kind);
}

void ExpectSameParameters(const model::ArmParameters& a, const model::ArmParameters& b) {
  for (const model::ParameterField& f : model::ArmParameterFields()) {
    EXPECT_EQ(a.*f.member, b.*f.member) << f.name;
  }
}

TEST(ScenarioTest, EmbeddedThesisIsTable22) {
  const Scenario s = ThesisScenario();
  EXPECT_EQ(s.name, "thesis");
  ExpectSameParameters(s.plant, model::ArmParameters{});
}

TEST(ScenarioTest, EmbeddedTextIsTheRepositoryFile) {
  const Scenario file = LoadScenarioFile(testing::SourceDir() + "/scenarios/thesis.toml");
  ExpectSameParameters(file.plant, ThesisScenario().plant);
}

TEST(ScenarioTest, EmptyFileGivesDefaults) {
  ExpectSameParameters(ParseScenario("", "empty.toml").plant, model::ArmParameters{});
}

// A [plant] by its base parameters (model/base_parameters.hpp) is an arm with exactly those
// dynamics, and the resolved scenario prints it as a full set that loads back to it.
TEST(ScenarioTest, PlantByBaseParametersHasThoseDynamics) {
  const model::ArmParameters other = testing::OtherArm();
  const model::BaseParameters pi = model::BaseOf(other);
  const std::string text = fmt::format(
      "[plant]\nJ1 = {:.17g}\nJ12 = {:.17g}\nJ2 = {:.17g}\nmg1 = {:.17g}\nmg2 = {:.17g}\n"
      "d1 = {:.17g}\nd2 = {:.17g}\nl2 = {:.17g}\n",
      pi(0), pi(1), pi(2), pi(3), pi(4), pi(5), pi(6), other.l2);
  const Scenario s = ParseScenario(text, "base.toml");
  EXPECT_LE((model::BaseOf(s.plant) - pi).cwiseQuotient(pi).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_EQ(s.plant.l2, other.l2);
  const Scenario again = ParseScenario(ToToml(s), "again.toml");
  EXPECT_LE((model::BaseOf(again.plant) - pi).cwiseQuotient(pi).cwiseAbs().maxCoeff(), 1e-13);
}

// An [uncertainty] by base parameters round-trips, its nominal values the plant's base set.
TEST(ScenarioTest, UncertaintyByBaseParametersRoundTrips) {
  const Scenario s = ParseScenario(
      "[uncertainty]\nJ12 = { rel = 0.1 }\nmg1 = { min = 38, max = 39 }\n", "base.toml");
  ASSERT_EQ(s.uncertainty->parameters.size(), 2u);
  EXPECT_EQ(s.uncertainty->parameters[0].name, "J12");
  EXPECT_DOUBLE_EQ(s.uncertainty->parameters[0].min, 0.9 * model::BaseOf(s.plant)(1));
  const Scenario back = ParseScenario(ToToml(s), "back.toml");
  EXPECT_EQ(ToToml(back), ToToml(s));
}

// [identification]: its keys read, printed and read back; its defaults a 16-bit encoder.
TEST(ScenarioTest, IdentificationTableRoundTrips) {
  const Scenario s = ParseScenario(
      "[identification]\nplant = \"nonlinear\"\nduration = 6\nperiods = 3\n"
      "limits = { q1 = [-0.5, 0.8], u2 = 12 }\n[identification.sensor]\nnoise_std = [1e-5, "
      "1e-5, 0, 0]\n[identification.arm]\nm2 = 5\n",
      "id.toml");
  ASSERT_TRUE(s.identification);
  const IdentificationSpec& id = *s.identification;
  EXPECT_EQ(id.plant, PlantKind::kNonlinear);
  EXPECT_EQ(id.periods, 3);
  EXPECT_EQ(id.limits.q_min(0), -0.5);
  EXPECT_EQ(id.limits.q_max(0), 0.8);
  EXPECT_EQ(id.limits.u_max(1), 12.0);
  EXPECT_EQ(id.limits.u_max(0), ident::ExcitationLimits{}.u_max(0));
  EXPECT_DOUBLE_EQ(id.sampling.sensor.q_resolution, 2.0 * std::numbers::pi / 65536.0);
  EXPECT_EQ(id.sampling.sensor.velocity, sim::VelocitySource::kDifference);
  EXPECT_EQ(id.sampling.sensor.noise_std(0), 1e-5);
  ASSERT_TRUE(id.arm);
  EXPECT_EQ(id.arm->m2, 5.0);
  EXPECT_EQ(id.arm->m1, s.plant.m1);
  const Scenario back = ParseScenario(ToToml(s), "back.toml");
  EXPECT_EQ(ToToml(back), ToToml(s));
}

TEST(ScenarioTest, BadIdentificationKeysAreNamed) {
  const auto message = [](const std::string& table) {
    try {
      (void)ParseScenario("[identification]\n" + table, "id.toml");
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("loaded");
  };
  EXPECT_NE(message("plant = \"linear\"\n").find("identification.plant"), std::string::npos);
  EXPECT_NE(message("limits = { q1 = [1, -1] }\n").find("identification.limits.q1"),
            std::string::npos)
      << message("limits = { q1 = [1, -1] }\n");
  EXPECT_NE(message("limits = { w = 1 }\n").find("identification.limits.w"), std::string::npos);
  EXPECT_NE(message("harmonics = 1\n").find("identification.harmonics"), std::string::npos);
  EXPECT_NE(message("sample_time = 1.5e-4\n").find("identification.sample_time"),
            std::string::npos);
  EXPECT_NE(message("delay = 1e-4\n").find("identification.delay"), std::string::npos);
  EXPECT_NE(message("tracking_bandwidth = 1e4\n").find("identification.tracking_bandwidth"),
            std::string::npos);
  EXPECT_NE(message("[identification.arm]\nm1 = -1\n").find("identification.arm.m1"),
            std::string::npos)
      << message("[identification.arm]\nm1 = -1\n");
}

// An identified arm's box (base parameters) bounds the robust PDC and the robustness study's
// certificate: RangesOf gives its intervals, not the nominal arm's.
TEST(ScenarioTest, RangesOfABaseParameterBoxAreItsIntervals) {
  const Scenario s = ParseScenario(
      "[[controller]]\nname = \"k\"\ntype = \"ts-pdc\"\nmodel = \"exact\"\nrobust = true\n"
      "[uncertainty]\nJ1 = { min = 2.3, max = 2.4 }\nmg2 = { rel = 0.1 }\nd2 = { min = 4, max = 6 "
      "}\n",
      "robust_base.toml");
  const fuzzy::ArmRanges r = RangesOf(s.plant, *s.uncertainty);
  const model::BaseParameters nominal = model::BaseOf(s.plant);
  EXPECT_DOUBLE_EQ(r.a_minus_d.lo, 2.3 - nominal(2));
  EXPECT_DOUBLE_EQ(r.a_minus_d.hi, 2.4 - nominal(2));
  EXPECT_DOUBLE_EQ(r.g2.lo, 0.9 * nominal(4));
  EXPECT_DOUBLE_EQ(r.g2.hi, 1.1 * nominal(4));
  EXPECT_DOUBLE_EQ(r.b.lo, nominal(1));
  EXPECT_EQ(r.d2.lo, 4.0);
  EXPECT_EQ(r.d2.hi, 6.0);
  EXPECT_EQ(r.d1.lo, s.plant.d1);
}

// [actuators] is every run's limits unless the run gives its own or "none", and the resolved
// TOML says which each has, loading back to the same limits.
TEST(ScenarioTest, ActuatorLimitsApplyUnlessARunSaysOtherwise) {
  const Scenario s = ParseScenario(
      "[actuators]\ntorque_limit = [300, 80]\nvelocity_limit = [6, 8]\nrate_limit = [1e4, 2e3]\n"
      "[[simulation]]\nname = \"inherits\"\nsample_time = 0.01\n"
      "[[simulation]]\nname = \"own\"\ntorque_limit = 50\nrate_limit = \"none\"\n"
      "[[simulation]]\nname = \"free\"\ntorque_limit = \"none\"\nvelocity_limit = \"none\"\n"
      "rate_limit = \"none\"\n",
      "actuators.toml");
  ASSERT_TRUE(s.actuators.has_value());
  const auto expect = [&](const Scenario& sc) {
    const sim::SimulationOptions& inherits = sc.FindSimulation("inherits")->options;
    EXPECT_EQ(*inherits.torque_limit, Eigen::Vector2d(300, 80));
    EXPECT_EQ(*inherits.velocity_limit, Eigen::Vector2d(6, 8));
    EXPECT_EQ(*inherits.rate_limit, Eigen::Vector2d(1e4, 2e3));
    const sim::SimulationOptions& own = sc.FindSimulation("own")->options;
    EXPECT_EQ(*own.torque_limit, Eigen::Vector2d(50, 50));
    EXPECT_EQ(*own.velocity_limit, Eigen::Vector2d(6, 8));
    EXPECT_FALSE(own.rate_limit.has_value());
    const sim::SimulationOptions& free = sc.FindSimulation("free")->options;
    EXPECT_FALSE(free.torque_limit || free.velocity_limit || free.rate_limit);
  };
  expect(s);
  expect(ParseScenario(ToToml(s), "back.toml"));
}

// Identification's excitation stays within the motors of [actuators] unless its own limits
// say otherwise, joint by joint.
TEST(ScenarioTest, IdentificationExcitesWithinTheActuatorsUnlessItsLimitsSay) {
  const Scenario s = ParseScenario(
      "[actuators]\ntorque_limit = [50, 20]\nvelocity_limit = [2, 4]\n"
      "[identification]\nlimits = { u1 = 10.0, dq2 = 1.5 }\n",
      "ident.toml");
  ASSERT_TRUE(s.identification.has_value());
  EXPECT_EQ(s.identification->limits.u_max, Eigen::Vector2d(10, 20));
  EXPECT_EQ(s.identification->limits.qd_max, Eigen::Vector2d(2, 1.5));
  const Scenario back = ParseScenario(ToToml(s), "back.toml");
  EXPECT_EQ(back.identification->limits.u_max, Eigen::Vector2d(10, 20));
  // Without [actuators], the excitation's own defaults.
  const Scenario free = ParseScenario("[identification]\n", "free.toml");
  EXPECT_EQ(free.identification->limits.u_max, ident::ExcitationLimits{}.u_max);
}

// [comparison] as written, and back from the resolved TOML; weights in the report's axis order.
TEST(ScenarioTest, ComparisonTableLoadsBackTheSame) {
  const Scenario s = ParseScenario(
      "[uncertainty]\npayload = { min = 0, max = 1 }\n"
      "[comparison]\npeak_torque = [80, 15]\nsample_time = 0.002\nmin_success_rate = 95\n"
      "min_region_fraction = 50\nweights = { control_energy = 0.5, settling_time = 2 }\n",
      "comparison.toml");
  const auto expect = [](const Scenario& sc) {
    ASSERT_TRUE(sc.comparison.has_value());
    const ComparisonSpec& c = *sc.comparison;
    EXPECT_EQ(*c.peak_torque, Eigen::Vector2d(80, 15));
    EXPECT_EQ(*c.sample_time, 0.002);
    EXPECT_EQ(*c.min_success_rate, 95.0);
    EXPECT_EQ(*c.min_region_fraction, 50.0);
    EXPECT_TRUE(c.priority.empty());
    EXPECT_EQ(c.weights, (std::vector<std::pair<std::string, double>>{{"settling_time", 2.0},
                                                                      {"control_energy", 0.5}}));
  };
  expect(s);
  expect(ParseScenario(ToToml(s), "back.toml"));
  const Scenario p = ParseScenario(
      "[uncertainty]\npayload = { min = 0, max = 1 }\n"
      "[comparison]\npriority = [\"p95_settling\", \"iae\"]\ntolerance = 0\n",
      "p.toml");
  const Scenario back = ParseScenario(ToToml(p), "back.toml");
  EXPECT_EQ(back.comparison->priority, (std::vector<std::string>{"p95_settling", "iae"}));
  EXPECT_EQ(back.comparison->tolerance, 0.0);
}

TEST(ScenarioTest, IntegersAreAcceptedAsNumbers) {
  const Scenario s = ParseScenario("[plant]\nm1 = 20\nd1 = 0\n", "int.toml");
  EXPECT_EQ(s.plant.m1, 20.0);
  EXPECT_EQ(s.plant.d1, 0.0);
}

TEST(ScenarioTest, ResolvedTomlLoadsBackToTheSameStudy) {
  const Scenario s = ParseScenario(
      "name = \"odd\"\n[plant]\nm1 = 0.1\nlc2 = 0.30000000000000004\ng = 0\nI2 = 1e-9\n", "a");
  const Scenario back = ParseScenario(ToToml(s), "b");
  EXPECT_EQ(back.name, "odd");
  ExpectSameParameters(back.plant, s.plant);
  // And the thesis, through the printed form.
  ExpectSameParameters(ParseScenario(ToToml(ThesisScenario()), "c").plant, model::ArmParameters{});
}

// An mpc's keys load as given, take [actuators]'s torque limit, and print back to the same spec.
TEST(ScenarioTest, MpcKeysRoundTrip) {
  const Scenario s = ParseScenario(
      "[actuators]\ntorque_limit = [40.0, 5.0]\n[[controller]]\nname = \"m\"\ntype = "
      "\"mpc\"\nsample_time = 0.01\nhorizon = 12\nQ = [10, 10, 1, 1]\nR = [0.1, 0.1]\n"
      "state_box = [1.0, 1.0, 3.0, 3.0]\nsoft_penalty = 500\nmax_iterations = 7\n",
      "m.toml");
  const auto& m = std::get<MpcSpec>(s.controllers[0].kind);
  EXPECT_EQ(m.horizon, 12);
  EXPECT_EQ(m.max_iterations, 7);
  EXPECT_DOUBLE_EQ(m.soft_penalty, 500.0);
  ASSERT_TRUE(m.torque_limit && m.state_box);
  EXPECT_EQ(*m.torque_limit, Eigen::Vector2d(40.0, 5.0));
  const Scenario back = ParseScenario(ToToml(s), "back.toml");
  const auto& b = std::get<MpcSpec>(back.controllers[0].kind);
  EXPECT_EQ(b.horizon, m.horizon);
  EXPECT_EQ(b.max_iterations, m.max_iterations);
  EXPECT_EQ(b.Q, m.Q);
  EXPECT_EQ(b.R, m.R);
  EXPECT_EQ(*b.state_box, *m.state_box);
  EXPECT_EQ(b.soft_penalty, m.soft_penalty);
  EXPECT_EQ(*b.torque_limit, *m.torque_limit);
  EXPECT_EQ(back.controllers[0].sample_time, s.controllers[0].sample_time);
}

struct BadInput {
  const char* label;
  const char* text;
  const char* expected;  // substring of what()
};

class ScenarioRefusalTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(ScenarioRefusalTest, NamesFileLineKeyAndReason) {
  const BadInput& c = GetParam();
  try {
    ParseScenario(c.text, "bad.toml");
    FAIL() << c.label << ": accepted";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(c.expected), std::string::npos) << "got: " << what;
    EXPECT_EQ(what.rfind("bad.toml:", 0), 0u) << "got: " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "not one line: " << what;
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllRules, ScenarioRefusalTest,
    ::testing::Values(
        BadInput{"syntax", "[plant\nm1 = 1\n", "bad.toml:1: TOML syntax error"},
        BadInput{"a part of the base parameters", "[plant]\nJ1 = 2.4\nJ2 = 0.1\n",
                 "plant.J1: base parameters come as a set: give J12, mg1, mg2 too"},
        BadInput{"a base parameter and a key it fixes",
                 "[plant]\nJ1 = 2.4\nJ12 = 0.08\nJ2 = 0.1\nmg1 = 38\nmg2 = 1.8\nm2 = 4\n",
                 "plant.m2: cannot be given with the base parameters"},
        BadInput{"base parameters of no physical arm",
                 "[plant]\nJ1 = 0.1\nJ12 = 0.08\nJ2 = 0.1\nmg1 = 38\nmg2 = 1.8\n",
                 "plant.J1: J1 = 0.1 is not above what link 2 alone gives joint 1"},
        BadInput{"base parameters varied beside physical ones",
                 "[uncertainty]\nJ1 = { rel = 0.1 }\nm2 = { rel = 0.1 }\n",
                 "uncertainty.m2: cannot vary beside base parameters"},
        BadInput{"a base box reaching no physical arm",
                 "[uncertainty]\nJ1 = { min = 0.1, max = 2.5 }\n",
                 "uncertainty.J1: the box reaches base parameters of no physical arm"},
        BadInput{"a negative base parameter",
                 "[plant]\nJ1 = 2.4\nJ12 = -0.08\nJ2 = 0.1\nmg1 = 38\nmg2 = 1.8\n",
                 "plant.J12: J12 = -0.08: a physical arm has J12 > 0"},
        BadInput{"delay beyond the period",
                 "[[simulation]]\nname = \"s\"\nsample_time = 0.001\ndelay = 0.002\n",
                 "simulation[1].delay: must be in [0, sample_time = 0.001]"},
        BadInput{"discrete design run continuously",
                 "[[controller]]\nname = \"k\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1]\nR = [1, 1]\n"
                 "sample_time = 0.01\n[[simulation]]\nname = \"s\"\ncontroller = \"k\"\n",
                 "simulation[1].sample_time: controller \"k\" is a discrete design at 0.01 s: the "
                 "simulation must sample at that period (it has no sample_time)"},
        BadInput{
            "discrete observer run at another period",
            "[[observer]]\nname = \"o\"\ntype = \"place\"\npoles = [-1, -2, -3, -4]\n"
            "sample_time = 0.01\n[[simulation]]\nname = \"s\"\nobserver = \"o\"\n"
            "sample_time = 0.005\n",
            "observer \"o\" is a discrete design at 0.01 s: the simulation must sample at that "
            "period (got 0.005)"},
        BadInput{"poles_z of a continuous design",
                 "[[controller]]\nname = \"k\"\ntype = \"place\"\npoles_z = [0.1, 0.2, 0.3, 0.4]\n",
                 "controller[1].poles_z: only for a discrete design (sample_time)"},
        BadInput{"poles and poles_z",
                 "[[controller]]\nname = \"k\"\ntype = \"place\"\nsample_time = 0.01\n"
                 "poles = [-1, -2, -3, -4]\npoles_z = [0.1, 0.2, 0.3, 0.4]\n",
                 "controller[1].poles_z: give poles (s-plane) or poles_z (z-plane), not both"},
        BadInput{"design period out of range",
                 "[[controller]]\nname = \"k\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1]\nR = [1, 1]\n"
                 "sample_time = 0\n",
                 "controller[1].sample_time: must be in (0, 1] s (got 0)"},
        BadInput{"observer form without a period",
                 "[[observer]]\nname = \"o\"\ntype = \"place\"\npoles = [-1, -2, -3, -4]\n"
                 "form = \"current\"\n",
                 "observer[1].form: only for a discrete design (sample_time)"},
        BadInput{"a current-form fuzzy observer",
                 "[[observer]]\nname = \"o\"\ntype = \"ts\"\nsample_time = 0.01\n"
                 "form = \"current\"\n",
                 "observer[1].form: a discrete \"ts\" observer is a predictor"},
        BadInput{"discrete relaxed PDC",
                 "[[controller]]\nname = \"k\"\ntype = \"ts-pdc\"\nsample_time = 0.01\n"
                 "conditions = \"tuan2001\"\n",
                 "controller[1].conditions: a discrete design (sample_time) uses Tanaka & Wang's"},
        BadInput{"a discrete design swept",
                 "[[controller]]\nname = \"k\"\ntype = \"ts-pdc\"\nsample_time = 0.01\n"
                 "[sweep]\ncontroller = \"k\"\n",
                 "sweep.controller: \"k\" is a discrete design: the sweep runs continuous ones"},
        BadInput{"a robust design swept",
                 "[[controller]]\nname = \"k\"\ntype = \"ts-pdc\"\nmodel = \"exact\"\n"
                 "robust = true\n[sweep]\ncontroller = \"k\"\n"
                 "[uncertainty]\nd1 = { min = 2.0, max = 8.0 }\n",
                 "sweep.controller: \"k\" is robust: the sweep designs nominal PDCs"},
        BadInput{"pd-gravity without gains",
                 "[[controller]]\nname = \"k\"\ntype = \"pd-gravity\"\n",
                 "controller[1].kp: required for type \"pd-gravity\" (or bandwidth)"},
        BadInput{"pd-gravity with kp alone",
                 "[[controller]]\nname = \"k\"\ntype = \"pd-gravity\"\nkp = [1, 2]\n",
                 "controller[1].kd: required for type \"pd-gravity\""},
        BadInput{"pd-gravity with a zero gain",
                 "[[controller]]\nname = \"k\"\ntype = \"pd-gravity\"\nkp = [1, 0]\n"
                 "kd = [1, 1]\n",
                 "controller[1].kp: each gain must be in (0, 1e+06] (got 0)"},
        BadInput{"pd-gravity with gains and a bandwidth",
                 "[[controller]]\nname = \"k\"\ntype = \"pd-gravity\"\nkp = [1, 2]\n"
                 "kd = [1, 1]\nbandwidth = 5\n",
                 "controller[1].bandwidth: give kp and kd, or bandwidth, not both"},
        BadInput{"pd-gravity with a damping ratio beside gains",
                 "[[controller]]\nname = \"k\"\ntype = \"pd-gravity\"\nkp = [1, 2]\n"
                 "kd = [1, 1]\ndamping = 0.7\n",
                 "controller[1].damping: not used by kp and kd (it goes with bandwidth)"},
        BadInput{"pd-gravity with an infinite bandwidth",
                 "[[controller]]\nname = \"k\"\ntype = \"pd-gravity\"\nbandwidth = 1e300\n",
                 "controller[1].bandwidth: must be in (0, 10000] rad/s"},
        BadInput{"pd-gravity as a discrete design",
                 "[[controller]]\nname = \"k\"\ntype = \"pd-gravity\"\nbandwidth = 5\n"
                 "sample_time = 0.01\n",
                 "controller[1].sample_time: \"pd-gravity\" is a continuous law"},
        BadInput{"pd-gravity with an LQR weight",
                 "[[controller]]\nname = \"k\"\ntype = \"pd-gravity\"\nbandwidth = 5\n"
                 "Q = [1, 1, 1, 1]\n",
                 "controller[1].Q: not used by type \"pd-gravity\""},
        BadInput{"pd-gravity as an observer",
                 "[[observer]]\nname = \"o\"\ntype = \"pd-gravity\"\nbandwidth = 5\n",
                 "observer[1].type: unknown type \"pd-gravity\""},
        BadInput{"comparison on an unknown axis", "[comparison]\npriority = [\"speed\"]\n",
                 "comparison.priority: unknown axis 'speed' (one of: settling_time, iae,"},
        BadInput{"comparison axis twice",
                 "[comparison]\npriority = [\"iae\", \"peak_torque\", \"iae\"]\n",
                 "comparison.priority: 'iae' is listed twice"},
        BadInput{"comparison priority empty", "[comparison]\npriority = []\n",
                 "comparison.priority: expected a list of axis keys"},
        BadInput{"comparison priority and weights",
                 "[comparison]\npriority = [\"iae\"]\nweights = { iae = 1 }\n",
                 "comparison.weights: give priority or weights, not both"},
        BadInput{"comparison weights all zero", "[comparison]\nweights = { iae = 0 }\n",
                 "comparison.weights: every weight is 0"},
        BadInput{"comparison weight negative", "[comparison]\nweights = { iae = -1 }\n",
                 "comparison.weights: the weight of 'iae' must be a number in [0, 1e+06]"},
        BadInput{"comparison weight that overflows a score",
                 "[comparison]\nweights = { settling_time = 1e308, iae = 1e308 }\n",
                 "comparison.weights: the weight of 'iae' must be a number in [0, 1e+06]"},
        BadInput{"comparison ranked by robustness without uncertainty",
                 "[comparison]\npriority = [\"p95_settling\"]\n",
                 "comparison.priority: 'p95_settling' needs an [uncertainty] table"},
        BadInput{"comparison weighted by robustness without uncertainty",
                 "[comparison]\nweights = { success_rate = 1 }\n",
                 "comparison.weights: 'success_rate' needs an [uncertainty] table"},
        BadInput{"comparison board period of a billion seconds",
                 "[comparison]\nsample_time = 1e9\n",
                 "comparison.sample_time: must be in (0, 10] s"},
        BadInput{"comparison weight on an unknown axis", "[comparison]\nweights = { cost = 1 }\n",
                 "comparison.weights: unknown axis 'cost'"},
        BadInput{"comparison tolerance of one", "[comparison]\ntolerance = 1\n",
                 "comparison.tolerance: a relative tolerance in [0, 1)"},
        BadInput{"comparison tolerance with weights",
                 "[comparison]\nweights = { iae = 1 }\ntolerance = 0.1\n",
                 "comparison.tolerance: belongs to priority, not to weights"},
        BadInput{"comparison success rate without uncertainty",
                 "[comparison]\nmin_success_rate = 90\n",
                 "comparison.min_success_rate: needs an [uncertainty] table"},
        BadInput{"comparison rate above 100", "[comparison]\nmin_region_fraction = 120\n",
                 "comparison.min_region_fraction: a percentage in [0, 100] (got 120)"},
        BadInput{"comparison board period zero", "[comparison]\nsample_time = 0\n",
                 "comparison.sample_time: must be in (0, 10] s"},
        BadInput{"comparison peak torque negative", "[comparison]\npeak_torque = [10, -1]\n",
                 "comparison.peak_torque: every entry must be > 0"},
        BadInput{"comparison unknown key", "[comparison]\nbest = \"lqr\"\n", "comparison.best"},
        BadInput{"actuators without a torque limit", "[actuators]\nvelocity_limit = 5\n",
                 "actuators.torque_limit: required"},
        BadInput{"actuators with a negative limit", "[actuators]\ntorque_limit = [100, -1]\n",
                 "actuators.torque_limit: both must be > 0"},
        BadInput{"actuators' limit none", "[actuators]\ntorque_limit = \"none\"\n",
                 "actuators.torque_limit: expected a number or [joint 1, joint 2]"},
        BadInput{
            "actuators' rate limit on a continuous run",
            "[actuators]\ntorque_limit = 100\nrate_limit = 1000\n[[simulation]]\nname = \"s\"\n",
            "simulation[1].rate_limit: [actuators] gives a rate_limit, which only a digital "
            "controller has"},
        BadInput{"a rate limit on a continuous run",
                 "[[simulation]]\nname = \"s\"\nrate_limit = 1000\n",
                 "simulation[1].rate_limit: limits the torque's change per sample"},
        BadInput{"a limit that is a word", "[[simulation]]\nname = \"s\"\ntorque_limit = \"max\"\n",
                 "simulation[1].torque_limit: expected a number, [joint 1, joint 2] or \"none\""},
        BadInput{"roa box of three entries", "[roa]\nbox = [0.5, 0.5, 3]\n",
                 "bad.toml:2: roa.box: expected 4 numbers, got 3"},
        BadInput{"roa box with a zero", "[roa]\nbox = [0.5, 0, 3, 3]\n",
                 "roa.box: every entry must be in (0, 100]"},
        BadInput{"roa box past the gravity embedding", "[roa]\nbox = [2, 1.2, 3, 3]\n",
                 "roa.box: the q1 and q2 bounds must add up to less than pi"},
        BadInput{"unknown roa key", "[roa]\nbox = [0.5, 0.5, 3, 3]\nsamples = 10\n",
                 "bad.toml:3: roa.samples: unknown key"},
        BadInput{"roa not a table", "roa = 1\n", "roa: expected a table"},
        BadInput{"negative mass bound", "[uncertainty]\nm1 = { min = -1.0, max = 30.0 }\n",
                 "bad.toml:2: uncertainty.m1.min: min bound must be > 0 (got -1)"},
        BadInput{"min above max", "[uncertainty]\nd1 = { min = 8.0, max = 2.0 }\n",
                 "uncertainty.d1.min: must be <= max (got 8 > 2)"},
        BadInput{"unknown uncertain parameter", "[uncertainty]\nm3 = { rel = 0.1 }\n",
                 "bad.toml:2: uncertainty.m3: unknown key"},
        BadInput{"relative spread of 100 %", "[uncertainty]\nm2 = { rel = 1.0 }\n",
                 "uncertainty.m2.rel: must be in [0, 1) (got 1)"},
        BadInput{"relative payload", "[uncertainty]\npayload = { rel = 0.1 }\n",
                 "uncertainty.payload.rel: the payload is nominally 0 kg: give min and max"},
        BadInput{"negative payload", "[uncertainty]\npayload = { min = -0.5, max = 1.0 }\n",
                 "uncertainty.payload.min: min bound must be in [0, 10000] kg (got -0.5)"},
        BadInput{"rel and min", "[uncertainty]\nm1 = { rel = 0.1, min = 1.0 }\n",
                 "uncertainty.m1.rel: give rel or min and max, not both"},
        BadInput{"half an interval", "[uncertainty]\nm1 = { min = 1.0 }\n",
                 "uncertainty.m1.max: required: give rel, or min and max"},
        BadInput{"unknown distribution",
                 "[uncertainty]\nm1 = { rel = 0.1 }\ndistribution = \"cauchy\"\n",
                 "uncertainty.distribution: unknown"},
        BadInput{"fractional samples", "[uncertainty]\nm1 = { rel = 0.1 }\nsamples = 2.5\n",
                 "uncertainty.samples: expected an integer in [1, 1000000], got the float 2.5"},
        BadInput{"no parameter", "[uncertainty]\nsamples = 10\n",
                 "uncertainty: names no parameter"},
        BadInput{"robust PDC without uncertainty",
                 "[[controller]]\nname = \"k\"\ntype = \"ts-pdc\"\nmodel = \"exact\"\n"
                 "robust = true\n",
                 "bad.toml:1: robust: controller 'k': needs an [uncertainty] table"},
        BadInput{"robust PDC on the thesis model",
                 "[[controller]]\nname = \"k\"\ntype = \"ts-pdc\"\nrobust = true\n",
                 "controller[1].robust: needs model = \"exact\""},
        BadInput{"robust discrete PDC",
                 "[[controller]]\nname = \"k\"\ntype = \"ts-pdc\"\nmodel = \"exact\"\n"
                 "sample_time = 0.01\nrobust = true\n",
                 "controller[1].robust: a continuous design only"},
        BadInput{"robust relaxed PDC",
                 "[[controller]]\nname = \"k\"\ntype = \"ts-pdc\"\nmodel = \"exact\"\n"
                 "conditions = \"tuan2001\"\nrobust = true\n",
                 "controller[1].robust: uses the thesis's pair conditions"},
        BadInput{"robust not a boolean",
                 "[[controller]]\nname = \"k\"\ntype = \"ts-pdc\"\nmodel = \"exact\"\n"
                 "robust = 1\n",
                 "controller[1].robust: expected true or false, got integer"},
        BadInput{"robust linear design",
                 "[[controller]]\nname = \"k\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1]\nR = [1, 1]\n"
                 "robust = true\n",
                 "controller[1].robust: not used by type \"lqr\""},
        BadInput{
            "a robust PDC over a box too wide for its bounds",
            "[[controller]]\nname = \"k\"\ntype = \"ts-pdc\"\nmodel = \"exact\"\n"
            "robust = true\n[uncertainty]\nl2 = { rel = 0.1 }\npayload = { min = 0, max = 1 }\n",
            "robust: controller 'k': uncertainty: a payload that varies needs l1 and l2 certain"},
        BadInput{"uncertain parameter not a table", "[uncertainty]\nm1 = 0.1\n",
                 "uncertainty.m1: expected a table"},
        BadInput{"negative plant payload", "[plant]\npayload = -1.0\n",
                 "plant.payload: must be in [0, 10000] kg (got -1)"},
        BadInput{"unknown key of a simulation's arm",
                 "[[simulation]]\nname = \"s\"\n[simulation.arm]\nm3 = 1.0\n",
                 "bad.toml:4: simulation[1].arm.m3: unknown key"},
        BadInput{"negative mass of a simulation's arm",
                 "[[simulation]]\nname = \"s\"\n[simulation.arm]\nm2 = -1.0\n",
                 "simulation[1].arm.m2: must be > 0 (got -1)"},
        BadInput{"delay without sampling", "[[simulation]]\nname = \"s\"\ndelay = 0.001\n",
                 "bad.toml:3: simulation[1].delay: only used with sample_time"},
        BadInput{"sensor without sampling",
                 "[[simulation]]\nname = \"s\"\n[simulation.sensor]\nseed = 1\n",
                 "simulation[1].sensor: only used with sample_time"},
        BadInput{"unknown sensor key",
                 "[[simulation]]\nname = \"s\"\nsample_time = 0.01\n[simulation.sensor]\n"
                 "bias = 1\n",
                 "bad.toml:5: simulation[1].sensor.bias: unknown key"},
        BadInput{
            "fractional seed",
            "[[simulation]]\nname = \"s\"\nsample_time = 0.01\n[simulation.sensor]\n"
            "seed = 1.5\n",
            "simulation[1].sensor.seed: expected an integer in [0, 9223372036854775807], got the "
            "float 1.5"},
        BadInput{"unknown velocity source",
                 "[[simulation]]\nname = \"s\"\nsample_time = 0.01\n[simulation.sensor]\n"
                 "velocity = \"tacho\"\n",
                 "simulation[1].sensor.velocity: unknown velocity \"tacho\""},
        BadInput{"sampling off the MuJoCo step",
                 "[[simulation]]\nname = \"s\"\nplant = \"mujoco\"\nsample_time = 0.00015\n",
                 "simulation[1].sample_time: must be a multiple of mujoco_timestep"},
        BadInput{"unknown key", "[plant]\nm1 = 1\nmass1 = 2\n",
                 "bad.toml:3: plant.mass1: unknown key"},
        BadInput{"unknown table", "[plantt]\nm1 = 1\n", "bad.toml:1: plantt: unknown key"},
        BadInput{"wrong type", "[plant]\nm2 = \"heavy\"\n",
                 "bad.toml:2: plant.m2: expected a number, got string"},
        BadInput{"bool", "[plant]\nd1 = true\n", "plant.d1: expected a number, got boolean"},
        BadInput{"plant not table", "plant = 3\n", "bad.toml:1: plant: expected a table"},
        BadInput{"inf", "[plant]\nI1 = inf\n", "bad.toml:2: plant.I1: expected a finite number"},
        BadInput{"nan", "[plant]\ng = nan\n", "bad.toml:2: plant.g: expected a finite number"},
        BadInput{"m <= 0", "[plant]\nm1 = 0\n", "bad.toml:2: plant.m1: must be > 0 (got 0)"},
        BadInput{"m < 0", "[plant]\nm2 = -1.5\n", "plant.m2: must be > 0 (got -1.5)"},
        BadInput{"I <= 0", "[plant]\nI2 = 0.0\n", "plant.I2: must be > 0"},
        BadInput{"l <= 0", "[plant]\nl2 = -0.45\n", "plant.l2: must be > 0"},
        BadInput{"lc < 0", "[plant]\nlc1 = -0.01\n", "plant.lc1: must be >= 0"},
        BadInput{"g < 0", "[plant]\ng = -9.81\n", "plant.g: must be >= 0"},
        BadInput{"d < 0", "[plant]\n\nd2 = -5\n", "bad.toml:3: plant.d2: must be >= 0"},
        BadInput{"name type", "name = 3\n", "bad.toml:1: name: expected a string"},
        BadInput{"empty name", "name = \"\"\n", "name: must not be empty"},
        BadInput{"controller type", "[[controller]]\nname = \"a\"\ntype = \"pid\"\n",
                 "bad.toml:3: controller[1].type: unknown type \"pid\""},
        BadInput{"controller no type", "[[controller]]\nname = \"a\"\n",
                 "controller[1].type: required"},
        BadInput{"mpc without sample_time",
                 "[[controller]]\nname = \"m\"\ntype = \"mpc\"\nhorizon = 10\nQ = [1, 1, 1, "
                 "1]\nR = [1, 1]\n",
                 "controller[1].sample_time: required for type \"mpc\""},
        BadInput{"mpc without horizon",
                 "[[controller]]\nname = \"m\"\ntype = \"mpc\"\nsample_time = 0.01\nQ = [1, 1, "
                 "1, 1]\nR = [1, 1]\n",
                 "controller[1].horizon: required for type \"mpc\""},
        BadInput{"mpc horizon not whole",
                 "[[controller]]\nname = \"m\"\ntype = \"mpc\"\nsample_time = 0.01\nhorizon = "
                 "2.5\nQ = [1, 1, 1, 1]\nR = [1, 1]\n",
                 "controller[1].horizon: must be a whole number in [1, 200] (got 2.5)"},
        BadInput{"mpc state_box without its price",
                 "[[controller]]\nname = \"m\"\ntype = \"mpc\"\nsample_time = 0.01\nhorizon = "
                 "5\nQ = [1, 1, 1, 1]\nR = [1, 1]\nstate_box = [1, 1, 2, 2]\n",
                 "controller[1].state_box: needs soft_penalty"},
        BadInput{"mpc soft_penalty without a box",
                 "[[controller]]\nname = \"m\"\ntype = \"mpc\"\nsample_time = 0.01\nhorizon = "
                 "5\nQ = [1, 1, 1, 1]\nR = [1, 1]\nsoft_penalty = 10\n",
                 "controller[1].soft_penalty: only with a state_box"},
        BadInput{"mpc run under another torque limit",
                 "[actuators]\ntorque_limit = [80, 15]\n[[controller]]\nname = \"m\"\ntype = "
                 "\"mpc\"\nsample_time = 0.01\nhorizon = 5\nQ = [1, 1, 1, 1]\nR = [1, 1]\n"
                 "[[simulation]]\nname = \"r\"\ncontroller = \"m\"\nsample_time = "
                 "0.01\ntorque_limit = [20, 2]\n",
                 "simulation[1].torque_limit: controller \"m\" (mpc) plans within [actuators]'s "
                 "torque limit ([80, 15] N m): its runs must have that limit (got [20, 2] N m)"},
        BadInput{"nmpc run without a limit",
                 "[actuators]\ntorque_limit = [80, 15]\n[[controller]]\nname = \"m\"\ntype = "
                 "\"nmpc\"\nsample_time = 0.01\nhorizon = 5\nQ = [1, 1, 1, 1]\nR = [1, 1]\n"
                 "[[simulation]]\nname = \"r\"\ncontroller = \"m\"\nsample_time = "
                 "0.01\ntorque_limit = \"none\"\n",
                 "(got none)"},
        BadInput{"mpc soft box over too many variables",
                 "[[controller]]\nname = \"m\"\ntype = \"mpc\"\nsample_time = 0.01\nhorizon = "
                 "51\nQ = [1, 1, 1, 1]\nR = [1, 1]\nstate_box = [1, 1, 2, 2]\nsoft_penalty = 1\n",
                 "controller[1].state_box: with a soft box, horizon x joints must be at most 100 "
                 "(got 51 x 2)"},
        BadInput{"design at beyond any reach",
                 "[[controller]]\nname = \"k\"\ntype = \"lqr\"\nat = [1e300, 0]\nQ = [1, 1, 1, "
                 "1]\nR = [1, 1]\n",
                 "controller[1].at: entry 1 must be within +-1000 rad (got 1e+300)"},
        BadInput{"mpc key on an lqr",
                 "[[controller]]\nname = \"k\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1]\nR = [1, "
                 "1]\nhorizon = 5\n",
                 "controller[1].horizon: not used by type \"lqr\""},
        BadInput{"controller no name", "[[controller]]\ntype = \"lqr\"\n",
                 "controller[1].name: a non-empty name is required"},
        BadInput{"lqr without Q", "[[controller]]\nname = \"a\"\ntype = \"lqr\"\nR = [1, 1]\n",
                 "controller[1].Q: required for type \"lqr\""},
        BadInput{"Q size",
                 "[[controller]]\nname = \"a\"\ntype = \"lqr\"\nQ = [1, 1, 1]\nR = [1, 1]\n",
                 "bad.toml:4: controller[1].Q: expected 4 numbers, got 3"},
        BadInput{"Q rows",
                 "[[controller]]\nname = \"a\"\ntype = \"lqr\"\nQ = [[1, 0], [0, 1]]\nR = [1, 1]\n",
                 "controller[1].Q: expected 4 rows of 4 numbers, got 2 rows"},
        BadInput{"Q not PSD",
                 "[[controller]]\nname = \"a\"\ntype = \"lqr\"\nQ = [1, -1, 1, 1]\nR = [1, 1]\n",
                 "controller[1].Q: must be positive semidefinite"},
        BadInput{"Q asymmetric",
                 "[[controller]]\nname = \"a\"\ntype = \"lqr\"\nQ = "
                 "[[1,1,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\nR = [1, 1]\n",
                 "controller[1].Q: must be symmetric"},
        BadInput{"R not PD",
                 "[[controller]]\nname = \"a\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1]\nR = [1, 0]\n",
                 "controller[1].R: must be positive definite"},
        BadInput{"R size",
                 "[[controller]]\nname = \"a\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1]\nR = [1]\n",
                 "controller[1].R: expected 2 numbers, got 1"},
        BadInput{"poles on lqr",
                 "[[controller]]\nname = \"a\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1]\nR = [1, "
                 "1]\npoles = [-1, -2, -3, -4]\n",
                 "controller[1].poles: not used by type \"lqr\""},
        BadInput{"place without poles", "[[controller]]\nname = \"a\"\ntype = \"place\"\n",
                 "controller[1].poles: required for type \"place\""},
        BadInput{"pole count", "[[controller]]\nname = \"a\"\ntype = \"place\"\npoles = [-1, -2]\n",
                 "controller[1].poles: expected 4 poles, got 2"},
        BadInput{"pole text",
                 "[[controller]]\nname = \"a\"\ntype = \"place\"\npoles = [-1, -2, -3, \"fast\"]\n",
                 "controller[1].poles: element 4 must be a finite number or a string"},
        BadInput{
            "unpaired pole",
            "[[controller]]\nname = \"a\"\ntype = \"place\"\npoles = [\"-1+2j\", -2, -3, -4]\n",
            "controller[1].poles: complex pole -1+2j has no conjugate partner"},
        BadInput{"multiplicity",
                 "[[controller]]\nname = \"a\"\ntype = \"place\"\npoles = [-1, -1, -1, -4]\n",
                 "controller[1].poles: pole -1 is repeated 3 times; at most 2"},
        BadInput{"Q on place",
                 "[[controller]]\nname = \"a\"\ntype = \"place\"\npoles = [-1, -2, -3, -4]\nQ = "
                 "[1, 1, 1, 1]\n",
                 "controller[1].Q: not used by type \"place\""},
        BadInput{
            "controller unknown key",
            "[[controller]]\nname = \"a\"\ntype = \"place\"\npoles = [-1, -2, -3, -4]\npole = 3\n",
            "bad.toml:5: controller[1].pole: unknown key"},
        BadInput{"duplicate name",
                 "[[controller]]\nname = \"a\"\ntype = \"place\"\npoles = [-1, -2, -3, -4]\n"
                 "[[controller]]\nname = \"a\"\ntype = \"place\"\npoles = [-1, -2, -3, -4]\n",
                 "bad.toml:6: controller[2].name: duplicate controller name \"a\""},
        BadInput{"observer N",
                 "[[observer]]\nname = \"o\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1]\nR = [1, 1]\nN = "
                 "[[0, 0], [0, 0], [0, 0], [0, 0]]\n",
                 "observer[1].N: not used by observers"},
        BadInput{"controller not array", "controller = 3\n",
                 "controller: expected [[controller]] tables"},
        BadInput{
            "at size",
            "[[controller]]\nname = \"a\"\ntype = \"place\"\npoles = [-1, -2, -3, -4]\nat = [0]\n",
            "controller[1].at: expected 2 numbers, got 1"},
        BadInput{"gain bound negative",
                 "[[controller]]\nname = \"t\"\ntype = \"ts-pdc\"\ngain_bound = -3\n",
                 "bad.toml:4: controller[1].gain_bound: must be > 0 (got -3)"},
        BadInput{"gain bound word",
                 "[[controller]]\nname = \"t\"\ntype = \"ts-pdc\"\ngain_bound = \"max\"\n",
                 "controller[1].gain_bound: expected a number > 0 or \"min\""},
        BadInput{"gain min with decay max",
                 "[[controller]]\nname = \"t\"\ntype = \"ts-pdc\"\ndecay = \"max\"\n"
                 "gain_bound = \"min\"\n",
                 "controller[1].gain_bound: \"min\" needs a fixed decay rate"},
        BadInput{"gain bound on an observer",
                 "[[observer]]\nname = \"o\"\ntype = \"ts\"\ngain_bound = 5\n",
                 "observer[1].gain_bound: not used by observers"}),
    [](const auto& info) {
      std::string s = info.param.label;
      for (char& ch : s) {
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      }
      return s;
    });

TEST(ScenarioTest, PdGravityRoundTripsByGainsAndByBandwidth) {
  const Scenario s = ParseScenario(R"(
[[controller]]
name = "given"
type = "pd-gravity"
at = [0.3, -0.2]
kp = [90, 40.5]
kd = [25, 1]

[[controller]]
name = "chosen"
type = "pd-gravity"
bandwidth = 30
damping = 0.8
)",
                                   "pd.toml");
  const Scenario back = ParseScenario(ToToml(s), "back.toml");
  for (const Scenario* t : {&s, &back}) {
    const ControllerSpec& given = *t->FindController("given");
    EXPECT_STREQ(given.type(), "pd-gravity");
    EXPECT_EQ(given.at, Eigen::Vector2d(0.3, -0.2));
    const auto& g = std::get<PdGravitySpec>(given.kind);
    ASSERT_TRUE(g.gains.has_value());
    EXPECT_EQ(g.gains->kp, Eigen::Vector2d(90.0, 40.5));
    EXPECT_EQ(g.gains->kd, Eigen::Vector2d(25.0, 1.0));
    const auto& c = std::get<PdGravitySpec>(t->FindController("chosen")->kind);
    EXPECT_FALSE(c.gains.has_value());
    EXPECT_EQ(c.bandwidth, 30.0);
    EXPECT_EQ(c.damping, 0.8);
  }
}

TEST(ScenarioTest, ThesisDefinesTheFiveLinearDesigns) {
  const Scenario s = ThesisScenario();
  ASSERT_EQ(s.controllers.size(), 8u);  // the thesis's seven and PD plus gravity
  ASSERT_EQ(s.observers.size(), 4u);
  ASSERT_TRUE(s.sweep.has_value());
  EXPECT_EQ(s.sweep->controller, "ts_sweep");
  // The resolved form keeps the sweep.
  EXPECT_TRUE(ParseScenario(ToToml(s), "again.toml").sweep.has_value());
  const ControllerSpec* lqr2 = s.FindController("lqr2");
  ASSERT_NE(lqr2, nullptr);
  EXPECT_EQ(Lqr(*lqr2).Q(2, 2), 1e-18);
  EXPECT_EQ(Place(*s.FindController("pp1")).poles(0), std::complex<double>(-50.0, 0.0));
  EXPECT_EQ(Lqr(*s.FindObserver("obs")).Q(3, 3), 1e6);
  EXPECT_EQ(s.FindController("nope"), nullptr);
}

TEST(ScenarioTest, ComplexPolesFullMatricesAndCrossTermsRoundTrip) {
  const Scenario s = ParseScenario(
      "[[controller]]\nname = \"c\"\ntype = \"place\"\npoles = [\"-3+2j\", \"-3-2j\", -1, "
      "\"-4.5e1\"]\nat = [0.1, -0.2]\n"
      "[[controller]]\nname = \"d\"\ntype = \"lqr\"\n"
      "Q = [[2, 1, 0, 0], [1, 2, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\nR = [[2, 0.5], [0.5, 1]]\n"
      "N = [[0.1, 0], [0, 0.1], [0, 0], [0, 0]]\n"
      "[[observer]]\nname = \"o\"\ntype = \"place\"\npoles = [\"-10+1i\", \"-10-1i\", -20, -20]\n",
      "c.toml");
  EXPECT_EQ(Place(s.controllers[0]).poles(0), std::complex<double>(-3.0, 2.0));
  EXPECT_EQ(Place(s.controllers[0]).poles(3), std::complex<double>(-45.0, 0.0));
  EXPECT_EQ(Lqr(s.controllers[1]).Q(0, 1), 1.0);
  EXPECT_EQ(Lqr(s.controllers[1]).R(0, 1), 0.5);
  ASSERT_TRUE(Lqr(s.controllers[1]).N.has_value());
  const Scenario back = ParseScenario(ToToml(s), "back.toml");
  ASSERT_EQ(back.controllers.size(), 2u);
  EXPECT_EQ(Place(back.controllers[0]).poles, Place(s.controllers[0]).poles);
  EXPECT_EQ(back.controllers[0].at, s.controllers[0].at);
  EXPECT_EQ(Lqr(back.controllers[1]).Q, Lqr(s.controllers[1]).Q);
  EXPECT_EQ(Lqr(back.controllers[1]).R, Lqr(s.controllers[1]).R);
  EXPECT_EQ(*Lqr(back.controllers[1]).N, *Lqr(s.controllers[1]).N);
  EXPECT_EQ(Place(back.observers[0]).poles, Place(s.observers[0]).poles);
}

TEST(ScenarioTest, ThesisSimulationsAreTheFiguresPanels) {
  const Scenario s = ThesisScenario();
  ASSERT_EQ(s.simulations.size(), 32u);  // 31 panels and the run of PD plus gravity
  EXPECT_EQ(s.FindSimulation("fig5_5b")->plant, PlantKind::kMujoco);
  EXPECT_EQ(*s.FindSimulation("fig5_5b")->observer, "obs");
  const SimulationSpec* fig = s.FindSimulation("fig3_8b");
  ASSERT_NE(fig, nullptr);
  EXPECT_EQ(fig->plant, PlantKind::kNonlinear);
  EXPECT_EQ(*fig->controller, "lqr2");
  EXPECT_EQ(*fig->observer, "obs");
  EXPECT_EQ(*fig->options.velocity_limit, Eigen::Vector2d::Constant(5.0));
  EXPECT_EQ(fig->options.t_end, 2.0);
  EXPECT_EQ(s.FindSimulation("fig2_5a")->options.t_end, 8.0);
  EXPECT_EQ(s.FindSimulation("fig3_2a")->plant, PlantKind::kLinear);
}

TEST(ScenarioTest, RoaBoxRoundTrips) {
  EXPECT_FALSE(ParseScenario("", "a.toml").roa.has_value());
  const Scenario s = ParseScenario("\n[roa]\nbox = [0.25, 0.75, 2, 4.5]\n", "a.toml");
  ASSERT_TRUE(s.roa.has_value());
  EXPECT_EQ(s.roa->box, model::Vector4d(0.25, 0.75, 2.0, 4.5));
  EXPECT_EQ(s.roa->line, 2);
  const Scenario back = ParseScenario(ToToml(s), "b.toml");
  ASSERT_TRUE(back.roa.has_value());
  EXPECT_EQ(back.roa->box, s.roa->box);
}

TEST(ScenarioTest, UncertaintyResolvesToIntervalsAndRoundTrips) {
  const Scenario s = ParseScenario(
      "[plant]\nm1 = 20.0\n"
      "[uncertainty]\npayload = { min = 0.0, max = 2.0 }\nd1 = { min = 2.0, max = 8.0 }\n"
      "m1 = { rel = 0.1 }\ndistribution = \"normal\"\nsamples = 50\nseed = 7\n",
      "u.toml");
  ASSERT_TRUE(s.uncertainty.has_value());
  const UncertaintySpec& u = *s.uncertainty;
  // [plant]'s order, then the payload; rel about the scenario's own nominal value.
  ASSERT_EQ(u.parameters.size(), 3u);
  EXPECT_EQ(u.parameters[0].name, "m1");
  EXPECT_DOUBLE_EQ(u.parameters[0].min, 18.0);
  EXPECT_DOUBLE_EQ(u.parameters[0].max, 22.0);
  EXPECT_EQ(u.parameters[1].name, "d1");
  EXPECT_EQ(u.parameters[2].name, "payload");
  EXPECT_EQ(u.distribution, Distribution::kNormal);
  EXPECT_EQ(u.samples, 50);
  EXPECT_EQ(u.seed, 7u);
  const Scenario back = ParseScenario(ToToml(s), "back.toml");
  ASSERT_TRUE(back.uncertainty.has_value());
  ASSERT_EQ(back.uncertainty->parameters.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(back.uncertainty->parameters[k].name, u.parameters[k].name);
    EXPECT_EQ(back.uncertainty->parameters[k].min, u.parameters[k].min);
    EXPECT_EQ(back.uncertainty->parameters[k].max, u.parameters[k].max);
  }
  EXPECT_EQ(back.uncertainty->distribution, u.distribution);
  // A robust PDC keeps its flag.
  const Scenario r = ParseScenario(
      "[[controller]]\nname = \"k\"\ntype = \"ts-pdc\"\nmodel = \"exact\"\nrobust = true\n"
      "[uncertainty]\nd1 = { min = 2.0, max = 8.0 }\n",
      "r.toml");
  EXPECT_TRUE(std::get<TsPdcSpec>(r.controllers[0].kind).robust);
  EXPECT_TRUE(std::get<TsPdcSpec>(ParseScenario(ToToml(r), "r2.toml").controllers[0].kind).robust);
  EXPECT_EQ(back.uncertainty->seed, u.seed);
}

// A payload in [plant] is folded into link 2 (model::WithPayload), and the resolved scenario
// keeps the same arm without it.
TEST(ScenarioTest, PlantPayloadFoldsIntoLinkTwo) {
  const Scenario s = ParseScenario("[plant]\npayload = 1.5\n", "p.toml");
  const model::ArmParameters nominal;
  EXPECT_DOUBLE_EQ(s.plant.m2, nominal.m2 + 1.5);
  EXPECT_DOUBLE_EQ(s.plant.m2 * s.plant.lc2, nominal.m2 * nominal.lc2 + 1.5 * nominal.l2);
  EXPECT_DOUBLE_EQ(
      s.plant.I2 + s.plant.m2 * s.plant.lc2 * s.plant.lc2,
      nominal.I2 + nominal.m2 * nominal.lc2 * nominal.lc2 + 1.5 * nominal.l2 * nominal.l2);
  const Scenario back = ParseScenario(ToToml(s), "back.toml");
  EXPECT_EQ(back.plant.m2, s.plant.m2);
  EXPECT_EQ(back.plant.lc2, s.plant.lc2);
  EXPECT_EQ(back.plant.I2, s.plant.I2);
}

// [simulation.arm]: the run's plant differs from [plant] in the keys given, and keeps the rest
// of [plant] (not Table 2.2's values).
TEST(ScenarioTest, ASimulationsOwnArmStartsFromThePlantAndRoundTrips) {
  const Scenario s = ParseScenario(
      "[plant]\nm1 = 20.0\n[[simulation]]\nname = \"a\"\n[simulation.arm]\nd1 = 7.0\n"
      "payload = 1.0\n[[simulation]]\nname = \"b\"\n",
      "a.toml");
  ASSERT_TRUE(s.simulations[0].arm.has_value());
  EXPECT_FALSE(s.simulations[1].arm.has_value());
  const model::ArmParameters& arm = PlantOf(s, s.simulations[0]);
  EXPECT_EQ(arm.m1, 20.0);
  EXPECT_EQ(arm.d1, 7.0);
  EXPECT_DOUBLE_EQ(arm.m2, model::ArmParameters{}.m2 + 1.0);
  EXPECT_EQ(&PlantOf(s, s.simulations[1]), &s.plant);
  const Scenario back = ParseScenario(ToToml(s), "b.toml");
  ASSERT_TRUE(back.simulations[0].arm.has_value());
  for (const model::ParameterField& f : model::ArmParameterFields()) {
    EXPECT_EQ((*back.simulations[0].arm).*f.member, arm.*f.member) << f.name;
  }
  EXPECT_FALSE(back.simulations[1].arm.has_value());
}

TEST(ScenarioTest, SimulationsRoundTrip) {
  const Scenario s = ParseScenario(
      "[[controller]]\nname = \"c\"\ntype = \"place\"\npoles = [-1, -2, -3, -4]\n"
      "[[simulation]]\nname = \"r\"\nplant = \"linear\"\ncontroller = \"c\"\n"
      "integrator = \"rk4\"\ndt = 0.0005\ntorque_limit = [10, 20]\nx0 = [0.1, 0, 0, 0]\n",
      "a.toml");
  const Scenario back = ParseScenario(ToToml(s), "b.toml");
  ASSERT_EQ(back.simulations.size(), 1u);
  EXPECT_EQ(back.simulations[0].options.integrator, sim::Integrator::kRk4);
  EXPECT_EQ(back.simulations[0].options.dt, 0.0005);
  EXPECT_EQ(*back.simulations[0].options.torque_limit, Eigen::Vector2d(10, 20));
  EXPECT_EQ(back.simulations[0].x0, s.simulations[0].x0);
}

TEST(ScenarioTest, SampledSimulationsRoundTrip) {
  const Scenario s = ParseScenario(
      "[[simulation]]\nname = \"d\"\nsample_time = 0.002\ndelay = 0.0005\n"
      "[simulation.sensor]\nq_resolution = 1e-4\nnoise_std = [1e-4, 1e-4, 0, 0]\nseed = 42\n"
      "velocity = \"difference\"\n"
      "[[simulation]]\nname = \"c\"\n",
      "a.toml");
  ASSERT_EQ(s.simulations.size(), 2u);
  ASSERT_TRUE(s.simulations[0].options.sampling.has_value());
  EXPECT_FALSE(s.simulations[1].options.sampling.has_value());
  const Scenario back = ParseScenario(ToToml(s), "b.toml");
  ASSERT_EQ(back.simulations.size(), 2u);
  ASSERT_TRUE(back.simulations[0].options.sampling.has_value());
  EXPECT_FALSE(back.simulations[1].options.sampling.has_value());
  const sim::Sampling& d = *back.simulations[0].options.sampling;
  EXPECT_EQ(d.sample_time, 0.002);
  EXPECT_EQ(d.delay, 0.0005);
  EXPECT_EQ(d.sensor.q_resolution, 1e-4);
  EXPECT_EQ(d.sensor.noise_std, model::Vector4d(1e-4, 1e-4, 0, 0));
  EXPECT_EQ(d.sensor.seed, 42u);
  EXPECT_EQ(d.sensor.velocity, sim::VelocitySource::kDifference);
}

TEST(ScenarioTest, DiscreteDesignsRoundTrip) {
  const Scenario s = ParseScenario(
      "[[controller]]\nname = \"z\"\ntype = \"place\"\nsample_time = 0.01\n"
      "poles_z = [0.9, 0.8, \"0.7+0.1j\", \"0.7-0.1j\"]\n"
      "[[controller]]\nname = \"p\"\ntype = \"ts-pdc\"\nsample_time = 0.005\n"
      "[[observer]]\nname = \"o\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1]\nR = [1, 1]\n"
      "sample_time = 0.01\nform = \"predictor\"\n"
      "[[observer]]\nname = \"c\"\ntype = \"place\"\npoles = [-1, -2, -3, -4]\n"
      "[[simulation]]\nname = \"s\"\ncontroller = \"z\"\nobserver = \"o\"\n"
      "sample_time = 0.01\n",
      "d.toml");
  const Scenario back = ParseScenario(ToToml(s), "e.toml");
  ASSERT_EQ(back.controllers.size(), 2u);
  EXPECT_EQ(back.controllers[0].sample_time, 0.01);
  const PlaceSpec& z = std::get<PlaceSpec>(back.controllers[0].kind);
  EXPECT_TRUE(z.z_plane);
  EXPECT_EQ(z.poles, std::get<PlaceSpec>(s.controllers[0].kind).poles);
  EXPECT_EQ(back.controllers[1].sample_time, 0.005);
  EXPECT_EQ(back.observers[0].sample_time, 0.01);
  EXPECT_EQ(back.observers[0].form, linear::DiscreteObserverForm::kPredictor);
  EXPECT_FALSE(back.observers[1].sample_time.has_value());
  EXPECT_FALSE(std::get<PlaceSpec>(back.observers[1].kind).z_plane);
}

TEST(ScenarioTest, FuzzySpecsRoundTrip) {
  const Scenario s = ParseScenario(
      "[[controller]]\nname = \"t\"\ntype = \"ts-pdc\"\nmodel = \"exact\"\ndecay = \"max\"\n"
      "input_bound = 500\nx0 = [0.2, 0.1, 0, 0]\nconditions = \"tuan2001\"\nbox = [0.4, 0.4, 3, "
      "3]\n"
      "[[observer]]\nname = \"o\"\ntype = \"ts\"\ndecay = 0.3\npremises_from = \"plant\"\n",
      "f.toml");
  const Scenario back = ParseScenario(ToToml(s), "g.toml");
  const TsPdcSpec& c = std::get<TsPdcSpec>(back.controllers[0].kind);
  EXPECT_EQ(c.ts.model, fuzzy::TsModelKind::kExact);
  EXPECT_FALSE(c.decay.has_value());
  EXPECT_EQ(*c.input_bound, 500.0);
  EXPECT_EQ(*c.x0, model::Vector4d(0.2, 0.1, 0, 0));
  EXPECT_EQ(c.conditions, fuzzy::PdcConditions::kTuan2001);
  EXPECT_EQ(c.ts.box, model::Vector4d(0.4, 0.4, 3, 3));
  const TsObserverSpec& o = std::get<TsObserverSpec>(back.observers[0].kind);
  EXPECT_EQ(o.decay, 0.3);
  EXPECT_EQ(o.premises_from, fuzzy::PremiseSource::kPlant);
}

TEST(ScenarioTest, GainBoundsRoundTrip) {
  const Scenario s = ParseScenario(
      "[[controller]]\nname = \"a\"\ntype = \"ts-pdc\"\ndecay = 0.4\ngain_bound = 50\n"
      "[[controller]]\nname = \"b\"\ntype = \"ts-pdc\"\ndecay = 0.4\ngain_bound = \"min\"\n",
      "k.toml");
  const Scenario back = ParseScenario(ToToml(s), "l.toml");
  const auto& a = std::get<TsPdcSpec>(back.controllers[0].kind);
  const auto& b = std::get<TsPdcSpec>(back.controllers[1].kind);
  EXPECT_EQ(*a.gain_bound, 50.0);
  EXPECT_FALSE(a.minimize_gain);
  EXPECT_FALSE(b.gain_bound.has_value());
  EXPECT_TRUE(b.minimize_gain);
}

TEST(ScenarioTest, ParseComplexForms) {
  const Scenario s = ParseScenario(
      "[[controller]]\nname = \"c\"\ntype = \"place\"\npoles = [\"2j\", \"-2j\", \"-1e-1-0j\", \" "
      "-3 \"]\n",
      "p.toml");
  EXPECT_EQ(Place(s.controllers[0]).poles(0), std::complex<double>(0.0, 2.0));
  EXPECT_EQ(Place(s.controllers[0]).poles(1), std::complex<double>(0.0, -2.0));
  EXPECT_EQ(Place(s.controllers[0]).poles(2), std::complex<double>(-0.1, 0.0));
  EXPECT_EQ(Place(s.controllers[0]).poles(3), std::complex<double>(-3.0, 0.0));
}

TEST(ScenarioTest, MissingFileIsAScenarioError) {
  EXPECT_THROW(LoadScenarioFile("/nonexistent/armctl.toml"), ScenarioError);
  try {
    LoadScenarioFile("/nonexistent/armctl.toml");
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/armctl.toml: cannot open"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace armctl::scenario
