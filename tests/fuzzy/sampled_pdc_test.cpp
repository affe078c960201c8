// The discrete-time vertex certificate of a sampled PDC: certified at short periods for a
// design certified in continuous time, never when a discrete vertex G_ii is itself unstable
// (a necessary condition, checked by eigenvalues), and the limit is a period where sampled runs
// of the nonlinear arm still converge.

#include "armctl/fuzzy/sampled_pdc.hpp"

#include <gtest/gtest.h>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/discretization.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/closed_loop.hpp"
#include "armctl/study/design.hpp"

namespace armctl::fuzzy {
namespace {

const study::DesignSet& Designs() {
  static const scenario::Scenario s = scenario::ParseScenario(R"(
[[controller]]
name = "pdc"
type = "ts-pdc"
model = "exact"
decay = 0.5
input_bound = 500.0
x0 = [0.45, 0.45, 0, 0]
)",
                                                              "sampled pdc");
  static const study::DesignSet designs = study::DesignAll(s);
  return designs;
}

double LargestVertexRadius(const TsModel& m, const std::vector<Eigen::Matrix<double, 2, 4>>& F,
                           double T) {
  double worst = 0.0;
  for (size_t i = 0; i < F.size(); ++i) {
    const linear::DiscreteModel d = linear::ZeroOrderHold(m.vertices()[i].A, m.vertices()[i].B, T);
    const Eigen::MatrixXd G = d.Ad - d.Bd * F[i];
    worst =
        std::max(worst, Eigen::EigenSolver<Eigen::MatrixXd>(G).eigenvalues().cwiseAbs().maxCoeff());
  }
  return worst;
}

TEST(SampledPdcTest, CertifiedLimitRespectsTheVertexEigenvalues) {
  const study::FuzzyDesignOn& f = *Designs().FindController("pdc")->pdc();
  ASSERT_TRUE(f.fuzzy.ok());
  const TsModel& m = *f.ts_model;
  EXPECT_TRUE(CertifySampledPdc(m, f.fuzzy.F, 1e-3).ok());
  const SampledPdcLimit limit = FindMaxCertifiedSampleTime(m, f.fuzzy.F, 1e-4, 1.0, 10, 1e-3);
  ASSERT_TRUE(limit.max_certified_sample_time.has_value());
  const double t_star = *limit.max_certified_sample_time;
  // Certified implies every G_ii Schur stable (G_ii' P G_ii < P with P > 0).
  EXPECT_LT(LargestVertexRadius(m, f.fuzzy.F, t_star), 1.0);
  // Where a vertex is unstable no certificate may exist.
  double unstable = t_star;
  while (unstable < 10.0 && LargestVertexRadius(m, f.fuzzy.F, unstable) < 1.0) unstable *= 1.5;
  if (unstable < 10.0) {
    EXPECT_FALSE(CertifySampledPdc(m, f.fuzzy.F, unstable).ok()) << unstable;
  }
  // The scan is certified up to the limit and not at the point after it.
  for (const auto& [T, ok] : limit.scan) EXPECT_EQ(ok, T <= t_star) << T;
}

TEST(SampledPdcTest, TheNonlinearArmConvergesWhenSampledBelowTheLimit) {
  const study::ControllerDesign& c = *Designs().FindController("pdc");
  const study::FuzzyDesignOn& f = *c.pdc();
  const SampledPdcLimit limit =
      FindMaxCertifiedSampleTime(*f.ts_model, f.fuzzy.F, 1e-4, 1.0, 10, 1e-3);
  ASSERT_TRUE(limit.max_certified_sample_time.has_value());
  const double T = 0.5 * *limit.max_certified_sample_time;
  const study::BuiltLoop loop = study::BuildLoop(
      model::ArmParameters{}, {scenario::PlantKind::kNonlinear, 1e-4, &c, nullptr}, nullptr);
  sim::SimulationOptions o;
  o.t_end = 20.0;
  o.output_dt = T;
  o.sampling = sim::Sampling{T, 0.0, {}};
  const sim::SimulationResult r =
      sim::Simulate(loop.View(model::Vector4d(0.2, -0.2, 0, 0), model::Vector4d::Zero()), o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(r.x.bottomRows(1).norm(), 0.2 * 0.2828) << "did not decay at T = " << T;
}

}  // namespace
}  // namespace armctl::fuzzy
