// The excitation trajectory against independent references: its limits checked at every
// written sample, its derivatives against finite differences of its angles, its feedforward
// torque against the forward dynamics, its condition number against an SVD of the stacked
// regressor, and the optimisation against the shapes it started from.

#include "armctl/ident/excitation.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <vector>

#include "armctl/ident/identification.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/model/arm_dynamics.hpp"
#include "armctl/model/base_parameters.hpp"

namespace armctl::ident {
namespace {

// The rows of ExcitationCsv as numbers.
std::vector<std::vector<double>> Rows(const std::string& csv) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, kExcitationCsvHeader);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) row.push_back(std::stod(field));
    EXPECT_EQ(row.size(), 9u);
    rows.push_back(row);
  }
  return rows;
}

// The condition number of the regressor over the rows, columns scaled to unit norm, by SVD.
double ConditionBySvd(const std::vector<std::vector<double>>& rows) {
  Eigen::MatrixXd A(2 * static_cast<long>(rows.size()), model::kBaseParameterCount);
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    A.middleRows(2 * static_cast<long>(i), 2) = model::Regressor(
        Eigen::Vector2d(r[1], r[2]), Eigen::Vector2d(r[3], r[4]), Eigen::Vector2d(r[5], r[6]));
  }
  const Eigen::RowVectorXd norms = A.colwise().norm();
  A = A * norms.cwiseInverse().asDiagonal();
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues();
  return s(0) / s(s.size() - 1);
}

ExcitationOptions Quick() {
  ExcitationOptions o;
  o.duration = 10.0;
  o.harmonics = 4;
  o.starts = 2;
  o.evaluations = 800;
  return o;
}

TEST(ExcitationTest, StaysWithinEveryLimitAtEveryWrittenSample) {
  const model::ArmParameters arm;  // the thesis's Table 2.2
  ExcitationLimits limits;
  limits.q_min = Eigen::Vector2d{-0.8, -1.2};
  limits.q_max = Eigen::Vector2d{0.6, 1.0};
  limits.qd_max = Eigen::Vector2d{2.0, 4.0};
  limits.u_max = Eigen::Vector2d{60.0, 20.0};
  const Excitation e = DesignExcitation(arm, limits, Quick());
  const auto rows = Rows(ExcitationCsv(e, arm));
  ASSERT_EQ(rows.size(), 10001u);
  Eigen::Vector2d q_low = Eigen::Vector2d::Constant(1e9), q_high = -q_low;
  Eigen::Vector2d speed = Eigen::Vector2d::Zero(), torque = Eigen::Vector2d::Zero();
  for (const auto& r : rows) {
    for (int j = 0; j < 2; ++j) {
      EXPECT_GE(r[1 + j], limits.q_min(j) - 1e-12) << "t = " << r[0];
      EXPECT_LE(r[1 + j], limits.q_max(j) + 1e-12) << "t = " << r[0];
      EXPECT_LE(std::abs(r[3 + j]), limits.qd_max(j) + 1e-12) << "t = " << r[0];
      EXPECT_LE(std::abs(r[7 + j]), limits.u_max(j) * (1 + 1e-12)) << "t = " << r[0];
      q_low(j) = std::min(q_low(j), r[1 + j]);
      q_high(j) = std::max(q_high(j), r[1 + j]);
      speed(j) = std::max(speed(j), std::abs(r[3 + j]));
      torque(j) = std::max(torque(j), std::abs(r[7 + j]));
    }
  }
  // What it reports is what it wrote; and it uses the room it has: some limit is reached on
  // each joint (range, velocity or torque), within the bisection's resolution.
  EXPECT_NEAR((e.q_low - q_low).norm() + (e.q_high - q_high).norm(), 0.0, 1e-12);
  EXPECT_NEAR((e.qd_peak - speed).norm() + (e.u_peak - torque).norm(), 0.0, 1e-9);
  for (int j = 0; j < 2; ++j) {
    const double used = std::max({(q_high(j) - q_low(j)) / (limits.q_max(j) - limits.q_min(j)),
                                  speed(j) / limits.qd_max(j), torque(j) / limits.u_max(j)});
    EXPECT_GT(used, 0.999) << "joint " << j + 1;
  }
  // Starts from rest and is periodic.
  EXPECT_NEAR(rows.front()[3], 0.0, 1e-12);
  EXPECT_NEAR(rows.front()[4], 0.0, 1e-12);
  EXPECT_NEAR(rows.front()[5], 0.0, 1e-12);
  EXPECT_NEAR(rows.front()[6], 0.0, 1e-12);
  for (int c = 1; c < 9; ++c) EXPECT_NEAR(rows.back()[c], rows.front()[c], 1e-9) << c;
}

