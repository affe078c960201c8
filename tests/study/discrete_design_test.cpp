// Direct discrete designs (a controller's or observer's sample_time): placement puts the
// z-plane poles where asked (s-plane poles mapped by exp(s T)), both observer forms give the
// error map they promise, the sampled simulation of the linear plant is the textbook discrete
// recursion, the sampling analysis of a discrete loop is the separation principle's radius, and
// the discrete PDC and fuzzy observer are re-certified by eigenvalues and decay at their radius.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <complex>

#include "armctl/control/pole_placement.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/discretization.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/closed_loop.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/sampling.hpp"

namespace armctl::study {
namespace {

using Eigen::MatrixXd;
using model::Vector4d;

constexpr double kT = 0.01;

constexpr const char* kDiscreteScenario = R"(
[[controller]]
name = "dlqr"
type = "lqr"
Q = [10, 10, 1, 1]
R = [1, 1]
sample_time = 0.01

[[controller]]
name = "place_s"
type = "place"
poles = [-4, -5, "-6+2j", "-6-2j"]
sample_time = 0.01

[[controller]]
name = "place_z"
type = "place"
poles_z = [0.9, 0.91, "0.8+0.1j", "0.8-0.1j"]
sample_time = 0.01

[[observer]]
name = "current"
type = "place"
poles = [-20, -21, -22, -23]
sample_time = 0.01

[[observer]]
name = "predictor"
type = "lqr"
Q = [1, 1, 1, 1]
R = [0.01, 0.01]
sample_time = 0.01
form = "predictor"

[[simulation]]
name = "run_current"
plant = "linear"
controller = "dlqr"
observer = "current"
x0 = [0.2, -0.1, 0, 0]
xhat0 = [0.1, 0, 0.5, -0.5]
t_end = 6
output_dt = 0.01
sample_time = 0.01

[[simulation]]
name = "run_predictor"
plant = "linear"
controller = "place_s"
observer = "predictor"
x0 = [0.2, -0.1, 0, 0]
xhat0 = [0.1, 0, 0.5, -0.5]
t_end = 6
output_dt = 0.01
sample_time = 0.01
)";

const scenario::Scenario& Scenario() {
  static const scenario::Scenario s =
      scenario::ParseScenario(kDiscreteScenario, "discrete designs");
  return s;
}

const DesignSet& Designs() {
  static const DesignSet d = DesignAll(Scenario());
  return d;
}

linear::DiscreteModel Zoh(const linear::ArmLinearization& lin) {
  return linear::ZeroOrderHold(lin.sys.A, lin.sys.B, kT);
}

Eigen::VectorXcd Eigenvalues(const MatrixXd& M) {
  return Eigen::EigenSolver<MatrixXd>(M, false).eigenvalues();
}

double MaxPoleDistance(const Eigen::VectorXcd& wanted, const Eigen::VectorXcd& got) {
  const Eigen::VectorXcd matched = control::MatchPoles(wanted, got);
  return (matched - wanted).cwiseAbs().maxCoeff();
}

TEST(DiscreteDesignTest, PlacementPutsTheZPlanePolesWhereAsked) {
  const ControllerDesign& s_poles = *Designs().FindController("place_s");
  const ControllerDesign& z_poles = *Designs().FindController("place_z");
  ASSERT_TRUE(s_poles.ok() && z_poles.ok());
  EXPECT_TRUE(s_poles.stable && z_poles.stable);
  // The closed loop is formed here from the ZOH model, independently of the design's report.
  const auto achieved = [](const ControllerDesign& d) {
    const linear::DiscreteModel m = Zoh(d.linearization);
    return Eigenvalues(m.Ad - m.Bd * *d.K());
  };
  Eigen::VectorXcd wanted(4);
  wanted << std::exp(-4.0 * kT), std::exp(-5.0 * kT), std::exp(std::complex<double>(-6, 2) * kT),
      std::exp(std::complex<double>(-6, -2) * kT);
  EXPECT_LT(MaxPoleDistance(wanted, achieved(s_poles)), 1e-9);
  wanted << 0.9, 0.91, std::complex<double>(0.8, 0.1), std::complex<double>(0.8, -0.1);
  EXPECT_LT(MaxPoleDistance(wanted, achieved(z_poles)), 1e-9);
}

TEST(DiscreteDesignTest, DlqrConvergesToTheContinuousDesignAsThePeriodShrinks) {
  // The same Q and R per sample and per second differ by the factor T on both, so the optimal
  // gains agree as T -> 0, at first order.
  const ControllerDesign& d = *Designs().FindController("dlqr");
  ASSERT_TRUE(d.ok());
  scenario::ControllerSpec spec = *Scenario().FindController("dlqr");
  spec.sample_time.reset();
  const ControllerDesign c = DesignController(Scenario().plant, spec);
  double previous = 0.0;
  for (const double T : {1e-2, 1e-3, 1e-4}) {
    spec.sample_time = T;
    const double gap = (*DesignController(Scenario().plant, spec).K() - *c.K()).norm();
    if (previous > 0.0) {
      EXPECT_NEAR(previous / gap, 10.0, 2.0) << "T = " << T;
    }
    previous = gap;
  }
  EXPECT_LT(previous, 1e-2 * c.K()->norm());
}

TEST(DiscreteDesignTest, BothObserverFormsHaveTheErrorPolesAsked) {
  const ObserverDesign& current = *Designs().FindObserver("current");
  const ObserverDesign& predictor = *Designs().FindObserver("predictor");
  ASSERT_TRUE(current.ok() && predictor.ok());
  ASSERT_EQ(current.form, linear::DiscreteObserverForm::kCurrent);
  ASSERT_EQ(predictor.form, linear::DiscreteObserverForm::kPredictor);
  const linear::DiscreteModel m = Zoh(current.linearization);
  const MatrixXd& C = current.linearization.sys.C;
  // Current form: e_{k+1} = (I - L C) Ad e_k, similar to Ad - Ad L C.
  const MatrixXd& Lc = current.luenberger()->L;
  Eigen::VectorXcd wanted(4);
  wanted << std::exp(-20.0 * kT), std::exp(-21.0 * kT), std::exp(-22.0 * kT), std::exp(-23.0 * kT);
  EXPECT_LT(MaxPoleDistance(wanted, Eigenvalues((MatrixXd::Identity(4, 4) - Lc * C) * m.Ad)), 1e-9);
  // Predictor form: e_{k+1} = (Ad - L C) e_k, the dual DARE's closed loop: Schur stable.
  const MatrixXd& Lp = predictor.luenberger()->L;
  EXPECT_LT(Eigenvalues(m.Ad - Lp * C).cwiseAbs().maxCoeff(), 1.0);
  EXPECT_LT(MaxPoleDistance(predictor.luenberger()->poles, Eigenvalues(m.Ad - Lp * C)), 1e-9);
}

// The textbook recursion of a discrete controller on a discrete observer, on the ZOH model.
struct Recursion {
  MatrixXd Ad, Bd, K, L;
  Vector4d x0_op;
  Eigen::Vector2d u0;
  bool current;

