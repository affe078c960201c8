// The [robot] table (issue 37): what a scenario of an n-joint arm accepts, and every refusal
// with file, line, key and reason: a missing or bad arm file, sizes that are not the arm's, and
// what is made for the 2-link [plant] only.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "armctl/control/reference.hpp"
#include "armctl/scenario/scenario.hpp"
#include "support/test_support.hpp"

namespace armctl::scenario {
namespace {

namespace fs = std::filesystem;

// The scenario text read as if it were scenarios/robot.toml (arms/ beside it).
const std::string kSource = (fs::path(testing::SourceDir()) / "scenarios/robot.toml").string();

std::string RobotRefusal(const std::string& text) {
  try {
    ParseScenario(text, kSource);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "accepted";
}

constexpr const char* kPlanar3 = "[robot]\nurdf = \"arms/planar3.urdf\"\n";
constexpr const char* kLqr3 =
    "[[controller]]\nname = \"k\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1, 1, 1]\nR = [1, 1, 1]\n";

constexpr const char* kLqr2 =
    "[[controller]]\nname = \"k\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1]\nR = [1, 1]\n";

std::string Planar3(const std::string& tables) { return std::string(kPlanar3) + tables; }

std::string RobotRun(const std::string& keys) {
  return Planar3(std::string(kLqr3) + "[[simulation]]\nname = \"r\"\ncontroller = \"k\"\n" + keys);
}

TEST(RobotScenarioTest, TheArmSizesEveryTable) {
  const Scenario s = ParseScenario(RobotRun("x0 = [0.1, 0, 0, 0, 0, 0]\n"), kSource);
  ASSERT_TRUE(s.robot);
  EXPECT_EQ(s.joints(), 3);
  EXPECT_EQ(s.robot->format, "urdf");
  EXPECT_EQ(s.controllers[0].at, Eigen::VectorXd::Zero(3));
  EXPECT_EQ(s.simulations[0].x0.size(), 6);
  // The file's efforts are the run's torque limits.
  ASSERT_TRUE(s.simulations[0].joint_torque_limit);
  EXPECT_EQ(*s.simulations[0].joint_torque_limit, Eigen::Vector3d(120, 40, 10));
  EXPECT_FALSE(s.simulations[0].options.torque_limit);
  const Scenario none = ParseScenario(RobotRun("torque_limit = \"none\"\n"), kSource);
  EXPECT_FALSE(none.simulations[0].joint_torque_limit);
  const Scenario one = ParseScenario(RobotRun("torque_limit = 5\n"), kSource);
  EXPECT_EQ(*one.simulations[0].joint_torque_limit, Eigen::Vector3d::Constant(5));
  // An entry "none" frees its joint (+inf), written back as it is read; all "none" is none.
  const Scenario some = ParseScenario(RobotRun("torque_limit = [5, \"none\", 2]\n"), kSource);
  const Eigen::Vector3d free_elbow(5, std::numeric_limits<double>::infinity(), 2);
  EXPECT_EQ(*some.simulations[0].joint_torque_limit, free_elbow);
  const std::string written = ToToml(some);
  EXPECT_NE(written.find("torque_limit = [5.0, \"none\", 2.0]"), std::string::npos) << written;
  EXPECT_EQ(*ParseScenario(written, kSource).simulations[0].joint_torque_limit, free_elbow);
  const Scenario all =
      ParseScenario(RobotRun("torque_limit = [\"none\", \"none\", \"none\"]\n"), kSource);
  EXPECT_FALSE(all.simulations[0].joint_torque_limit);
  for (const char* bad : {"[5, \"x\", 2]", "[5, -1, 2]", "[5, nan, 2]", "[5, inf, 2]"}) {
    EXPECT_NE(RobotRefusal(RobotRun(fmt::format("torque_limit = {}\n", bad)))
                  .find("simulation[1].torque_limit: entry 2 must be a finite number > 0 or "
                        "\"none\""),
              std::string::npos)
        << bad;
  }
  EXPECT_NE(RobotRefusal(RobotRun("torque_limit = [5, 2]\n")).find("simulation[1].torque_limit: "),
            std::string::npos);
  const Scenario g =
      ParseScenario("[robot]\nurdf = \"arms/planar3.urdf\"\ngravity = [0, -9.81, 0]\n", kSource);
  EXPECT_EQ(g.robot->chain.gravity, Eigen::Vector3d(0, -9.81, 0));
}

TEST(RobotScenarioTest, RefusalsNameTheKeyAndTheReason) {
  const std::string robot_line = fmt::format("{}:", kSource);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"[robot]\n", "robot.urdf: required: urdf = \"arm.urdf\" or mjcf"},
      {"[robot]\nurdf = \"arms/planar3.urdf\"\nmjcf = \"a.xml\"\n", "give urdf or mjcf, not both"},
      {"[robot]\nurdf = \"arms/missing.urdf\"\n", "robot.urdf:"},
      {"[robot]\nurdf = \"\"\n", "robot.urdf: must name a file"},
      {"[robot]\nurdf = \"a\\u0007b\"\n", "no control characters"},
      {"[robot]\nurdf = \"arms/planar3.urdf\"\ngravity = [0, 0, 1e9]\n", "robot.gravity"},
      {"[robot]\nurdf = \"arms/planar3.urdf\"\nmass = 3\n", "robot.mass"},
      {Planar3("[plant]\nm1 = 1\n"), "plant: not used by a [robot] scenario"},
      {Planar3("[actuators]\ntorque_limit = 1\n"), "actuators: not used by a [robot]"},
      {Planar3("[roa]\n"), "roa: not used by a [robot] scenario yet"},
      {Planar3("[uncertainty]\nm1 = { rel = 0.1 }\n"),
       "uncertainty.m1: not a parameter of this arm: a [robot]'s are link1..link3 (mass, com), "
       "joint1..joint3 (damping) and payload"},
      {Planar3("[uncertainty]\nlink4.mass = { rel = 0.1 }\n"), "uncertainty.link4: not a"},
      {Planar3("[uncertainty]\n\"link2.mass\" = { rel = 0.1 }\n"),
       "one quoted key with a dot in its name"},
      {Planar3("[uncertainty]\nlink0.mass = { rel = 0.1 }\n"), "uncertainty.link0: not a"},
      {Planar3("[uncertainty]\nlink2.inertia = { rel = 0.1 }\n"), "uncertainty.link2.inertia"},
      {Planar3("[uncertainty]\nlink2.mass = { rel = 1 }\n"),
       "uncertainty.link2.mass.rel: must be in [0, 1)"},
      {Planar3("[uncertainty]\nlink2.mass = { min = 0, max = 5 }\n"),
       "uncertainty.link2.mass.min: min bound must be in [1e-06, 1e+06] kg"},
      {Planar3("[uncertainty]\njoint2.damping = { min = -1, max = 5 }\n"),
       "uncertainty.joint2.damping.min"},
      {Planar3("[uncertainty]\npayload = { rel = 0.1 }\n"), "uncertainty.payload.rel"},
      {Planar3("[uncertainty]\nsamples = 10\n"),
       "uncertainty: names no parameter: give at least one of linkK.mass"},
      {"[robot]\nurdf = \"arms/panda.urdf\"\n[uncertainty]\njoint1.damping = { rel = 0.1 }\n",
       "uncertainty.joint1.damping.rel: joint 1's damping is nominally 0: give min and max"},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1]\nR = [1, 1]\n"),
       "controller[1].Q"},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"lqr\"\nat = [0, 0]\nQ = [1, 1, 1, 1, 1, "
               "1]\nR = [1, 1, 1]\n"),
       "controller[1].at"},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"place\"\npoles = [-1, -2, -3, -4]\n"),
       "controller[1].poles"},
      {Planar3("[[controller]]\nname = \"m\"\ntype = \"mpc\"\nat = [0, 0, 0]\nsample_time = "
               "0.01\nhorizon = 150\nQ = [1, 1, 1, 1, 1, 1]\nR = [1, 1, 1]\n"),
       "controller[1].horizon: horizon x joints = 150 x 3 QP variables, more than the bound 400"},
      {Planar3("[[controller]]\nname = \"m\"\ntype = \"nmpc\"\nat = [0, 0, 0]\nsample_time = "
               "0.01\nhorizon = 5\nQ = [1, 1, 1, 1, 1, 1]\nR = [1, 1, 1]\n[[simulation]]\nname = "
               "\"r\"\ncontroller = \"m\"\nsample_time = 0.01\ntorque_limit = 5\n"),
       "simulation[1].torque_limit: controller \"m\" (nmpc) plans within the robot file's efforts "
       "([120, 40, 10] N m): its runs must have that limit (got [5, 5, 5] N m)"},
      {Planar3("[[controller]]\nname = \"m\"\ntype = \"mpc\"\nat = [0, 0, 0]\nsample_time = "
               "0.01\nhorizon = 5\nQ = [1, 1, 1, 1, 1, 1]\nR = [1, 1, 1]\n[[simulation]]\nname = "
               "\"r\"\ncontroller = \"m\"\nsample_time = 0.01\ndelay = \"soon\"\n"),
       "simulation[1].delay: a number of seconds, or \"solve\""},
      {RobotRun("sample_time = 0.01\ndelay = \"solve\"\n"),
       "simulation[1].delay: \"solve\" is the measured solve time of an mpc or nmpc"},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"ts-pdc\"\n"),
       "controller[1].type: \"ts-pdc\" is designed on the 2-link [plant] only"},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"pd-gravity\"\nkp = [4, 4]\nkd = 1\n"),
       "controller[1].kp: expected 3 numbers, got 2"},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"pd-gravity\"\nkp = 4\nkd = -1\n"),
       "controller[1].kd: each gain must be in (0, 1e+06]"},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"pd-gravity\"\nkp = 4\n"),
       "controller[1].kd: required for type \"pd-gravity\""},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"pd-gravity\"\nkp = 4\nkd = 1\n"
               "bandwidth = 5\n"),
       "controller[1].bandwidth: give kp and kd, or bandwidth, not both"},
      {Planar3("[[observer]]\nname = \"o\"\ntype = \"ts\"\n"), "observer[1].type"},
      {RobotRun("x0 = [0.1, 0, 0, 0]\n"), "simulation[1].x0"},
      {RobotRun("disturbance = { joint = 4, start = 0, torque = 1 }\n"),
       "simulation[1].disturbance.joint"},
      {RobotRun("disturbance = { joint = \"elbow\", start = 0, torque = 1 }\n"),
       "simulation[1].disturbance.joint: the arm has no moving joint named 'elbow'"},
      {RobotRun("disturbance = [{ joint = 1, start = 0, torque = 1 }, { joint = 1, start = 99, "
                "torque = 1 }]\n"),
       "simulation[1].disturbance[2].start: must be in [0, t_end = 2) s (got 99)"},
      {RobotRun("disturbance = { joint = 1, start = 0, duration = 0, torque = 1 }\n"),
       "simulation[1].disturbance.duration: must be at least 1e-06 s"},
      {RobotRun("disturbance = { joint = 1, start = 0, torque = 1e300 }\n"),
       "simulation[1].disturbance.torque"},
      {RobotRun("disturbance = { joint = 1, start = 0, torque = 1, force = 2 }\n"),
       "simulation[1].disturbance.force"},
      {RobotRun("payload = { mass = -1, start = 0 }\n"), "simulation[1].payload.mass"},
      {RobotRun("payload = { mass = 1 }\n"), "simulation[1].payload.start: required"},
      {RobotRun("plant = \"linear\"\npayload = { mass = 1, start = 1 }\n"),
       "simulation[1].payload: only on the nonlinear plant"},

      {Planar3("[[controller]]\nname = \"k\"\ntype = \"computed-torque\"\nKp = 4\n"),
       "controller[1].Kd: required for type \"computed-torque\""},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"computed-torque\"\nKp = [4, 4]\nKd = 1\n"),
       "controller[1].Kp"},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"computed-torque\"\nKp = 4\nKd = 1\n"
               "Ki = [1, 1, 9]\n"),
       "controller[1].Ki: joint 3's error polynomial"},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"computed-torque\"\nKp = 4\nKd = 1\n"
               "natural_frequency = 3\n"),
       "controller[1].natural_frequency: give Kp and Kd"},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"computed-torque\"\nKp = 4\nKd = 1\n"
               "sample_time = 1e-3\n"),
       "controller[1].sample_time: \"computed-torque\" is a continuous law"},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"sliding-mode\"\nlambda = 1\neta = 1\n"
               "boundary_layer = 0\n"),
       "controller[1].boundary_layer: entry 1 must be in (0, 1e+08]"},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"passivity\"\nlambda = 1\nKd = nan\n"),
       "controller[1].Kd"},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"adaptive\"\nlambda = 1\nKd = 1\n"),
       "controller[1].gamma: required for type \"adaptive\""},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"adaptive\"\nlambda = 1\nKd = 1\n"
               "gamma = [1, 2]\n"),
       "controller[1].gamma"},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"adaptive\"\nlambda = 1\nKd = 1\n"
               "gamma = 1\ntheta0 = 1e300\n"),
       "controller[1].theta0"},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"passivity\"\nlambda = 1\nKd = 1\n"
               "eta = 1\n"),
       "controller[1].eta"},
      {RobotRun("reference = { type = \"quintic\", to = 0.5 }\n"),
       "simulation[1].reference.duration: required"},
      {RobotRun("reference = { type = \"quintic\", to = 0.5, duration = -1 }\n"),
       "simulation[1].reference.duration: must be in [0.001, 1e+06]"},
      {RobotRun("reference = { type = \"quintic\", to = 0.5, duration = 1e-300 }\n"),
       "simulation[1].reference.duration: must be in [0.001, 1e+06]"},
      {"[robot]\nurdf = \"arms/thesis_arm.urdf\"\n" + std::string(kLqr2) +
           "[[simulation]]\nname = \"r\"\ncontroller = \"k\"\nreference = { type = "
           "\"quintic\", to = [1e308, 0], duration = 1 }\n",
       "simulation[1].reference.to: joint 1's desired angle 1e+308 is beyond +-1000"},
      {RobotRun("reference = { type = \"sinusoid\", amplitude = 0.1, frequency = -1 }\n"),
       "simulation[1].reference.frequency: entry 1 must be in [0, 1000] Hz"},
      {RobotRun("reference = { type = \"sinusoid\", amplitude = 1e9, frequency = 1 }\n"),
       "simulation[1].reference.amplitude"},
      {Planar3("[[controller]]\nname = \"k\"\ntype = \"sliding-mode\"\nlambda = 1\neta = 1\n"
               "boundary_layer = 1e-9\n"),
       "controller[1].boundary_layer: entry 1 must be at least 0.0001 rad/s"},
      {RobotRun("reference = { type = \"sinusoid\", amplitude = 0.5, frequency = 1000 }\n"),
       "simulation[1].reference.frequency: joint 1's peak acceleration"},
      {RobotRun("reference = { type = \"quintic\", to = 0.5, duration = 1e-3 }\n"),
       "simulation[1].reference.duration: the move's peak acceleration"},
      {RobotRun("reference = { type = \"ramp\" }\n"),
       "simulation[1].reference.type: unknown reference type \"ramp\""},
      {RobotRun("reference = { type = \"quintic\", to = 0.5, duration = 1, speed = 2 }\n"),
       "simulation[1].reference.speed"},
      {Planar3("[[simulation]]\nname = \"r\"\nreference = { type = \"quintic\", to = 0.5, "
               "duration = 1 }\n"),
       "simulation[1].reference: a reference needs a controller"},
      {RobotRun("integrator = \"rk4\"\n"),
       "simulation[1].integrator: not used by a run on a [robot]"},
      {RobotRun("velocity_limit = 2\n"), "simulation[1].velocity_limit"},
      {RobotRun("sample_time = 1e-3\ndelay = 2e-3\n"),
       "simulation[1].delay: must be in [0, sample_time = 0.001]"},
      {RobotRun("delay = 1e-3\n"), "simulation[1].delay: only used with sample_time"},
      {RobotRun("sample_time = 1e-3\nsensor = { noise_std = [1, 1, 1, 1] }\n"),
       "simulation[1].sensor.noise_std"},
      {RobotRun("sample_time = 1e-3\nsensor = { noise_std = [1e300, 0, 0, 0, 0, 0] }\n"),
       "simulation[1].sensor.noise_std: entry 1 must be in [0, 100]"},
      {RobotRun("sample_time = 1e-3\nsensor = { noise_std = [0, 0, 0, 1, 1, 1], velocity = "
                "\"difference\" }\n"),
       "the last 3 entries of noise_std must be 0"},
      {RobotRun("torque_limit = [1, 2]\n"), "simulation[1].torque_limit"},
      {RobotRun("torque_limit = [1, 0, 2]\n"), "entry 2 must be a finite number > 0 or \"none\""},
      {RobotRun("torque_limit = 0\n"), "simulation[1].torque_limit: must be > 0"},
      {RobotRun("torque_limit = \"off\"\n"),
       "expected a number, 3 entries (each a number or \"none\") or \"none\""},
      {RobotRun("plant = \"mujoco\"\n"), "simulation[1].sample_time: required: MuJoCo runs"},
      {RobotRun("[simulation.arm]\nm1 = 1\n"), "simulation[1].arm"},
      {RobotRun("t_end = -1\n"), "simulation[1].t_end"},
      {RobotRun("rel_tol = 1e-300\n"), "simulation[1].rel_tol: must be in [1e-13, 0.1]"},
      {RobotRun("abs_tol = 1e-300\n"), "simulation[1].abs_tol"},
      {"[robot]\nmjcf = \"arms/planar3.urdf\"\n", "robot.mjcf: names a .urdf file"},
      {Planar3("[[observer]]\nname = \"o\"\ntype = \"place\"\nsample_time = 1e-3\n"
               "poles_z = [0.5, 0.5, 0.6, 0.6, 0.7, 0.7]\n"),
       "observer[1].sample_time: an observer on a [robot] is a continuous design"},
      {"[robot]\nurdf = \"arms/panda.urdf\"\n[[controller]]\nname = \"k\"\ntype = \"place\"\n"
       "poles = [-1, -2, -3, -4, -5, -6, -7, -8, -9, -10, -11, -12, -13, -14]\n",
       "controller[1].at: joint 4 (panda_joint4) at 0 is outside its travel"},
      {"[robot]\nurdf = \"arms/panda.urdf\"\n[[simulation]]\nname = \"r\"\n"
       "x0 = [0, 0, 0, 0.5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n",
       "simulation[1].x0: joint 4 (panda_joint4) at 0.5 is outside its travel"},
  };
  for (const auto& [text, expected] : cases) {
    const std::string why = RobotRefusal(text);
    EXPECT_NE(why.find(expected), std::string::npos) << text << "\n-> " << why;
    EXPECT_EQ(why.rfind(robot_line, 0), 0u) << why;
    EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  }
}

