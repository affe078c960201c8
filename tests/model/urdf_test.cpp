// Arms from URDF against independent references: the thesis arm's closed form, the Panda's
// data-sheet zero pose, a fixed joint's merged link against the same link moved by a joint held
// at zero, and one refusal per kind of bad file, each naming its element and reason.

#include "armctl/model/urdf.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "armctl/linear/linearization.hpp"
#include "armctl/model/arm_dynamics.hpp"
#include "armctl/model/chain_dynamics.hpp"
#include "support/random_chain.hpp"
#include "support/test_support.hpp"

namespace armctl::model {
namespace {

using testing::RandomVector;
using testing::RelativeError;

using testing::ArmFile;

// The thesis arm, read from its URDF, is the closed-form model of Table 2.2 to rounding: M, the
// Christoffel C, G, forward dynamics and the linearisation about held configurations.
TEST(UrdfTest, ThesisArmFileIsTheClosedFormModel) {
  SerialChain chain = LoadUrdf(ArmFile("thesis_arm.urdf"));
  ASSERT_EQ(chain.dof(), 2);
  chain.gravity = Eigen::Vector3d(0.0, 0.0, -ArmParameters{}.g);
  const ArmParameters p;
  EXPECT_EQ(chain.joints[0].limits.effort, 80.0);
  EXPECT_EQ(chain.joints[1].limits.effort, 15.0);
  EXPECT_EQ(chain.joints[1].damping, p.d2);
  ChainDynamics dyn(chain);
  std::mt19937 rng(23);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = RandomVector(rng, 2, 3.2), qd = RandomVector(rng, 2, 8.0),
                          tau = RandomVector(rng, 2, 50.0);
    const Eigen::Vector2d q2 = q, qd2 = qd;
    Eigen::MatrixXd M, C;
    dyn.MassMatrix(q, M);
    dyn.CoriolisMatrix(q, qd, C);
    EXPECT_LT(RelativeError(M, MassMatrix(p, q2)), 1e-12) << trial;
    EXPECT_LT(RelativeError(C, ChristoffelCoriolisMatrix(p, q2, qd2)), 1e-12) << trial;
    EXPECT_LT(RelativeError(GravityTorques(chain, q), GravityVector(p, q2)), 1e-12) << trial;
    Eigen::VectorXd qdd;
    dyn.ForwardDynamics(q, qd, tau, qdd);
    Vector4d x;
    x << q2, qd2;
    EXPECT_LT(RelativeError(qdd, ForwardDynamics(p, x, tau.head<2>()).tail<2>()), 1e-12);
    // Held at q by u0 = G(q): A = [0 I; dqdd/dq dqdd/dqd], B = [0; M^-1].
    const Eigen::VectorXd u0 = GravityTorques(chain, q);
    ForwardDynamicsJacobians d;
    dyn.ForwardDynamicsDerivatives(q, Eigen::VectorXd::Zero(2), u0, qdd, d);
    const linear::ArmLinearization lin = linear::LinearizeAtConfiguration(p, q2);
    EXPECT_LT(RelativeError(d.dqdd_dq, lin.sys.A.bottomLeftCorner(2, 2)), 1e-12) << trial;
    EXPECT_LT(RelativeError(d.dqdd_dqd, lin.sys.A.bottomRightCorner(2, 2)), 1e-12) << trial;
    EXPECT_LT(RelativeError(d.dqdd_dtau, lin.sys.B.bottomRows(2)), 1e-12) << trial;
  }
}

// The data sheet's zero pose puts the flange at (0.088, 0, 0.926) m: 0.333 + 0.316 + 0.384 -
// 0.107 high, a7 = 0.088 out.
TEST(UrdfTest, PandaFileHasTheDataSheetsKinematicsAndLimits) {
  const SerialChain chain = LoadUrdf(ArmFile("panda.urdf"));
  ASSERT_EQ(chain.dof(), 7);
  EXPECT_EQ(chain.name, "panda");
  EXPECT_EQ(chain.joints[3].name, "panda_joint4");
  EXPECT_EQ(chain.joints[3].link, "panda_link4");
  EXPECT_EQ(chain.joints[3].limits.upper, -0.0698);
  EXPECT_EQ(chain.joints[4].limits.effort, 12.0);
  EXPECT_EQ(chain.joints[6].limits.velocity, 2.61);
  EXPECT_NEAR(chain.joints[0].inertia.mass, 4.970684, 1e-15);
  const ChainPoses poses = ForwardKinematics(chain, Eigen::VectorXd::Zero(7));
  const Eigen::Vector3d flange = poses.origin[6] + poses.rotation[6] * Eigen::Vector3d(0, 0, 0.107);
  EXPECT_LT((flange - Eigen::Vector3d(0.088, 0.0, 0.926)).norm(), 1e-12) << flange.transpose();
  // The flange points down at the zero pose.
  EXPECT_LT((poses.rotation[6].col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
}

// A three-link planar arm: its motion stays in the (y, z) plane.
TEST(UrdfTest, PlanarThreeLinkFileMovesInItsPlane) {
  const SerialChain chain = LoadUrdf(ArmFile("planar3.urdf"));
  ASSERT_EQ(chain.dof(), 3);
  std::mt19937 rng(29);
  const ChainPoses poses = ForwardKinematics(chain, RandomVector(rng, 3, 3.0));
  for (const Eigen::Vector3d& o : poses.origin) EXPECT_NEAR(o.x(), 0.0, 1e-15);
  // Stretched horizontally, joint 1 holds the arm's whole moment (the file's comment: 48.2 N m).
  Eigen::VectorXd q = Eigen::VectorXd::Zero(3);
  q(0) = M_PI / 2;
  EXPECT_NEAR(std::abs(GravityTorques(chain, q)(0)), 9.81 * (8 * 0.18 + 4 * 0.55 + 1.5 * 0.85),
              1e-12);
}

// A URDF arm of three moving joints, the third's axis and placement general.
std::string ThreeJointArm(const std::string& third_joint_type) {
  return fmt::format(R"(<robot name="r">
  <link name="base"/>
  <joint name="a" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3" rpy="0.1 0.2 0.3"/><axis xyz="0 0 1"/>
    <limit effort="10" velocity="1" lower="-2" upper="2"/></joint>
  <link name="l1"><inertial><origin xyz="0.01 0.02 0.1" rpy="0.3 0 0.2"/><mass value="2"/>
    <inertia ixx="0.02" iyy="0.03" izz="0.04" ixy="0.001" ixz="0" iyz="0.002"/></inertial></link>
  <joint name="b" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.1 0 0.3" rpy="-0.4 0.1 0"/><axis xyz="0 1 1"/>
    <limit effort="10" velocity="1" lower="-2" upper="2"/></joint>
  <link name="l2"><inertial><origin xyz="0 0.05 0.1"/><mass value="1.5"/>
    <inertia ixx="0.01" iyy="0.012" izz="0.015" ixy="0" ixz="0.001" iyz="0"/></inertial></link>
  <joint name="c" type="{}"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.05 0.1 0.2" rpy="0.5 -0.3 0.7"/><axis xyz="1 0 0"/>
    <limit effort="10" velocity="1" lower="-2" upper="2"/></joint>
  <link name="l3"><inertial><origin xyz="0.03 -0.02 0.08" rpy="0.2 0.4 -0.1"/><mass value="0.8"/>
    <inertia ixx="0.004" iyy="0.005" izz="0.006" ixy="0.0005" ixz="0" iyz="0"/></inertial></link>
</robot>)",
                     third_joint_type);
}

// A link on a fixed joint merges into its parent: the arm with joint c fixed has the dynamics of
// the arm with c revolute and held at 0 (M's upper block, and the torques of joints a and b).
TEST(UrdfTest, AFixedJointsLinkMergesIntoItsParent) {
  const SerialChain fixed = ParseUrdf(ThreeJointArm("fixed"));
  const SerialChain moving = ParseUrdf(ThreeJointArm("revolute"));
  ASSERT_EQ(fixed.dof(), 2);
  ASSERT_EQ(moving.dof(), 3);
  std::mt19937 rng(31);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = RandomVector(rng, 2, 2.0), qd = RandomVector(rng, 2, 2.0),
                          qdd = RandomVector(rng, 2, 2.0);
    Eigen::VectorXd q3 = Eigen::VectorXd::Zero(3), qd3 = q3, qdd3 = q3;
    q3.head(2) = q, qd3.head(2) = qd, qdd3.head(2) = qdd;
    EXPECT_LT(RelativeError(MassMatrix(fixed, q), MassMatrix(moving, q3).topLeftCorner(2, 2)),
              1e-13);
    EXPECT_LT(RelativeError(InverseDynamics(fixed, q, qd, qdd),
                            InverseDynamics(moving, q3, qd3, qdd3).head(2)),
              1e-13);
  }
}

// One bad file per refusal: the message names the element and the reason.
struct BadUrdf {
  const char* what;
  std::string xml;
  std::vector<const char*> message;  // substrings the message must hold
};

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

TEST(UrdfTest, BadFilesAreRefusedNamingTheElementAndReason) {
  const std::string arm = ThreeJointArm("revolute");
  const std::string branch =
      Replace(arm, "</robot>", R"(<joint name="d" type="revolute"><parent link="l1"/>
    <child link="l4"/><axis xyz="1 0 0"/><limit effort="1" velocity="1"/></joint>
    <link name="l4"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0"
    iyz="0"/></inertial></link></robot>)");
  const std::vector<BadUrdf> cases = {
      {"not XML", "<robot", {"not a URDF", "urdfdom"}},
      {"branched", branch, {"link 'l1'", "branches", "'b'", "'d'", "serial"}},
      {"floating",
       Replace(arm, R"(name="b" type="revolute")", R"(name="b" type="floating")"),
       {"joint 'b'", "floating", "fixed base"}},
      {"planar",
       Replace(arm, R"(name="b" type="revolute")", R"(name="b" type="planar")"),
       {"joint 'b'", "planar"}},
      {"no inertial",
       Replace(arm, R"(<link name="l2"><inertial><origin xyz="0 0.05 0.1"/><mass value="1.5"/>
    <inertia ixx="0.01" iyy="0.012" izz="0.015" ixy="0" ixz="0.001" iyz="0"/></inertial></link>)",
               R"(<link name="l2"/>)"),
       {"link 'l2'", "joint 'b'", "<inertial>"}},
      {"zero mass",
       Replace(arm, R"(<mass value="1.5"/>)", R"(<mass value="0"/>)"),
       {"link 'l2'", "<mass value>", "> 0"}},
      {"not positive definite",
       Replace(arm, R"(ixx="0.01" iyy="0.012" izz="0.015")",
               R"(ixx="-0.01" iyy="0.012" izz="0.015")"),
       {"link 'l2'", "<inertia>", "positive definite"}},
      {"triangle inequality",
       Replace(arm, R"(ixx="0.01" iyy="0.012" izz="0.015")",
               R"(ixx="0.01" iyy="0.012" izz="0.05")"),
       {"link 'l2'", "<inertia>", "triangle inequality"}},
      {"zero axis",
       Replace(arm, R"(<axis xyz="0 1 1"/>)", R"(<axis xyz="0 0 0"/>)"),
       {"joint 'b'", "<axis xyz>", "zero length"}},
      {"unactuated",
       Replace(arm, R"(<origin xyz="0.1 0 0.3" rpy="-0.4 0.1 0"/><axis xyz="0 1 1"/>
    <limit effort="10")",
               R"(<origin xyz="0.1 0 0.3" rpy="-0.4 0.1 0"/><axis xyz="0 1 1"/>
    <limit effort="0")"),
       {"joint 'b'", "effort", "not actuated", "underactuated"}},
      {"mimic",
       Replace(arm, R"(<axis xyz="0 1 1"/>)", R"(<axis xyz="0 1 1"/><mimic joint="a"/>)"),
       {"joint 'b'", "<mimic>", "underactuated"}},
      {"negative damping",
       Replace(arm, R"(<axis xyz="0 1 1"/>)", R"(<axis xyz="0 1 1"/><dynamics damping="-1"/>)"),
       {"joint 'b'", "damping", ">= 0"}},
      {"travel",
       Replace(arm, R"(<axis xyz="0 1 1"/>
    <limit effort="10" velocity="1" lower="-2" upper="2"/>)",
               R"(<axis xyz="0 1 1"/>
    <limit effort="10" velocity="1" lower="2" upper="-2"/>)"),
       {"joint 'b'", "lower < upper"}},
      {"not finite",
       Replace(arm, R"(<origin xyz="0.1 0 0.3")", R"(<origin xyz="nan 0 0.3")"),
       {"not a URDF", "[nan]", "joint [b]"}},
      {"too heavy",
       Replace(arm, R"(<mass value="1.5"/>)", R"(<mass value="1e7"/>)"),
       {"link 'l2'", "joint 'b'", "[1e-6, 1e6] kg"}},
      {"far away",
       Replace(arm, R"(<origin xyz="0.1 0 0.3")", R"(<origin xyz="1e5 0 0.3")"),
       {"joint 'b'", "1e3 m"}},
      {"nothing moves", R"(<robot name="r"><link name="a"/></robot>)", {"no moving joint"}},
  };
  for (const BadUrdf& c : cases) {
    try {
      ParseUrdf(c.xml, "arm.urdf");
      ADD_FAILURE() << c.what << ": accepted";
    } catch (const std::invalid_argument& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.find('\n'), std::string::npos) << c.what << ": " << message;
      EXPECT_EQ(message.rfind("arm.urdf: ", 0), 0u) << c.what << ": " << message;
      for (const char* part : c.message) {
        EXPECT_NE(message.find(part), std::string::npos)
            << c.what << ": '" << part << "' not in: " << message;
      }
    }
  }
}