  // The plant states at every sample k = 0..steps.
  std::vector<Vector4d> Run(Vector4d x, Vector4d xhat, int steps) const {
    std::vector<Vector4d> out{x};
    const auto C = [](const Vector4d& v) { return Eigen::Vector2d(v.head<2>()); };
    if (current) xhat += L * (C(x) - C(xhat));
    for (int k = 0; k < steps; ++k) {
      const Eigen::Vector2d u = u0 - K * (xhat - x0_op);
      const Vector4d x_next = x0_op + Ad * (x - x0_op) + Bd * (u - u0);
      const Vector4d predicted = x0_op + Ad * (xhat - x0_op) + Bd * (u - u0);
      xhat = current ? Vector4d(predicted + L * (C(x_next) - C(predicted)))
                     : Vector4d(predicted + L * (C(x) - C(xhat)));
      x = x_next;
      out.push_back(x);
    }
    return out;
  }
};

void ExpectSimulationIsTheRecursion(const std::string& name) {
  const scenario::SimulationSpec& spec = *Scenario().FindSimulation(name);
  const ControllerDesign& c = *Designs().FindController(*spec.controller);
  const ObserverDesign& o = *Designs().FindObserver(*spec.observer);
  const BuiltLoop loop = BuildLoop(Scenario().plant, {spec.plant, 1e-4, &c, &o}, nullptr);
  sim::SimulationOptions options = spec.options;
  options.rel_tol = 1e-12;
  options.abs_tol = 1e-14;
  const sim::SimulationResult r = sim::Simulate(loop.View(spec.x0, spec.xhat0), options);
  ASSERT_TRUE(r.ok()) << r.message;
  const linear::DiscreteModel m = Zoh(c.linearization);
  const Recursion rec{m.Ad,
                      m.Bd,
                      *c.K(),
                      o.luenberger()->L,
                      c.linearization.x0,
                      c.linearization.u0,
                      o.form == linear::DiscreteObserverForm::kCurrent};
  const std::vector<Vector4d> expected = rec.Run(spec.x0, spec.xhat0, 600);
  ASSERT_EQ(r.t.size(), 601);
  double worst = 0.0;
  for (int k = 0; k <= 600; ++k) {
    worst = std::max(worst, (r.x.row(k).transpose() - expected[static_cast<size_t>(k)]).norm());
  }
  EXPECT_LT(worst, 1e-10) << name;
  EXPECT_GT(expected.front().norm(), 10.0 * expected.back().norm()) << "the loop decays";
}

TEST(DiscreteDesignTest, SampledLinearRunIsTheDiscreteRecursionInBothForms) {
  ExpectSimulationIsTheRecursion("run_current");
  ExpectSimulationIsTheRecursion("run_predictor");
}

TEST(DiscreteDesignTest, ADiscreteObserverRunsAtItsOwnPeriodOnly) {
  const ControllerDesign& c = *Designs().FindController("dlqr");
  const ObserverDesign& o = *Designs().FindObserver("current");
  const BuiltLoop loop =
      BuildLoop(Scenario().plant, {scenario::PlantKind::kLinear, 1e-4, &c, &o}, nullptr);
  sim::SimulationOptions options;
  options.t_end = 0.1;
  EXPECT_THROW(sim::Simulate(loop.View(Vector4d::Zero(), Vector4d::Zero()), options),
               std::invalid_argument);
  options.sampling = sim::Sampling{2 * kT, 0.0, {}};
  EXPECT_THROW(sim::Simulate(loop.View(Vector4d::Zero(), Vector4d::Zero()), options),
               std::invalid_argument);
}

TEST(DiscreteDesignTest, SamplingAnalysisOfADiscreteLoopIsTheSeparationRadius) {
  // Without delay the loop's spectrum is eig(Ad - Bd K), the error map's and zeros (u_{k-1}):
  // the separation principle, computed here without the loop map.
  DesignSet designs;
  const std::vector<SamplingEntry> entries = AnalyseSampling(Scenario(), {}, &designs);
  for (const SamplingEntry& e : entries) {
    if (!e.observer) continue;
    const ControllerDesign& c = *designs.FindController(e.controller);
    const ObserverDesign& o = *designs.FindObserver(*e.observer);
    const linear::DiscreteModel m = Zoh(c.linearization);
    const MatrixXd& C = c.linearization.sys.C;
    const MatrixXd& L = o.luenberger()->L;
    const MatrixXd error = o.form == linear::DiscreteObserverForm::kCurrent
                               ? MatrixXd((MatrixXd::Identity(4, 4) - L * C) * m.Ad)
                               : MatrixXd(m.Ad - L * C);
    const double expected = std::max(Eigenvalues(m.Ad - m.Bd * *c.K()).cwiseAbs().maxCoeff(),
                                     Eigenvalues(error).cwiseAbs().maxCoeff());
    ASSERT_TRUE(e.analysis.has_value()) << e.name;
    ASSERT_EQ(e.design_sample_time, kT) << e.name;
    ASSERT_EQ(e.analysis->scan.size(), 1u) << e.name;
    EXPECT_NEAR(e.analysis->scan[0].second, expected, 1e-9) << e.name;
    EXPECT_EQ(e.analysis->max_stable_sample_time, kT) << e.name;
    EXPECT_FALSE(e.degraded_10pct_sample_time.has_value()) << e.name;
  }
}

// The discrete TS designs: one rule set on the exact model, a decay radius exp(-alpha T).
constexpr const char* kFuzzyScenario = R"(
[[controller]]
name = "dpdc"
type = "ts-pdc"
model = "exact"
decay = 1.0
input_bound = 500.0
x0 = [0.3, 0.3, 0, 0]
sample_time = 0.01

[[observer]]
name = "dts"
type = "ts"
model = "exact"
decay = 2.0
premises_from = "plant"
sample_time = 0.01
)";