// The tracking kinds and a run's reference load back from what `armctl scenario` prints, and are
// refused on the 2-link [plant].
TEST(RobotScenarioTest, TrackingKindsAndReferencesRoundTrip) {
  const Scenario s =
      LoadScenarioFile(fs::path(testing::SourceDir()) / "scenarios/manipulators.toml");
  const Scenario back = ParseScenario(
      ToToml(s), (fs::path(testing::SourceDir()) / "scenarios/manipulators.toml").string());
  EXPECT_EQ(ToToml(back), ToToml(s));
  ASSERT_EQ(back.controllers.size(), s.controllers.size());
  int references = 0;
  for (size_t i = 0; i < s.simulations.size(); ++i) {
    EXPECT_EQ(back.simulations[i].reference.has_value(), s.simulations[i].reference.has_value());
    references += s.simulations[i].reference ? 1 : 0;
  }
  EXPECT_GT(references, 0);
  try {
    ParseScenario("[[controller]]\nname = \"k\"\ntype = \"passivity\"\nlambda = 1\nKd = 1\n",
                  "plant.toml");
    ADD_FAILURE() << "a tracking kind accepted on the 2-link [plant]";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("designed on a [robot]'s chain"), std::string::npos)
        << e.what();
  }
}

// A file that gives one joint an effort and not the other: its runs clip the one and leave the
// other free (as the file says), and an MPC, whose QP bounds every torque or none, is refused
// naming the joint; a file that gives none plans without limits, as its runs run.
TEST(RobotScenarioTest, AJointWithoutAnEffortRunsFreeAndAnMpcIsRefused) {
  const fs::path dir = testing::MakeTempDir("mpc_efforts");
  std::ifstream in(fs::path(testing::SourceDir()) / "scenarios/arms/thesis_arm.urdf");
  const std::string urdf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string elbow = "<limit effort=\"15\" velocity=\"10\"/>";
  const std::string shoulder = "<limit effort=\"80\" velocity=\"10\"/>";
  ASSERT_NE(urdf.find(elbow), std::string::npos);
  ASSERT_NE(urdf.find(shoulder), std::string::npos);
  std::string one = urdf;
  one.replace(one.find(elbow), elbow.size(), "");
  std::string none = one;
  none.replace(none.find(shoulder), shoulder.size(), "");
  std::ofstream(dir / "one.urdf") << one;
  std::ofstream(dir / "none.urdf") << none;
  const auto scenario = [&](const char* file) {
    return fmt::format(
        "[robot]\nurdf = \"{}\"\n[[controller]]\nname = \"m\"\ntype = \"mpc\"\nat = [0, "
        "0]\nsample_time = 0.01\nhorizon = 10\nQ = [1, 1, 1, 1]\nR = [1, 1]\n",
        (dir / file).string());
  };
  const std::string source = (dir / "s.toml").string();
  const Scenario run =
      ParseScenario(fmt::format("[robot]\nurdf = \"{}\"\n[[simulation]]\nname = \"r\"\n",
                                (dir / "one.urdf").string()),
                    source);
  EXPECT_EQ(*run.simulations[0].joint_torque_limit,
            Eigen::Vector2d(80, std::numeric_limits<double>::infinity()));
  EXPECT_EQ(*run.robot->efforts(), *run.simulations[0].joint_torque_limit);
  try {
    ParseScenario(scenario("one.urdf"), source);
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "controller[1].type: \"mpc\" plans within the robot file's efforts, and its "
                  "joint 2 ('joint2') has none (1 of 2 joints without one)"),
              std::string::npos)
        << e.what();
  }
  const Scenario s = ParseScenario(scenario("none.urdf"), source);
  const auto& mpc = std::get<MpcSpec>(s.controllers[0].kind);
  EXPECT_FALSE(mpc.torque_limit.has_value());
}