// The hostile files of tests/data/urdf (also the fuzzer's seeds): each is an arm whose
// algorithms give finite numbers, or a one-line refusal naming the file.
TEST(UrdfTest, HostileFilesLoadOrAreRefusedOnOneLine) {
  const auto dir = std::filesystem::path(armctl::testing::SourceDir()) / "tests" / "data" / "urdf";
  int files = 0, refused = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    ++files;
    try {
      ChainDynamics dyn(LoadUrdf(entry.path()));
      const Eigen::VectorXd q = Eigen::VectorXd::Constant(dyn.dof(), 0.4);
      Eigen::VectorXd qdd;
      dyn.ForwardDynamics(q, q, q, qdd);
      EXPECT_TRUE(qdd.allFinite()) << entry.path();
    } catch (const std::invalid_argument& e) {
      ++refused;
      const std::string message = e.what();
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      EXPECT_EQ(message.rfind(entry.path().string() + ": ", 0), 0u) << message;
    }
  }
  EXPECT_GE(files, 5);
  EXPECT_GE(refused, 4);
}

// What a review found: a file nested deeper than urdfdom's parser can recurse, names that are
// not UTF-8, a fixed chain long enough to show a quadratic walk.
TEST(UrdfTest, DeepFilesBadNamesAndLongFixedChainsAreHandled) {
  std::string deep = "<robot name=\"r\">";
  for (int i = 0; i < 60000; ++i) deep += "<a>";
  for (int i = 0; i < 60000; ++i) deep += "</a>";
  deep += "</robot>";
  EXPECT_THROW(
      {
        try {
          ParseUrdf(deep, "deep.urdf");
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("nested more than 100 deep"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  const std::string names =
      Replace(Replace(ThreeJointArm("revolute"), R"(name="b")", "name=\"b\x1b[31m\x7f\""),
              R"(<robot name="r">)", "<robot name=\"r\xc3\xa9\">");
  const SerialChain chain = ParseUrdf(names);
  EXPECT_EQ(chain.name, "r\xc3\xa9");
  EXPECT_EQ(chain.joints[1].name, "b?[31m?");
  // Bytes that are not UTF-8 text are refused before the XML parser reads them (TinyXML reads
  // past the end of a multi-byte character cut short): the fuzzer's finding, and a NUL.
  const std::string truncated = ThreeJointArm("revolute") + "<!-- \xea";
  const std::string latin1 = Replace(ThreeJointArm("revolute"), R"(name="b")", "name=\"b\xff\"");
  const std::string nul =
      Replace(ThreeJointArm("revolute"), R"(name="b")", std::string("name=\"b\0\"", 9));
  for (const std::string& text : {truncated, latin1, nul}) {
    try {
      ParseUrdf(text, "bytes.urdf");
      ADD_FAILURE() << "accepted bytes that are not text";
    } catch (const std::invalid_argument& e) {
      const std::string at = fmt::format("offset {} is not UTF-8 text",
                                         text.find_first_of(std::string("\xea\xff\0", 3)));
      EXPECT_NE(std::string(e.what()).find(at), std::string::npos) << e.what();
    }
  }
  // 20,000 fixed links, then one moving joint.
  std::string chain_text = "<robot name=\"r\"><link name=\"l0\"/>";
  for (int i = 1; i <= 20000; ++i) {
    chain_text += fmt::format(
        R"(<joint name="f{0}" type="fixed"><parent link="l{1}"/><child link="l{0}"/></joint><link name="l{0}"/>)",
        i, i - 1);
  }
  chain_text +=
      R"(<joint name="m" type="continuous"><parent link="l20000"/><child link="tip"/><axis xyz="0 0 1"/></joint>
    <link name="tip"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link></robot>)";
  EXPECT_EQ(ParseUrdf(chain_text).dof(), 1);
}

TEST(UrdfTest, AFileThatCannotBeReadIsRefused) {
  EXPECT_THROW(LoadUrdf("/nonexistent/arm.urdf"), std::invalid_argument);
  EXPECT_THROW(LoadUrdf(std::filesystem::temp_directory_path()), std::invalid_argument);
}

}  // namespace
}  // namespace armctl::model