const DesignSet& FuzzyDesigns() {
  static const DesignSet d =
      DesignAll(scenario::ParseScenario(kFuzzyScenario, "discrete fuzzy designs"));
  return d;
}

double LargestEigenvalue(const MatrixXd& S) {
  return Eigen::SelfAdjointEigenSolver<MatrixXd>(0.5 * (S + S.transpose()))
      .eigenvalues()
      .maxCoeff();
}

TEST(DiscreteDesignTest, DiscretePdcCertificateHoldsByEigenvalues) {
  const ControllerDesign& c = *FuzzyDesigns().FindController("dpdc");
  ASSERT_TRUE(c.ok()) << c.message();
  const fuzzy::FuzzyDesign& f = c.pdc()->fuzzy;
  ASSERT_EQ(f.sample_time, kT);
  const double rho2 = std::exp(-2.0 * f.decay * kT);
  const auto& v = c.pdc()->ts_model->vertices();
  std::vector<linear::DiscreteModel> zoh;
  for (const auto& vertex : v) zoh.push_back(linear::ZeroOrderHold(vertex.A, vertex.B, kT));
  const auto G = [&](size_t i, size_t j) -> MatrixXd { return zoh[i].Ad - zoh[i].Bd * f.F[j]; };
  const MatrixXd P = f.P;
  const double scale = P.norm();
  for (size_t i = 0; i < v.size(); ++i) {
    EXPECT_LT(LargestEigenvalue(G(i, i).transpose() * P * G(i, i) - rho2 * P), 0.0) << i;
    for (size_t j = i + 1; j < v.size(); ++j) {
      const MatrixXd S = 0.5 * (G(i, j) + G(j, i));
      EXPECT_LE(LargestEigenvalue(S.transpose() * P * S - rho2 * P), 1e-9 * scale) << i << j;
    }
  }
}