// reference = { type = "csv" }: a file beside the scenario, read and fitted, printed back by its
// full path; every bad file is refused on one line naming the key, the file, its line and column.
TEST(RobotScenarioTest, ACsvReferenceIsReadBesideTheScenarioAndEveryBadFileRefused) {
  const fs::path dir = testing::MakeTempDir("csv_reference");
  const std::string scenario = (dir / "s.toml").string();
  const std::string arm = fs::path(testing::SourceDir()) / "scenarios/arms/planar3.urdf";
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
  };
  const auto text = [&](const std::string& file) {
    return fmt::format(
        "[robot]\nurdf = \"{}\"\n{}[[simulation]]\nname = \"r\"\ncontroller = "
        "\"k\"\nreference = {{ type = \"csv\", file = \"{}\" }}\n",
        arm, kLqr3, file);
  };
  const auto refusal = [&](const std::string& toml) {
    try {
      ParseScenario(toml, scenario);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  write("wave.csv", "t,q1,q2,q3,u1\n0,0,0,0,9\n0.5,0.1,0.2,0.3,9\n1,0.2,0.1,0,9\n2,0,0,0,9\n");
  // A byte-order mark before the header (a spreadsheet's export) is not part of the name t.
  write("bom.csv", "\xEF\xBB\xBFt,q1,q2,q3\n0,0,0,0\n1,0.1,0,0\n");
  EXPECT_EQ(refusal(text("bom.csv")), "accepted");
  const Scenario s = ParseScenario(text("wave.csv"), scenario);
  const auto& r = std::get<control::SplineReference>(*s.simulations[0].reference);
  EXPECT_EQ(r.knots.size(), 4);
  EXPECT_NEAR(control::DesiredAt(*s.simulations[0].reference, 0.5).q(2), 0.3, 1e-14);
  // Printed by its full path, read back from anywhere to the same spline.
  const Scenario back = ParseScenario(ToToml(s), "/elsewhere/s.toml");
  EXPECT_EQ(std::get<control::SplineReference>(*back.simulations[0].reference).coefficients,
            r.coefficients);
  EXPECT_EQ(ToToml(back), ToToml(s));

  const std::vector<std::pair<std::string, std::string>> files = {
      {"t,q1,q2\n0,0,0\n1,0,0\n", "bad.csv:1: missing column 'q3'"},
      {"t,q1,q2,q3,q1\n0,0,0,0,0\n1,0,0,0,0\n", "bad.csv:1: column 5: 'q1' appears twice"},
      {"t,q1,q2,q3,dq1\n0,0,0,0,0\n1,0,0,0,0\n", "give every dq1..dq3, or none"},
      {"t,q1,q2,q3,ddq1,ddq2,ddq3\n0,0,0,0,0,0,0\n1,0,0,0,0,0,0\n",
       "accelerations ddq need the velocities dq"},
      {"t,q1,q2,q3\n0,0,0,0\n", "1 samples: a reference has 2 to"},
      {"t,q1,q2,q3\n0,0,0,0\n0,0,0,0\n", "bad.csv:3: column t: 0 does not increase"},
      {"t,q1,q2,q3\n0,0,0,0\n1,x,0,0\n", "bad.csv:3: column q1: 'x' is not a number"},
      {"t,q1,q2,q3\n0,0,0,0\n1,nan,0,0\n", "bad.csv:3: column q1: nan is not finite"},
      {"t,q1,q2,q3\n0,0,0,0\n1,0,0\n", "bad.csv:3: 3 fields where the header has 4"},
      {"t,,q1,q2,q3\n", "bad.csv:1: column 2: a column without a name"},
      {"", "bad.csv: empty"},
      {"t,q1,q2,q3\n0,0,0,0\n1e-300,1,0,0\n2e-300,0,0,0\n", "not finite in doubles"},
      // Found by fuzz.motion_csv: finite samples whose spline overflows between them.
      {"t,q1,q2,q3\n0,-0.7e300,0,0\n0.001,-0.7,0,0\n0.002,-0.7,0,0\n",
       "bad.csv:2: column q1: -7e+299 is beyond +-1e+09"},
      {"t,q1,q2,q3\n0,0,0,0\n0.001,1,0,0\n0.002,0,0,0\n", "beyond 1e+06"},
      {"t,q1,q2,q3\n0,0,0,0\n1,0,2000,0\n", "bad.csv:3: joint 2's desired angle 2000 is beyond"},
      {"t,q1,q2,q3\n0,0,0,0\n1,1e400,0,0\n", "bad.csv:3: column q1: 1e400 is beyond the range"},
      // Spacings 160 orders of magnitude apart: the not-a-knot system is singular in doubles.
      {"t,q1,q2,q3\n0,0.5,0,0\n1e-165,-0.3,0,0\n1.0000000000000001e-165,-0.3,0,0\n1e-6,-1,0,0\n",
       "not finite in doubles"},
  };
  for (const auto& [csv, expected] : files) {
    write("bad.csv", csv);
    const std::string why = refusal(text("bad.csv"));
    EXPECT_NE(why.find("simulation[1].reference.file: "), std::string::npos) << csv << "->" << why;
    EXPECT_NE(why.find(expected), std::string::npos) << csv << "\n-> " << why;
    EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  }
  fs::create_directory(dir / "folder.csv");
  for (const auto& [file, expected] : std::vector<std::pair<std::string, std::string>>{
           {"missing.csv", "cannot be read (No such file"},
           {"folder.csv", "not a regular file"},
           {"", "required for a \"csv\" reference"}}) {
    const std::string why = refusal(text(file));
    EXPECT_NE(why.find(expected), std::string::npos) << file << " -> " << why;
  }
  // RobotRefusal reads as scenarios/robot.toml: the file is looked for beside the scenario.
  EXPECT_NE(RobotRefusal(text("wave.csv")).find("scenarios/wave.csv: cannot be read"),
            std::string::npos);
  fs::remove_all(dir);
}

// A sliding-mode law without eta derives it from [uncertainty] over a stated region: the keys
// are read, printed back and refused where they make no sense.
TEST(RobotScenarioTest, ASlidingModeEtaFromTheUncertaintyTableHasItsRegion) {
  const std::string smc =
      "[[controller]]\nname = \"smc\"\ntype = \"sliding-mode\"\nlambda = 5\nboundary_layer = "
      "0.05\n";
  const std::string uncertainty = "[uncertainty]\nlink1.mass = { rel = 0.2 }\n";
  const Scenario s =
      ParseScenario(Planar3(smc + "acceleration = [10, 20, 30]\n" + uncertainty), kSource);
  const auto& spec = std::get<SlidingModeSpec>(s.controllers[0].kind);
  ASSERT_TRUE(spec.derived_eta);
  EXPECT_EQ(spec.derived_eta->speed, Eigen::Vector3d(3, 4, 5));  // the file's velocity limits
  EXPECT_EQ(spec.derived_eta->acceleration, Eigen::Vector3d(10, 20, 30));
  const Scenario back = ParseScenario(ToToml(s), kSource);
  EXPECT_EQ(ToToml(back), ToToml(s));
  EXPECT_EQ(std::get<SlidingModeSpec>(back.controllers[0].kind).derived_eta->speed,
            spec.derived_eta->speed);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {Planar3(smc + "acceleration = 10\n"),
       "eta: controller 'smc': required without an [uncertainty] table"},
      {Planar3(smc + uncertainty), "controller[1].acceleration: required without eta"},
      {Planar3(smc + "eta = 4\nspeed = 2\n"),
       "controller[1].speed: not used by a sliding-mode law with a given eta"},
      {Planar3(smc + "acceleration = -1\n" + uncertainty),
       "controller[1].acceleration: entry 1 must be in [0, "},
  };
  for (const auto& [text, expected] : cases) {
    const std::string why = RobotRefusal(text);
    EXPECT_NE(why.find(expected), std::string::npos) << text << "\n-> " << why;
    EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  }
}