TEST(ExcitationTest, DerivativesAndFeedforwardAreConsistent) {
  const model::ArmParameters arm;
  const Excitation e = DesignExcitation(arm, {}, Quick());
  const auto rows = Rows(ExcitationCsv(e, arm));
  const double T = e.sample_time;
  double qd_error = 0.0, qdd_error = 0.0, qdd_scale = 0.0, ff_error = 0.0;
  for (size_t i = 1; i + 1 < rows.size(); ++i) {
    for (int j = 0; j < 2; ++j) {
      // Central differences: O(T^2), about 1e-6 of the signal at 1 kHz.
      qd_error = std::max(
          qd_error, std::abs((rows[i + 1][1 + j] - rows[i - 1][1 + j]) / (2 * T) - rows[i][3 + j]));
      qdd_error = std::max(qdd_error, std::abs((rows[i + 1][3 + j] - rows[i - 1][3 + j]) / (2 * T) -
                                               rows[i][5 + j]));
      qdd_scale = std::max(qdd_scale, std::abs(rows[i][5 + j]));
    }
    // The feedforward torque drives the nominal arm along the trajectory.
    const auto& r = rows[i];
    const model::Vector4d x(r[1], r[2], r[3], r[4]);
    const model::Vector4d xdot = model::ForwardDynamics(arm, x, Eigen::Vector2d(r[7], r[8]));
    ff_error = std::max(ff_error, (xdot.tail<2>() - Eigen::Vector2d(r[5], r[6])).norm());
  }
  EXPECT_LT(qd_error, 1e-5 * e.qd_peak.maxCoeff());
  EXPECT_LT(qdd_error, 1e-4 * qdd_scale);
  EXPECT_LT(ff_error, 1e-9 * qdd_scale);
}

// The reported condition number is the scaled regressor's over the written samples (an SVD of
// the stacked rows), and the search improves on where it started: one evaluation per start is
// the starting shape itself.
TEST(ExcitationTest, OptimisedConditionNumberIsTheRegressorsAndBeatsTheStarts) {
  const model::ArmParameters arm;
  ExcitationOptions start_only = Quick();
  start_only.evaluations = 10;  // the initial simplex, barely searched
  const Excitation rough = DesignExcitation(arm, {}, start_only);
  const Excitation e = DesignExcitation(arm, {}, Quick());
  const double svd = ConditionBySvd(Rows(ExcitationCsv(e, arm)));
  EXPECT_NEAR(e.condition_number, svd, 1e-6 * svd);
  EXPECT_LT(e.condition_number, 0.8 * rough.condition_number)
      << "optimised " << e.condition_number << ", starting shapes " << rough.condition_number;
  EXPECT_LT(e.condition_number, 100.0);
  EXPECT_GT(e.evaluations, rough.evaluations);
}

// Data along the trajectory identify the arm (the model's own torques, noise-free): the
// trajectory excites every base parameter.
TEST(ExcitationTest, ItsMotionIdentifiesEveryBaseParameter) {
  const model::ArmParameters arm;
  const Excitation e = DesignExcitation(arm, {}, Quick());
  const auto rows = Rows(ExcitationCsv(e, arm));
  std::string csv = "t,q1,q2,u1,u2\n";
  for (const auto& r : rows) {
    csv += std::to_string(r[0]) + "," + fmt::format("{},{},{},{}\n", r[1], r[2], r[7], r[8]);
  }
  const Identification id = Identify({ParseMotionCsv(csv, "excite.csv")}, arm);
  const model::BaseParameters truth = model::BaseOf(arm);
  EXPECT_LE((id.value - truth).cwiseQuotient(truth).cwiseAbs().maxCoeff(), 1e-5)
      << id.value.transpose();
  EXPECT_FALSE(id.ill_conditioned);
}

// A long search reports its progress: once per start, the best so far never growing.
TEST(ExcitationTest, ProgressAfterEveryStart) {
  ExcitationOptions o = Quick();
  std::vector<std::pair<int, double>> seen;
  o.progress = [&](int done, int starts, double best) {
    EXPECT_EQ(starts, o.starts);
    seen.emplace_back(done, best);
  };
  const Excitation e = DesignExcitation(model::ArmParameters{}, ExcitationLimits{}, o);
  ASSERT_EQ(seen.size(), static_cast<size_t>(o.starts));
  for (size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].first, static_cast<int>(i) + 1);
    if (i > 0) {
      EXPECT_LE(seen[i].second, seen[i - 1].second);
    }
  }
  EXPECT_TRUE(std::isfinite(seen.back().second));
  EXPECT_GT(e.condition_number, 1.0);
}

TEST(ExcitationTest, BadLimitsAndOptionsNameTheField) {
  const model::ArmParameters arm;
  const auto message = [&](const ExcitationLimits& l, const ExcitationOptions& o) {
    try {
      (void)DesignExcitation(arm, l, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  ExcitationLimits l;
  l.q_min(1) = 2.0;
  EXPECT_NE(message(l, Quick()).find("q2"), std::string::npos) << message(l, Quick());
  l = {};
  l.qd_max(0) = std::nan("");
  EXPECT_NE(message(l, Quick()).find("dq1"), std::string::npos);
  l = {};
  l.u_max(1) = -1.0;
  EXPECT_NE(message(l, Quick()).find("u2"), std::string::npos);
  // Holding the arm tilted by 1 rad needs ~32 N m at joint 1.
  l = {};
  l.q_min(0) = 0.9;
  l.q_max(0) = 1.1;
  l.u_max(0) = 10.0;
  EXPECT_NE(message(l, Quick()).find("holding the arm"), std::string::npos) << message(l, Quick());
  ExcitationOptions o = Quick();
  o.harmonics = 1;
  EXPECT_NE(message({}, o).find("harmonics"), std::string::npos);
  o = Quick();
  o.sample_time = 0.5;
  EXPECT_NE(message({}, o).find("sample_time"), std::string::npos);
  o = Quick();
  o.duration = std::numeric_limits<double>::infinity();
  EXPECT_NE(message({}, o).find("duration"), std::string::npos);
}

}  // namespace
}  // namespace armctl::ident
