#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "armctl/fuzzy/fuzzy_loop.hpp"
#include "armctl/fuzzy/pdc_design.hpp"
#include "armctl/fuzzy/ts_model.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/sim/simulator.hpp"
#include "support/test_support.hpp"

namespace armctl::fuzzy {
namespace {

const Vector4d kBox(0.5, 0.5, 3.5, 3.5);

Vector4d RandomInBox(std::mt19937& rng, const Vector4d& box) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return Vector4d(u(rng) * box(0), u(rng) * box(1), u(rng) * box(2), u(rng) * box(3));
}

TEST(TsModelTest, ExactAndNaiveModelsAreExactInTheBox) {
  std::mt19937 rng(1);
  for (auto kind : {TsModelKind::kExact, TsModelKind::kNaive}) {
    const TsModel m({}, kind, kBox);
    EXPECT_EQ(m.rules(), kind == TsModelKind::kExact ? 16 : 128);
    for (int trial = 0; trial < 500; ++trial) {
      const Vector4d x = RandomInBox(rng, kBox);
      EXPECT_LT((m.BlendedA(x) - m.TrueA(x)).norm(), 1e-12) << ToString(kind);
      EXPECT_LT((m.BlendedB(x) - m.TrueB(x)).norm(), 1e-12) << ToString(kind);
    }
  }
}

// Independently of the TS module's own algebra: the blended vertices reproduce the
// gravity-compensated dynamics built from the model module's M, Cr and Dc,
// xdot = [qd; M^-1 (u - Cr qd - Dc qd)], on two different arms.
TEST(TsModelTest, ExactVerticesReproduceTheModelsDynamics) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> torque(-50.0, 50.0);
  for (const model::ArmParameters& p : {model::ArmParameters{}, testing::OtherArm()}) {
    const TsModel m(p, TsModelKind::kExact, kBox);
    for (int trial = 0; trial < 300; ++trial) {
      const Vector4d x = RandomInBox(rng, kBox);
      const Eigen::Vector2d u(torque(rng), torque(rng));
      const Eigen::Vector2d q = x.head<2>(), qd = x.tail<2>();
      Vector4d want;
      want << qd, model::MassMatrix(p, q).inverse() *
                      (u - model::CoriolisMatrix(p, q, qd) * qd - model::DampingMatrix(p) * qd);
      const Vector4d got = m.BlendedA(x) * x + m.BlendedB(x) * u;
      EXPECT_LT((got - want).norm(), 1e-10 * (1.0 + want.norm())) << trial;
    }
  }
}

// The thesis's model is exact in A but not in B (docs/thesis-notes.md, item 5).
TEST(TsModelTest, ThesisModelApproximatesB) {
  const TsModel m({}, TsModelKind::kThesis, kBox);
  EXPECT_EQ(m.rules(), 32);
  std::mt19937 rng(2);
  double worst_b = 0.0;
  for (int trial = 0; trial < 500; ++trial) {
    const Vector4d x = RandomInBox(rng, kBox);
    EXPECT_LT((m.BlendedA(x) - m.TrueA(x)).norm(), 1e-12);
    worst_b = std::max(worst_b, (m.BlendedB(x) - m.TrueB(x)).norm());
  }
  EXPECT_GT(worst_b, 1e-4);
  EXPECT_LT(worst_b, 1e-2);
}

TEST(TsModelTest, WeightsAreAPartitionOfUnity) {
  std::mt19937 rng(3);
  for (auto kind : {TsModelKind::kThesis, TsModelKind::kExact}) {
    const TsModel m({}, kind, kBox);
    std::vector<double> h(static_cast<size_t>(m.rules()));
    for (int trial = 0; trial < 200; ++trial) {
      // Also outside the box, where memberships saturate.
      const Vector4d x = RandomInBox(rng, 1.5 * kBox);
      m.Weights(x, h.data());
      double sum = 0.0;
      for (double w : h) {
        EXPECT_GE(w, 0.0);
        sum += w;
      }
      EXPECT_NEAR(sum, 1.0, 1e-12);
    }
  }
}

// The computed bounds hold on a grid 10 times finer than the one that made them, at every
// velocity corner and at random states.
TEST(TsModelTest, PremiseBoundsReallyBound) {
  std::mt19937 rng(4);
  for (auto kind : {TsModelKind::kThesis, TsModelKind::kExact, TsModelKind::kNaive}) {
    const TsModel m({}, kind, kBox);
    std::vector<double> z(static_cast<size_t>(m.premises()));
    const auto check = [&](const Vector4d& x) {
      m.Premises(x, z.data());
      for (int j = 0; j < m.premises(); ++j) {
        EXPECT_GE(z[static_cast<size_t>(j)], m.premise_bounds()[static_cast<size_t>(j)].lo)
            << m.premise_bounds()[static_cast<size_t>(j)].name;
        EXPECT_LE(z[static_cast<size_t>(j)], m.premise_bounds()[static_cast<size_t>(j)].hi)
            << m.premise_bounds()[static_cast<size_t>(j)].name;
      }
    };
    for (int i = 0; i <= 20000; ++i) {
      const double q2 = -0.5 + i * 1.0 / 20000;
      for (double v1 : {-3.5, 3.5}) {
        for (double v2 : {-3.5, 3.5}) check(Vector4d(0.0, q2, v1, v2));
      }
    }
    for (int trial = 0; trial < 2000; ++trial) check(RandomInBox(rng, kBox));
  }
}