// A continuous observer runs in every loop of a robot: continuous, under a digital controller
// and in MuJoCo (on the held readings); a discrete observer design is not made on a robot yet.
TEST(RobotScenarioTest, AnObserverRunsInEveryLoop) {
  const std::string observer =
      "[[observer]]\nname = \"o\"\ntype = \"place\"\npoles = [-10, -11, -12, -13, -14, -15]\n";
  const std::string run = std::string(kLqr3) + observer +
                          "[[simulation]]\nname = \"r\"\ncontroller = \"k\"\nobserver = \"o\"\n";
  EXPECT_EQ(RobotRefusal(Planar3(run)), "accepted");
  EXPECT_EQ(RobotRefusal(Planar3(run + "sample_time = 1e-3\n")), "accepted");
  EXPECT_EQ(RobotRefusal(Planar3(run + "plant = \"mujoco\"\nsample_time = 1e-3\n")), "accepted");
  const std::string discrete = std::string(kLqr3) + observer + "sample_time = 1e-3\n";
  EXPECT_NE(RobotRefusal(Planar3(discrete)).find("observer[1].sample_time"), std::string::npos)
      << RobotRefusal(Planar3(discrete));
}

TEST(RobotScenarioTest, StudiesOfTheTwoLinkArmOnlyRefuseARobot) {
  const Scenario s = ParseScenario(Planar3(kLqr3), kSource);
  try {
    RequireTwoLinkArm(s, "regions of attraction");
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("regions of attraction: made for the 2-link [plant] "
                                         "only for now"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(RequireTwoLinkArm(ThesisScenario(), "regions of attraction"));
}

}  // namespace
}  // namespace armctl::scenario
