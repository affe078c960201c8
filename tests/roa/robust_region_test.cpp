// Certified robust stability and the robust PDC: sound (a box with an arm the gains cannot hold
// is never certified), consistent with the nominal certificate at zero width, and the robust
// PDC's certificate re-checked at every vertex of the polytope by eigenvalues, then observed on
// the arms at the corners of the parameter box (V decays at the certified rate).

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "armctl/control/lqr.hpp"
#include "armctl/control/pole_placement.hpp"
#include "armctl/fuzzy/fuzzy_loop.hpp"
#include "armctl/fuzzy/pdc_design.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/model/arm_dynamics.hpp"
#include "armctl/roa/certified_region.hpp"
#include "armctl/sim/plant.hpp"
#include "armctl/sim/simulator.hpp"

namespace armctl::roa {
namespace {

using Eigen::MatrixXd;
using fuzzy::ArmRanges;
using fuzzy::GravityCompensation;
using fuzzy::UncertainArmModel;
using model::ArmParameters;
using model::Vector4d;

const Vector4d kBox(0.5, 0.5, 3.5, 3.5);

// The arm with m1 scaled by f1, joint 1's damping d1 and a payload.
ArmParameters Arm(double f1, double d1, double payload = 0.0) {
  ArmParameters p;
  p.m1 *= f1;
  p.d1 = d1;
  return model::WithPayload(p, payload);
}

// m1 +-10 %, d1 in [2, 8], payload in [0, payload].
ArmRanges Ranges(double payload) {
  ArmParameters lo, hi;
  lo.m1 *= 0.9;
  hi.m1 *= 1.1;
  lo.d1 = 2.0;
  hi.d1 = 8.0;
  return ArmRanges::Between(ArmParameters{}, lo, hi, {0.0, payload});
}

Eigen::Matrix<double, 2, 4> LqrGain() {
  const linear::ArmLinearization lin =
      linear::LinearizeAtConfiguration(ArmParameters{}, Eigen::Vector2d::Zero());
  const Eigen::Vector4d q(1e4, 1e4, 1e2, 1e2);
  const MatrixXd Q = q.asDiagonal();
  return control::Lqr(lin.sys.A, lin.sys.B, Q, MatrixXd::Identity(2, 2)).K;
}

// The thesis's Kpp1: poles -50, -50, -5, -5 of the upright linearisation.
Eigen::Matrix<double, 2, 4> PlacedGain() {
  const linear::ArmLinearization lin =
      linear::LinearizeAtConfiguration(ArmParameters{}, Eigen::Vector2d::Zero());
  Eigen::VectorXcd poles(4);
  poles << -50.0, -50.0, -5.0, -5.0;
  return control::PlacePoles(lin.sys.A, lin.sys.B, poles).K;
}

TEST(RobustRegionTest, AZeroWidthBoxCertifiesWhatTheNominalCertificateDoes) {
  const Eigen::Matrix<double, 2, 4> K = LqrGain();
  ArmLimits limits;
  limits.box = kBox;
  const Certificate nominal = CertifyStateFeedback(ArmParameters{}, K, limits, {});
  const UncertainArmModel arm(ArmRanges::Nominal({}), kBox, GravityCompensation::kNone);
  const Certificate robust = CertifyRobustStateFeedback(arm, K, limits, {});
  ASSERT_TRUE(nominal.ok()) << nominal.message;
  ASSERT_TRUE(robust.ok()) << robust.message;
  EXPECT_GT(robust.min_eigenvalue, 0.0);
}

// The certificate's promise on the true dynamics of arms drawn from the box (m1 +-10 %, d1 in
// [2, 8], a payload up to 2 kg): at random points of the certified ellipsoid, V = x'Px
// decreases along Kpp1's u = -K x (independently of the polytope:
// model::ForwardDynamics of each arm).
TEST(RobustRegionTest, VDecreasesOnEveryArmOfTheBoxInsideTheRegion) {
  const Eigen::Matrix<double, 2, 4> K = PlacedGain();
  ArmLimits limits;
  limits.box = kBox;
  const ArmRanges r = Ranges(2.0);
  const UncertainArmModel arm(r, kBox, GravityCompensation::kNone);
  const Certificate c = CertifyRobustStateFeedback(arm, K, limits, {});
  ASSERT_TRUE(c.ok()) << c.message;
  const MatrixXd& P = c.region->P;
  const Eigen::LLT<MatrixXd> chol(P / c.region->level);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), f1(0.9, 1.1), d1(2.0, 8.0),
      payload(0.0, 2.0);
  for (int trial = 0; trial < 5000; ++trial) {
    const ArmParameters a = Arm(f1(rng), d1(rng), payload(rng));
    // A point of the ellipsoid {x' P x <= level}: x = L^-T y with |y| <= 1.
    Eigen::Vector4d y;
    for (int k = 0; k < 4; ++k) y(k) = unit(rng);
    y *= std::pow(std::abs(unit(rng)), 0.25) / y.norm();
    const Vector4d x = chol.matrixU().solve(y);
    ASSERT_LE(x.dot(P * x), c.region->level * (1.0 + 1e-9));
    const Vector4d xdot = model::ForwardDynamics(a, x, -K * x);
    EXPECT_LT(2.0 * x.dot(P * xdot), 0.0) << trial;
  }
}

// Sound: a box that holds an arm whose linearisation the gains leave unstable is not
// certified (the linear account is independent of the polytope).
TEST(RobustRegionTest, ABoxWithAnArmTheGainsCannotHoldIsNotCertified) {
  const Eigen::Matrix<double, 2, 4> K = LqrGain();
  const ArmParameters heavy = Arm(1.0, 5.0, 400.0);
  const linear::ArmLinearization lin =
      linear::LinearizeAtConfiguration(heavy, Eigen::Vector2d::Zero());
  ASSERT_GT((lin.sys.A - lin.sys.B * K).eigenvalues().real().maxCoeff(), 0.0);
  ArmLimits limits;
  limits.box = kBox;
  const ArmRanges r =
      ArmRanges::Between(ArmParameters{}, ArmParameters{}, ArmParameters{}, {0.0, 400.0});
  const UncertainArmModel arm(r, kBox, GravityCompensation::kNone);
  EXPECT_FALSE(CertifyRobustStateFeedback(arm, K, limits, {}).ok());
}

// The robust PDC: its conditions re-checked by eigenvalues at every corner of the polytope with
// P = X^-1, its region certified by the analysis, and on each corner arm of the parameter box a
// run from x0 has V = x'Px <= V(0) exp(-2 alpha t).
TEST(RobustPdcTest, CertificateHoldsAtEveryVertexAndCornerArmsDecayAtTheRate) {
  const ArmRanges r = Ranges(0.0);  // 32 corners (a payload doubles them, and the time)
  auto model =
      std::make_shared<const fuzzy::TsModel>(ArmParameters{}, fuzzy::TsModelKind::kExact, kBox);
  auto arm = std::make_shared<const UncertainArmModel>(r, kBox, GravityCompensation::kNominal);
  fuzzy::PdcOptions o;
  o.decay = 0.5;
  o.x0 = Vector4d(0.3, 0.3, 0.0, 0.0);
  o.input_bound = 2000.0;
  o.robust = arm;
  const fuzzy::FuzzyDesign d = fuzzy::DesignPdc(*model, o);
  ASSERT_TRUE(d.ok()) << d.message;
  ASSERT_EQ(arm->unshared_corners(), 32);
  ASSERT_EQ(d.F.size(), 16u);
  // Re-check at every vertex: G(s, s) < 0 and G(s, s') + G(s', s) <= 0 in P.
  const auto lyapunov = [&](const MatrixXd& A) -> MatrixXd {
    return A.transpose() * d.P + d.P * A + 2.0 * o.decay * d.P;
  };
  const auto max_eig = [](const MatrixXd& S) {
    return Eigen::SelfAdjointEigenSolver<MatrixXd>(0.5 * (S + S.transpose())).eigenvalues()(3);
  };
  for (int u = 0; u < arm->unshared_corners(); ++u) {
    for (int a = 0; a < 4; ++a) {
      const auto M = [&](int s, int s2) -> MatrixXd {
        const fuzzy::Vertex& v = arm->vertex(s, u);
        return v.A - v.B * d.F[static_cast<size_t>(4 * a + s2)];
      };
      for (int s = 0; s < 4; ++s) {
        EXPECT_LT(max_eig(lyapunov(M(s, s))), 0.0) << u << " " << a << " " << s;
        for (int s2 = s + 1; s2 < 4; ++s2) {
          EXPECT_LE(max_eig(lyapunov(M(s, s2)) + lyapunov(M(s2, s))), 1e-6 * d.P.norm());
        }
      }
    }
  }
  ArmLimits limits;
  limits.box = kBox;
  EXPECT_TRUE(CertifyRobustPdc(*model, d.F, *arm, limits, {}).ok());
  // The corner arms.
  const fuzzy::PdcController ctrl(model, d.F);
  const Vector4d x0 = *o.x0;
  const double v0 = x0.dot(d.P * x0);
  ASSERT_LE(v0, 1.0 + 1e-9);
  for (const double f1 : {0.9, 1.1}) {
    for (const double d1 : {2.0, 8.0}) {
      const ArmParameters corner = Arm(f1, d1);
      ASSERT_TRUE(r.Contains(corner, 0.0));
      sim::NonlinearPlant plant{corner};
      sim::SimulationOptions so;
      so.t_end = 3.0;
      const sim::SimulationResult run = sim::Simulate({&plant, &ctrl, nullptr, x0}, so);
      ASSERT_TRUE(run.ok()) << run.message;
      for (Eigen::Index k = 0; k < run.t.size(); ++k) {
        const Vector4d x = run.x.row(k).transpose();
        EXPECT_LE(x.dot(d.P * x), v0 * std::exp(-2.0 * o.decay * run.t(k)) * (1.0 + 1e-6) + 1e-12)
            << "m1 x " << f1 << ", d1 " << d1 << ", t " << run.t(k);
      }
    }
  }
}

}  // namespace
}  // namespace armctl::roa