// V(x) = x' P x along x_{k+1} = sum h_i h_j G_ij x_k (the discretised TS model of the arm,
// premises from x_k) never exceeds rho^{2k} V(x_0).
TEST(DiscreteDesignTest, DiscreteFuzzyLoopsDecayAtTheCertifiedRadius) {
  const ControllerDesign& c = *FuzzyDesigns().FindController("dpdc");
  const ObserverDesign& o = *FuzzyDesigns().FindObserver("dts");
  ASSERT_TRUE(c.ok() && o.ok());
  const fuzzy::TsModel& m = *c.pdc()->ts_model;
  const fuzzy::FuzzyDesign& f = c.pdc()->fuzzy;
  const fuzzy::FuzzyDesign& g = o.ts_observer()->fuzzy;
  std::vector<linear::DiscreteModel> zoh;
  for (const auto& vertex : m.vertices()) {
    zoh.push_back(linear::ZeroOrderHold(vertex.A, vertex.B, kT));
  }
  MatrixXd C = MatrixXd::Zero(2, 4);
  C(0, 0) = C(1, 1) = 1.0;
  const size_t r = zoh.size();
  std::vector<double> h(r);
  for (const Vector4d& start : {Vector4d(0.3, 0.0, 0.0, 0.0), Vector4d(-0.1, 0.25, 0.5, -0.5)}) {
    Vector4d x = start, e = start;
    const double rho2_c = std::exp(-2.0 * f.decay * kT), rho2_o = std::exp(-2.0 * g.decay * kT);
    const double Vc0 = x.dot(f.P * x), Vo0 = e.dot(g.P * e);
    double worst_c = 0.0, worst_o = 0.0;
    for (int k = 1; k <= 300; ++k) {
      m.Weights(x, h.data());
      Vector4d x_next = Vector4d::Zero(), e_next = Vector4d::Zero();
      for (size_t i = 0; i < r; ++i) {
        e_next += h[i] * (zoh[i].Ad - g.K[i] * C) * e;
        for (size_t j = 0; j < r; ++j) {
          x_next += h[i] * h[j] * (zoh[i].Ad - zoh[i].Bd * f.F[j]) * x;
        }
      }
      x = x_next;
      e = e_next;
      worst_c = std::max(worst_c, x.dot(f.P * x) / (std::pow(rho2_c, k) * Vc0));
      worst_o = std::max(worst_o, e.dot(g.P * e) / (std::pow(rho2_o, k) * Vo0));
    }
    EXPECT_LE(worst_c, 1.0 + 1e-9);
    EXPECT_LE(worst_o, 1.0 + 1e-9);
    EXPECT_LT(x.norm(), 0.5 * start.norm()) << "the controller's loop decays";
  }
}

}  // namespace
}  // namespace armctl::study
