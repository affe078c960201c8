// Identification from measured motion on any serial arm (issue 37): the motion files of the
// planar 3-link arm, their torques from its inverse dynamics (the recursive Newton-Euler
// algorithm, not the regressor the fit uses) with noise, identified through the Savitzky-Golay
// differentiator as armctl identify does. The estimate must hold the true base parameters
// within its stated uncertainty and reproduce the torques of a motion it was not fitted to; on
// the thesis arm the chain's base set and the hand-derived seven fit the same torques. An
// excitation designed for the planar arm stays within its file's limits, its torques realise its
// accelerations (the forward dynamics, a Cholesky of M, against the RNEA that wrote them), its
// condition number is an SVD's, and following it identifies the arm.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>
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

// The rows of an ExcitationCsv of n joints, its header checked.
Eigen::MatrixXd ExcitationRows(const std::string& csv, int n) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, ExcitationCsvHeader(n));
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) row.push_back(std::stod(field));
    EXPECT_EQ(row.size(), static_cast<size_t>(1 + 4 * n));
    rows.push_back(row);
  }
  Eigen::MatrixXd out(static_cast<long>(rows.size()), 1 + 4 * n);
  for (size_t i = 0; i < rows.size(); ++i) {
    for (int c = 0; c < 1 + 4 * n; ++c)
      out(static_cast<long>(i), c) = rows[i][static_cast<size_t>(c)];
  }
  return out;
}

TEST(ChainIdentificationTest, AnExcitationOfThePlanarArmStaysInItsLimitsAndIdentifiesIt) {
  const model::SerialChain chain = model::LoadUrdf(testing::ArmFile("planar3.urdf"));
  const int n = 3;
  model::ChainDynamics dynamics(chain);
  const ChainBaseParameters base = FindBaseParameters(dynamics);
  const ExcitationModel model = ChainExcitationModel(dynamics, base);
  Eigen::VectorXd efforts(n);
  for (int j = 0; j < n; ++j) efforts(j) = *chain.joints[static_cast<size_t>(j)].limits.effort;
  ExcitationLimits limits = ChainExcitationLimits(chain, efforts);
  limits.u_max(1) = 10.0;  // binding: the elbow's motor at a quarter of its effort
  ExcitationOptions options;
  options.duration = 10.0;
  options.harmonics = 4;
  options.starts = 1;
  options.evaluations = 300;
  const Excitation e = DesignExcitation(model, limits, options);
  const Eigen::MatrixXd rows = ExcitationRows(ExcitationCsv(e, model), n);
  ASSERT_EQ(rows.rows(), 10001);
  const auto col = [&](int block, int j) { return rows.col(1 + block * n + j); };
  // At rest at the start, back there at the end of the period.
  EXPECT_LT(rows.row(0).segment(1 + n, 2 * n).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(
      (rows.row(0).segment(1, n) - rows.row(rows.rows() - 1).segment(1, n)).cwiseAbs().maxCoeff(),
      1e-9);
  double used_torque = 0.0;
  for (int j = 0; j < n; ++j) {
    SCOPED_TRACE(j + 1);
    EXPECT_GE(col(0, j).minCoeff(), limits.q_min(j) - 1e-12);
    EXPECT_LE(col(0, j).maxCoeff(), limits.q_max(j) + 1e-12);
    EXPECT_LE(col(1, j).cwiseAbs().maxCoeff(), limits.qd_max(j) * (1.0 + 1e-12));
    EXPECT_LE(col(3, j).cwiseAbs().maxCoeff(), limits.u_max(j) * (1.0 + 1e-12));
    EXPECT_GT(col(0, j).maxCoeff() - col(0, j).minCoeff(), 0.1);  // every joint moves
    used_torque = std::max(used_torque, col(3, j).cwiseAbs().maxCoeff() / limits.u_max(j));
    EXPECT_NEAR(e.u_peak(j), col(3, j).cwiseAbs().maxCoeff(), 1e-9 * limits.u_max(j));
  }
  // Some limit binds: the torque bisection, a range or a speed.
  EXPECT_GT(used_torque, 0.5);
  // The written torques realise the written accelerations on the arm.
  Eigen::VectorXd q(n), qd(n), qdd(n), u(n), a;
  Eigen::MatrixXd stacked(n * rows.rows(), base.rank), Y;
  for (long i = 0; i < rows.rows(); ++i) {
    for (int j = 0; j < n; ++j)
      q(j) = col(0, j)(i), qd(j) = col(1, j)(i), qdd(j) = col(2, j)(i), u(j) = col(3, j)(i);
    dynamics.ForwardDynamics(q, qd, u, a);
    ASSERT_LT((a - qdd).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + qdd.cwiseAbs().maxCoeff())) << i;
    model.regressor.regressor(q, qd, qdd, Y);
    stacked.middleRows(n * i, n) = Y;
  }
  // The condition number reported is the scaled stacked regressor's, by an SVD.
  const Eigen::RowVectorXd norms = stacked.colwise().norm();
  const Eigen::VectorXd sv =
      Eigen::JacobiSVD<Eigen::MatrixXd>(stacked * norms.cwiseInverse().asDiagonal())
          .singularValues();
  EXPECT_NEAR(e.condition_number, sv(0) / sv(sv.size() - 1), 1e-6 * e.condition_number);
  // Following it (the angles and the torques measured with 0.05 N m of noise) identifies the arm.
  std::mt19937 rng(5);
  std::normal_distribution<double> gauss(0.0, 0.05);
  MotionData d;
  d.source = "excitation.csv";
  d.t = rows.col(0);
  d.q = rows.middleCols(1, n);
  d.u = rows.middleCols(1 + 3 * n, n);
  for (long i = 0; i < d.u.size(); ++i) d.u.data()[i] += gauss(rng);
  const Identification id = IdentifyBase({d}, model.regressor, {});
  const Eigen::VectorXd truth = base.Of(model::ChainDynamicParameters(chain));
  ASSERT_EQ(id.value.size(), base.rank);
  for (int i = 0; i < base.rank; ++i) {
    SCOPED_TRACE(base.names[static_cast<size_t>(i)]);
    EXPECT_LT(std::abs(id.value(i) - truth(i)), 4.0 * id.std(i) + 1e-6 * std::abs(truth(i)));
  }
  // Limits of another arm's joints, or a motor that cannot hold the arm, are refused by name.
  EXPECT_THROW(DesignExcitation(model, ExcitationLimits{}, options), std::invalid_argument);
  ExcitationLimits weak = limits;
  weak.q_min(1) = 0.5;
  weak.q_max(1) = 1.0;
  weak.u_max(1) = 1.0;
  try {
    DesignExcitation(model, weak, options);
    ADD_FAILURE() << "a motor too weak to hold the arm";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("at joint 2"), std::string::npos) << error.what();
  }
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
