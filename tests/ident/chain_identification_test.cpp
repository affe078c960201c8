// Identification from measured motion on any serial arm (issue 37): the motion files of the
// planar 3-link arm, their torques from its inverse dynamics (the recursive Newton-Euler
// algorithm, not the regressor the fit uses) with noise, identified through the Savitzky-Golay
// differentiator as armctl identify does. The estimate must hold the true base parameters
// within its stated uncertainty and reproduce the torques of a motion it was not fitted to; on
// the thesis arm the chain's base set and the hand-derived seven fit the same torques.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "armctl/ident/chain_base_parameters.hpp"
#include "armctl/ident/identification.hpp"
#include "armctl/model/urdf.hpp"
#include "support/random_chain.hpp"
#include "support/test_support.hpp"

namespace armctl::ident {
namespace {

// q_j(t) = c_j + sum_k a_jk sin(w_k t + phi_jk) for each joint, sampled at 1 kHz for `seconds`,
// the torques the arm's inverse dynamics gives plus N(0, noise) per sample.
MotionData Motion(model::ChainDynamics& dynamics, double seconds, unsigned seed, double noise,
                  bool velocities) {
  const int n = dynamics.dof();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * M_PI), amplitude(0.2, 0.5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double w[] = {0.9, 2.1, 3.7};
  Eigen::MatrixXd a(n, 3), phi(n, 3);
  for (int j = 0; j < n; ++j) {
    for (int k = 0; k < 3; ++k) {
      a(j, k) = amplitude(rng) / (1.0 + k);
      phi(j, k) = phase(rng);
    }
  }
  const double T = 1e-3;
  const long samples = static_cast<long>(seconds / T) + 1;
  MotionData d;
  d.source = "motion.csv";
  d.t.resize(samples);
  d.q.resize(samples, n);
  d.u.resize(samples, n);
  if (velocities) d.qd = Eigen::MatrixXd(samples, n);
  Eigen::VectorXd q(n), qd(n), qdd(n), tau;
  for (long s = 0; s < samples; ++s) {
    const double t = T * static_cast<double>(s);
    for (int j = 0; j < n; ++j) {
      q(j) = 0.1 * j;
      qd(j) = qdd(j) = 0.0;
      for (int k = 0; k < 3; ++k) {
        q(j) += a(j, k) * std::sin(w[k] * t + phi(j, k));
        qd(j) += a(j, k) * w[k] * std::cos(w[k] * t + phi(j, k));
        qdd(j) -= a(j, k) * w[k] * w[k] * std::sin(w[k] * t + phi(j, k));
      }
    }
    dynamics.InverseDynamics(q, qd, qdd, tau);
    d.t(s) = t;
    d.q.row(s) = q.transpose();
    if (velocities) d.qd->row(s) = qd.transpose();
    for (int j = 0; j < n; ++j) d.u(s, j) = tau(j) + noise * gauss(rng);
  }
  return d;
}

TEST(ChainIdentificationTest, APlanarArmsBaseParametersFromNoisyMotion) {
  const model::SerialChain chain = model::LoadUrdf(testing::ArmFile("planar3.urdf"));
  model::ChainDynamics dynamics(chain);
  const ChainBaseParameters base = FindBaseParameters(dynamics);
  const RegressorModel model = ChainRegressorModel(dynamics, base);
  const Eigen::VectorXd truth = base.Of(model::ChainDynamicParameters(chain));
  // Two files of 20 s with 0.05 N m of torque noise, angles only.
  const std::vector<MotionData> data = {Motion(dynamics, 20.0, 1, 0.05, false),
                                        Motion(dynamics, 20.0, 2, 0.05, false)};
  const Identification id = IdentifyBase(data, model, {});
  ASSERT_EQ(id.value.size(), base.rank);
  EXPECT_EQ(id.names, base.names);
  EXPECT_EQ(id.residual_rms.size(), 3);
  EXPECT_FALSE(id.arm.has_value());  // a base set alone
  for (int i = 0; i < base.rank; ++i) {
    SCOPED_TRACE(base.names[static_cast<size_t>(i)]);
    ASSERT_TRUE(std::isfinite(id.std(i)) && id.std(i) > 0.0);
    // Within 4 standard deviations (the differentiator's bias included), every parameter.
    EXPECT_LT(std::abs(id.value(i) - truth(i)), 4.0 * id.std(i) + 1e-6 * std::abs(truth(i)));
  }
  // The torque residual is the noise (0.05 N m), not a misfit.
  for (int j = 0; j < 3; ++j) EXPECT_LT(id.residual_rms(j), 0.08) << j;
  // States it was not fitted to: the torques the estimate predicts against the true ones.
  std::mt19937 rng(9);
  Eigen::MatrixXd Y;
  Eigen::VectorXd tau;
  double worst = 0.0, largest = 0.0;
  for (int s = 0; s < 200; ++s) {
    const Eigen::VectorXd q = testing::RandomVector(rng, 3, 0.8),
                          qd = testing::RandomVector(rng, 3, 1.0),
                          qdd = testing::RandomVector(rng, 3, 3.0);
    model.regressor(q, qd, qdd, Y);
    dynamics.InverseDynamics(q, qd, qdd, tau);
    worst = std::max(worst, (Y * id.value - tau).cwiseAbs().maxCoeff());
    largest = std::max(largest, tau.cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 0.01 * largest) << worst << " of " << largest;
}

TEST(ChainIdentificationTest, OnTheThesisArmTheChainsBaseSetFitsTheHandDerivedOnesTorques) {
  const model::SerialChain chain = model::LoadUrdf(testing::ArmFile("thesis_arm.urdf"));
  model::ChainDynamics dynamics(chain);
  const ChainBaseParameters base = FindBaseParameters(dynamics);
  const std::vector<MotionData> data = {Motion(dynamics, 10.0, 3, 0.02, true)};
  IdentifyOptions options;
  options.half_window = 20;
  const Identification chain_fit = IdentifyBase(data, ChainRegressorModel(dynamics, base), options);
  const Identification hand_fit = Identify(data, model::ArmParameters{}, options);
  // Eight columns spanning the seven's space and one more (the second link's centre off its
  // line): both estimates give the arm's torques, and each other's, at states not fitted to.
  const RegressorModel chain_model = ChainRegressorModel(dynamics, base);
  const RegressorModel hand_model = TwoLinkRegressorModel();
  std::mt19937 rng(4);
  Eigen::MatrixXd Yc, Yh;
  Eigen::VectorXd tau;
  double worst_chain = 0.0, worst_hand = 0.0, apart = 0.0, largest = 0.0;
  for (int s = 0; s < 100; ++s) {
    const Eigen::VectorXd q = testing::RandomVector(rng, 2, 0.8),
                          qd = testing::RandomVector(rng, 2, 1.0),
                          qdd = testing::RandomVector(rng, 2, 3.0);
    chain_model.regressor(q, qd, qdd, Yc);
    hand_model.regressor(q, qd, qdd, Yh);
    dynamics.InverseDynamics(q, qd, qdd, tau);
    worst_chain = std::max(worst_chain, (Yc * chain_fit.value - tau).cwiseAbs().maxCoeff());
    worst_hand = std::max(worst_hand, (Yh * hand_fit.value - tau).cwiseAbs().maxCoeff());
    apart = std::max(apart, (Yc * chain_fit.value - Yh * hand_fit.value).cwiseAbs().maxCoeff());
    largest = std::max(largest, tau.cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_chain, 2e-3 * largest);
  EXPECT_LT(worst_hand, 2e-3 * largest);
  EXPECT_LT(apart, 2e-3 * largest);
  ASSERT_EQ(chain_fit.residual_rms.size(), 2);
  // A file of another arm's joints is refused naming the file.
  model::ChainDynamics planar(model::LoadUrdf(testing::ArmFile("planar3.urdf")));
  const ChainBaseParameters planar_base = FindBaseParameters(planar);
  EXPECT_THROW(IdentifyBase(data, ChainRegressorModel(planar, planar_base), options), DataError);
}

// A motion file of n joints: t, q1..qn, u1..un and all or none of dq1..dqn.
TEST(ChainIdentificationTest, MotionFilesOfNJoints) {
  std::string text = "t,q1,q2,q3,u1,u2,u3,extra\n";
  for (int k = 0; k < 60; ++k) text += fmt::format("{},{},0,0,1,2,3,9\n", 0.01 * k, 0.001 * k);
  const MotionData d = ParseMotionCsv(text, "m.csv", 3);
  EXPECT_EQ(d.q.cols(), 3);
  EXPECT_EQ(d.u(5, 2), 3.0);
  EXPECT_FALSE(d.qd.has_value());
  EXPECT_EQ(d.ignored_columns, std::vector<std::string>{"extra"});
  try {
    ParseMotionCsv(text, "m.csv", 4);
    ADD_FAILURE() << "three joints read as four";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("missing column 'q4' (the header needs t,q1..q4,u1..u4"),
              std::string::npos)
        << e.what();
  }
  std::string partial = "t,q1,q2,q3,u1,u2,u3,dq1\n";
  for (int k = 0; k < 60; ++k) partial += fmt::format("{},0,0,0,1,2,3,0\n", 0.01 * k);
  EXPECT_THROW(ParseMotionCsv(partial, "m.csv", 3), DataError);
}

}  // namespace
}  // namespace armctl::ident