// docs/thesis-notes.md, item 4: the recomputed ranges with d = 5 (the printed ones are wrong).
TEST(TsModelTest, ThesisPremiseRangesAsRecomputed) {
  const TsModel m({}, TsModelKind::kThesis, kBox);
  const auto& b = m.premise_bounds();
  EXPECT_NEAR(b[0].lo, -2.515, 1e-3);
  EXPECT_NEAR(b[0].hi, -2.038, 1e-3);
  EXPECT_NEAR(b[1].lo, 3.855, 1e-3);
  EXPECT_NEAR(b[1].hi, 4.182, 1e-3);
  EXPECT_NEAR(b[2].lo, 2.129, 1e-3);
  EXPECT_NEAR(b[2].hi, 5.708, 1e-3);
  EXPECT_NEAR(b[3].lo, -56.665, 1e-3);
  EXPECT_NEAR(b[3].hi, -55.684, 1e-3);
  EXPECT_NEAR(b[4].lo, 0.88, 3e-3);
  EXPECT_EQ(b[4].hi, 1.0);
  EXPECT_THROW(TsModel({}, TsModelKind::kExact, Vector4d(0.5, 1.6, 3.5, 3.5)),
               std::invalid_argument);
  EXPECT_THROW(TsModel({}, TsModelKind::kExact, Vector4d(0.5, 0.5, 0.0, 3.5)),
               std::invalid_argument);
}

PdcOptions BoundedOptions(double decay) {
  PdcOptions o;
  o.decay = decay;
  o.input_bound = 2000.0;
  o.x0 = Vector4d(0.3, 0.3, 0.0, 0.0);
  o.lmi.shift_nonstrict = true;
  return o;
}

// On the exact model the TS closed loop is the gravity-compensated arm itself: from a state in
// the invariant ellipsoid, V = x'Px decays at least like exp(-2 alpha t) and x stays in the box.
TEST(PdcDesignTest, CertifiedDesignDecaysOnTheNonlinearArm) {
  auto m = std::make_shared<const TsModel>(model::ArmParameters{}, TsModelKind::kExact, kBox);
  const double alpha = 0.5;
  const FuzzyDesign d = DesignPdc(*m, BoundedOptions(alpha));
  ASSERT_TRUE(d.ok()) << d.message;
  EXPECT_TRUE(d.ok());
  EXPECT_LT(d.lmi_max_eigenvalue, 1e-7);
  EXPECT_EQ(d.F.size(), 16u);
  sim::NonlinearPlant plant{model::ArmParameters{}};
  PdcController ctrl(m, d.F);
  const Vector4d x0(0.3, 0.3, 0.0, 0.0);
  sim::SimulationOptions o;
  o.t_end = 3.0;
  const sim::SimulationResult r = sim::Simulate({&plant, &ctrl, nullptr, x0}, o);
  ASSERT_TRUE(r.ok()) << r.message;
  const double v0 = x0.dot(d.P * x0);
  EXPECT_LE(v0, 1.0 + 1e-9);  // x0 inside the ellipsoid, as imposed
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    const Vector4d x = r.x.row(k).transpose();
    EXPECT_LE(x.dot(d.P * x), v0 * std::exp(-2.0 * alpha * r.t(k)) * (1.0 + 1e-6) + 1e-12)
        << "t " << r.t(k);
    EXPECT_TRUE((x.cwiseAbs().array() <= kBox.array() + 1e-9).all())
        << "left the box at t " << r.t(k);
  }
  // The input bound of (4.31) holds along the run: |u - G(q)| <= mu inside the ellipsoid.
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    const Eigen::Vector2d g = model::GravityVector({}, r.x.row(k).head<2>().transpose());
    EXPECT_LE((r.u.row(k).transpose() - g).norm(), 2000.0 * (1 + 1e-6));
  }
}

TEST(PdcDesignTest, DecayAboveTheMaximumIsInfeasible) {
  const TsModel m({}, TsModelKind::kExact, kBox);
  const FuzzyDesign best = MaximizePdcDecay(m, BoundedOptions(0.0), 20.0, 0.05);
  ASSERT_TRUE(best.ok()) << best.message;
  EXPECT_TRUE(best.ok());
  EXPECT_GT(best.decay, 0.5);
  EXPECT_LT(best.decay, 20.0);  // the input bound makes it finite
  const FuzzyDesign above = DesignPdc(m, BoundedOptions(best.decay + 0.2));
  EXPECT_FALSE(above.ok());
  EXPECT_EQ(above.status, lmi::LmiStatus::kInfeasible) << above.message;
  EXPECT_TRUE(above.F.empty());  // never gains for an infeasible rate
}

