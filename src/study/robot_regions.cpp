#include "armctl/study/robot_regions.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>

#include "armctl/cluster/archive.hpp"
#include "armctl/study/closed_loop.hpp"
#include "armctl/study/simulate.hpp"
#include "armctl/study/strategies.hpp"
#include "robot_runs.hpp"

namespace armctl::study {

namespace {

constexpr int kMaxRobotSamples = 1'000'000;
// The smallest half-widths of the box: the thesis's TS box for the 2-link arm is 0.5 rad and
// 3.5 rad/s; beyond the scenario's own starts, by half again.
constexpr double kAngleFloor = 0.5;     // rad
constexpr double kVelocityFloor = 2.0;  // rad/s
constexpr double kBeyondStarts = 1.5;

constexpr const char* kNoCertificate =
    "no certified set on a [robot]: armctl's certificates rest on the 2-link arm's exact TS "
    "embedding (an LQR's Riccati level set is certified on it too)";

void RequireOptions(const scenario::Scenario& s, const RoaOptions& o) {
  if (!s.robot) throw std::invalid_argument("regions of a [robot]: the scenario has no [robot]");
  if (!(o.samples >= 1 && o.samples <= kMaxRobotSamples)) {
    throw std::invalid_argument(
        fmt::format("samples: must be in [1, {}] (got {})", kMaxRobotSamples, o.samples));
  }
  if (!(o.t_end > 0.0 && o.t_end <= 100.0)) {
    throw std::invalid_argument(fmt::format("t_end: must be in (0, 100] s (got {})", o.t_end));
  }
  if (!(o.converged_radius > 0.0)) throw std::invalid_argument("converged_radius: must be > 0");
  if (o.plant != scenario::PlantKind::kNonlinear) {
    throw std::invalid_argument(
        "plant: a [robot]'s regions are sampled on the nonlinear chain (\"nonlinear\") only");
  }
}

// A strategy whose region is sampled, with its designs.
struct Selection {
  Strategy strategy;
  const ControllerDesign* controller = nullptr;
  const ObserverDesign* observer = nullptr;
};

// The strategies of RegionStrategies, each designed.
std::vector<Selection> Selected(const scenario::Scenario& s, const RoaOptions& o,
                                const DesignSet& designs) {
  std::vector<Selection> out;
  for (const Strategy& st : RegionStrategies(s, o.only)) {
    if (const auto why = MissingDesign(designs, st.controller, st.observer)) {
      throw std::invalid_argument(fmt::format("only: \"{}\" was not designed: {}", st.name, *why));
    }
    out.push_back({st, designs.FindController(st.controller),
                   st.observer ? designs.FindObserver(*st.observer) : nullptr});
  }
  return out;
}

// The box about `center`: the scenario's starts of this controller and half as far again, at
// least the floors.
Eigen::VectorXd BoxAbout(const scenario::Scenario& s, const std::string& controller,
                         const Eigen::VectorXd& center) {
  const Eigen::Index n = center.size() / 2;
  Eigen::VectorXd box(center.size());
  box.head(n).setConstant(kAngleFloor);
  box.tail(n).setConstant(kVelocityFloor);
  for (const auto& spec : s.simulations) {
    if (spec.controller != controller) continue;
    box = box.cwiseMax(kBeyondStarts * (spec.x0 - center).cwiseAbs());
  }
  return box;
}

// A uniform state in the box, its angles clipped to the joints' travel.
Eigen::VectorXd Draw(const model::SerialChain& chain, const Eigen::VectorXd& center,
                     const Eigen::VectorXd& box, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::VectorXd x(center.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = center(i) + box(i) * unit(rng);
  for (size_t i = 0; i < chain.joints.size(); ++i) {
    const model::JointLimits& l = chain.joints[i].limits;
    const auto k = static_cast<Eigen::Index>(i);
    if (l.lower) x(k) = std::max(x(k), *l.lower);
    if (l.upper) x(k) = std::min(x(k), *l.upper);
  }
  return x;
}

// The sample's run: the first simulation's limits and period (or none), from x0, t_end long; a
// pair's estimate from the operating point.
scenario::SimulationSpec SampleSpec(const scenario::Scenario& s, const Selection& st,
                                    const RoaOptions& o) {
  const ControllerDesign& c = *st.controller;
  const scenario::SimulationSpec* first = st.strategy.first;
  scenario::SimulationSpec spec;
  if (first != nullptr) {
    spec.options.sampling = first->options.sampling;
    spec.options.rel_tol = first->options.rel_tol;
    spec.options.abs_tol = first->options.abs_tol;
    spec.joint_torque_limit = first->joint_torque_limit;
  } else {
    spec.joint_torque_limit = s.robot->efforts();  // a joint without one free, as in every run
  }
  spec.name = c.name + "_region";
  spec.plant = scenario::PlantKind::kNonlinear;
  spec.controller = c.name;
  if (st.observer != nullptr) {
    spec.observer = st.observer->name;
    spec.xhat0 = c.linearization.x0;
  }
  spec.options.t_end = o.t_end;
  spec.options.output_dt = std::min(1e-2, o.t_end);
  return spec;
}

}  // namespace

std::vector<RobotRegion> SampleRobotRegions(const scenario::Scenario& s, const RoaOptions& o,
                                            const DesignSet& designs,
                                            const cluster::Cluster& cluster) {
  RequireOptions(s, o);
  std::vector<RobotRegion> regions;
  for (const Selection& st : Selected(s, o, designs)) {
    const auto t0 = std::chrono::steady_clock::now();
    RobotRegion r;
    r.name = st.strategy.name;
    r.controller = st.controller->name;
    if (st.observer != nullptr) r.observer = st.observer->name;
    r.center = st.controller->linearization.x0;
    r.box = BoxAbout(s, r.controller, r.center);
    r.certified_reason = kNoCertificate;
    const ControlLaw law = st.controller->law();
    const auto* mpc = std::get_if<MpcLaw>(&law);
    const control::MpcResult* linear =
        mpc != nullptr && st.observer == nullptr ? mpc->linear : nullptr;
    if (linear != nullptr) r.terminal_set = control::TerminalSetOf(*linear);
    std::mt19937_64 rng(o.seed);
    r.samples.resize(static_cast<size_t>(o.samples));
    for (RobotRegionSample& sample : r.samples)
      sample.x0 = Draw(s.robot->chain, r.center, r.box, rng);
    const scenario::SimulationSpec base = SampleSpec(s, st, o);
    const auto plant = internal::BuildRobotPlant(s, base);  // the chain's own: nothing to share
    const std::vector<size_t> mine = cluster::JobsOf(r.samples.size(), cluster);
    cluster::Phase(cluster, [&] {
      ParallelFor(mine.size(), o.threads, [&](size_t j) {
        const size_t k = mine[j];
        scenario::SimulationSpec spec = base;
        spec.x0 = r.samples[k].x0;
        SimulationRun run;
        run.spec = &spec;
        internal::RobotPlant& own = *plant;
        internal::RunOnRobot(designs, own, &run);
        const RunEnd end = ClassifyRun(run.result, r.center, o.converged_radius);
        r.samples[k].outcome = end.outcome;
        r.samples[k].time_to_converge = end.time_to_converge;
        if (linear != nullptr) {
          r.samples[k].model_certified =
              control::TerminalSetCertifies(*linear, *r.terminal_set, r.samples[k].x0);
        }
      });
    });
    cluster::GatherShares(cluster, [&](int rank, auto&& archive) {
      for (const size_t k : cluster::JobsOf(r.samples.size(), rank, cluster.size())) {
        archive(r.samples[k].outcome, r.samples[k].time_to_converge, r.samples[k].model_certified);
      }
    });
    for (const RobotRegionSample& x : r.samples) {
      r.converged += x.outcome == RoaOutcome::kConverged;
      r.model_certified += x.model_certified;
      r.model_certified_unconverged += x.model_certified && x.outcome != RoaOutcome::kConverged;
    }
    r.sample_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    regions.push_back(std::move(r));
  }
  return regions;
}

std::string RobotRegionsCsv(const std::vector<RobotRegion>& regions) {
  std::string out = "entry";
  const Eigen::Index n = regions.empty() ? 0 : regions.front().center.size() / 2;
  for (Eigen::Index i = 1; i <= n; ++i) out += fmt::format(",q{}", i);
  for (Eigen::Index i = 1; i <= n; ++i) out += fmt::format(",dq{}", i);
  out += ",outcome,time_to_converge\n";
  for (const RobotRegion& r : regions) {
    for (const RobotRegionSample& sample : r.samples) {
      out += r.name;
      for (Eigen::Index i = 0; i < sample.x0.size(); ++i) out += fmt::format(",{}", sample.x0(i));
      out += fmt::format(
          ",{},{}\n", ToString(sample.outcome),
          sample.time_to_converge ? fmt::format("{}", *sample.time_to_converge) : std::string());
    }
  }
  return out;
}

}  // namespace armctl::study