TEST(PdcDesignTest, TuanConditionsAreAtLeastAsFeasible) {
  const TsModel m({}, TsModelKind::kExact, kBox);
  PdcOptions thesis = BoundedOptions(1.0), tuan = BoundedOptions(1.0);
  tuan.conditions = PdcConditions::kTuan2001;
  const FuzzyDesign a = DesignPdc(m, thesis), b = DesignPdc(m, tuan);
  ASSERT_TRUE(a.ok()) << a.message;
  EXPECT_TRUE(b.ok()) << b.message;
}

// The gain-norm objective: every ||F_i||_2 within the certified bound, the bound minimal to the
// bisection's tolerance (infeasible just below it), and never above the free design's.
TEST(PdcDesignTest, GainObjectiveCertifiesItsBound) {
  const TsModel m({}, TsModelKind::kExact, kBox);
  PdcOptions o;
  o.decay = 0.3;
  o.lmi.shift_nonstrict = true;
  const FuzzyDesign free = DesignPdc(m, o);
  ASSERT_TRUE(free.ok()) << free.message;
  const double tolerance = 0.02;
  const FuzzyDesign d = MinimizePdcGain(m, o, tolerance);
  ASSERT_TRUE(d.ok()) << d.message;
  ASSERT_TRUE(d.gain_bound.has_value());
  EXPECT_TRUE(d.ok());
  EXPECT_GT(d.solves, 2);
  const auto norm2 = [](const Eigen::MatrixXd& M) {
    return Eigen::JacobiSVD<Eigen::MatrixXd>(M).singularValues()(0);
  };
  for (const auto& F : d.F) EXPECT_LE(norm2(F), *d.gain_bound * (1.0 + 1e-6));
  // The bound of the free design (phi = lambda_min(X)) is where the bisection started.
  const Eigen::Matrix4d X = free.P.inverse();
  double w_max = 0.0;
  for (const auto& F : free.F) {
    w_max =
        std::max(w_max, Eigen::JacobiSVD<Eigen::Matrix<double, 2, 4>>(F * X).singularValues()(0));
  }
  EXPECT_LE(*d.gain_bound,
            1.01 * w_max / Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(X).eigenvalues()(0));
  PdcOptions below = o;
  below.gain_bound = *d.gain_bound * (1.0 - 2.0 * tolerance);
  const FuzzyDesign tighter = DesignPdc(m, below);
  EXPECT_FALSE(tighter.ok());
  EXPECT_EQ(tighter.status, lmi::LmiStatus::kInfeasible) << tighter.message;
  EXPECT_TRUE(tighter.F.empty());
  // The decay certificate still holds for the gain-limited closed loop on the TS model: every
  // vertex pair's LMI was re-checked, and the closed loop at each vertex is stable.
  for (size_t i = 0; i < d.F.size(); ++i) {
    const Eigen::Matrix4d Acl = m.vertices()[i].A - m.vertices()[i].B * d.F[i];
    EXPECT_LT(Acl.eigenvalues().real().maxCoeff(), -o.decay + 1e-9) << "rule " << i + 1;
  }
}

// With premises from the plant, the estimation error obeys the TS error dynamics and
// e'Qe decays at least like exp(-2 alpha t).
TEST(FuzzyObserverTest, ErrorDecaysAtItsRate) {
  auto m = std::make_shared<const TsModel>(model::ArmParameters{}, TsModelKind::kExact, kBox);
  const FuzzyDesign c = DesignPdc(*m, BoundedOptions(0.5));
  ASSERT_TRUE(c.ok()) << c.message;
  ObserverOptions oo;
  oo.decay = 2.0;
  oo.lmi.shift_nonstrict = true;
  const FuzzyDesign ob = DesignFuzzyObserver(*m, oo);
  ASSERT_TRUE(ob.ok()) << ob.message;
  sim::NonlinearPlant plant{model::ArmParameters{}};
  PdcController ctrl(m, c.F);
  TsObserver observer(m, ob.K, PremiseSource::kPlant);
  const Vector4d x0(0.3, 0.3, 0.0, 0.0), xhat0(0.0, 0.0, 0.5, -0.5);
  sim::SimulationOptions o;
  o.t_end = 2.0;
  const sim::SimulationResult r = sim::Simulate({&plant, &ctrl, &observer, x0, xhat0}, o);
  ASSERT_TRUE(r.ok()) << r.message;
  const Vector4d e0 = x0 - xhat0;
  const double v0 = e0.dot(ob.P * e0);
  for (Eigen::Index k = 0; k < r.t.size(); k += 10) {
    const Vector4d e = (r.x.row(k) - r.xhat.row(k)).transpose();
    EXPECT_LE(e.dot(ob.P * e), v0 * std::exp(-2.0 * oo.decay * r.t(k)) * (1.0 + 1e-5) + 1e-12)
        << "t " << r.t(k);
  }
}

}  // namespace
}  // namespace armctl::fuzzy
