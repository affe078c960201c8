#include "armctl/study/identification.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "armctl/demand.hpp"
#include "armctl/model/arm_dynamics.hpp"
#include "armctl/model/base_parameters.hpp"
#include "armctl/model/chain_dynamics.hpp"
#include "armctl/mujoco/mujoco_chain.hpp"
#include "armctl/mujoco/mujoco_plant.hpp"
#include "armctl/sim/chain_simulator.hpp"
#include "armctl/sim/sampling.hpp"
#include "armctl/study/design.hpp"

namespace armctl::study {

namespace {

// The true arm's plant, advanced by whole physics steps with the torque held.
class TestPlant {
 public:
  TestPlant(const scenario::IdentificationSpec& spec, const model::ArmParameters& arm)
      : arm_(arm), h_(spec.mujoco_timestep) {
    if (spec.plant == scenario::PlantKind::kMujoco) {
      mujoco_ = std::make_unique<mujoco::MujocoPlant>(
          std::make_shared<const mujoco::MujocoModel>(arm, spec.mujoco_timestep));
    }
  }

  void Reset(const model::Vector4d& x0) {
    x_ = x0;
    if (mujoco_) mujoco_->Reset(x0);
  }

  // `steps` physics steps with u held: MuJoCo's RK4, or RK4 on the Euler-Lagrange model.
  void Advance(const Eigen::Vector2d& u, long steps) {
    for (long i = 0; i < steps; ++i) {
      if (mujoco_) {
        std::string error;
        if (!mujoco_->Step(u, &x_, &error)) {
          throw std::runtime_error("identification test: the plant failed (" + error + ")");
        }
        continue;
      }
      const auto f = [&](const model::Vector4d& x) { return model::ForwardDynamics(arm_, x, u); };
      const model::Vector4d k1 = f(x_), k2 = f(x_ + h_ / 2 * k1), k3 = f(x_ + h_ / 2 * k2),
                            k4 = f(x_ + h_ * k3);
      x_ += h_ / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    if (!x_.allFinite()) throw std::runtime_error("identification test: the plant diverged");
  }

  const model::Vector4d& state() const { return x_; }

 private:
  model::ArmParameters arm_;
  double h_;
  std::unique_ptr<mujoco::MujocoPlant> mujoco_;
  model::Vector4d x_ = model::Vector4d::Zero();
};

// Step 4: the simulations designed on each arm, every one run on the true arm.
void CompareDesigns(const scenario::Scenario& s, IdentificationStudy* st, unsigned threads) {
  st->on_nominal = std::make_shared<const scenario::Scenario>(DesignedOn(s, s.plant, st->true_arm));
  st->on_identified = std::make_shared<const scenario::Scenario>(
      DesignedOn(s, *st->identification.arm, st->true_arm));
  st->on_truth =
      std::make_shared<const scenario::Scenario>(DesignedOn(s, st->true_arm, st->true_arm));
  const auto run = [threads](const scenario::Scenario& on) {
    return RunSimulations(on, DesignAll(on), {}, threads);
  };
  std::vector<SimulationRun> nominal = run(*st->on_nominal);
  std::vector<SimulationRun> identified = run(*st->on_identified);
  std::vector<SimulationRun> truth = run(*st->on_truth);
  for (size_t i = 0; i < nominal.size(); ++i) {
    st->runs.push_back({nominal[i].spec->name, std::move(nominal[i]), std::move(identified[i]),
                        std::move(truth[i])});
  }
}

// The excitation search the table asks for.
ident::ExcitationOptions ExcitationOptionsOf(const scenario::IdentificationSpec& spec) {
  ident::ExcitationOptions options;
  options.duration = spec.duration;
  options.harmonics = spec.harmonics;
  options.sample_time = spec.sampling.sample_time;
  options.starts = spec.starts;
  options.evaluations = spec.evaluations;
  return options;
}

// What the robot's test recorded at each sample: the angles read and the torque computed.
struct RobotTestLog {
  std::vector<Eigen::VectorXd> read, torque, reference;
  long saturated = 0;  // samples at which a motor was at its effort
};

// The test's digital computed-torque law on the chain's model at the reference of t, on the
// state y the simulator's sensor read (spec.sampling.sensor: quantised, noisy, velocities
// measured or differenced), within the motors' efforts where the file gives them (a drive
// saturates; the torque it applied is the one recorded); each sample's reading, torque and
// reference logged.
sim::ChainLaw RobotTestLaw(const scenario::IdentificationSpec& spec,
                           const ident::FourierTrajectory& reference, model::ChainDynamics& model,
                           const std::optional<Eigen::VectorXd>& efforts, RobotTestLog* log) {
  const double wn = spec.tracking_bandwidth;
  return [wn, &reference, &model, efforts, log, M = Eigen::MatrixXd(), tau = Eigen::VectorXd()](
             double t, const Eigen::VectorXd& y, Eigen::VectorXd& u) mutable {
    const Eigen::Index n = y.size() / 2;
    const ident::FourierTrajectory::Point ref = reference.At(t);
    model.InverseDynamics(ref.q, ref.qd, ref.qdd, tau);
    model.MassMatrix(ref.q, M);
    u = tau + M * (wn * wn * (ref.q - y.head(n)) + 2.0 * wn * (ref.qd - y.tail(n)));
    if (efforts) {
      if ((u.cwiseAbs() - *efforts).maxCoeff() > 0.0) ++log->saturated;
      u = u.cwiseMax(-*efforts).cwiseMin(*efforts);
    }
    log->read.push_back(y.head(n));
    log->torque.push_back(u);
    log->reference.push_back(ref.q);
  };
}

// Step 2 on a robot: the test on the file's arm in MuJoCo or on its nonlinear chain, one row per
// sample (the angles read, the torque averaged over the period centred on the sample).
ident::MotionData RecordRobotTest(const scenario::IdentificationSpec& spec,
                                  const scenario::RobotSpec& robot,
                                  const ident::Excitation& excitation,
                                  Eigen::VectorXd* tracking_error, long* saturated) {
  const model::SerialChain& chain = robot.chain;
  const double T = spec.sampling.sample_time;
  const long samples = std::lround(spec.periods * excitation.duration / T);
  const auto n = static_cast<Eigen::Index>(chain.joints.size());
  model::ChainDynamics model(chain), plant(chain);
  RobotTestLog log;
  const sim::ChainLaw law = RobotTestLaw(spec, excitation.trajectory, model, robot.efforts(), &log);
  // The rows are the law's own log; the run's output is its two ends only (a test may have
  // more samples than a run's output grid). Every sample restarts the integrator.
  sim::ChainSimulationOptions o;
  o.t_end = static_cast<double>(samples - 1) * T;
  o.output_dt = o.t_end;
  o.sample_time = T;
  o.sensor = spec.sampling.sensor;
  o.rel_tol = 1e-10;
  o.abs_tol = 1e-12;
  o.max_steps = std::max(o.max_steps, 100 * samples);
  const ident::FourierTrajectory::Point start = excitation.trajectory.At(0.0);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(2 * n);
  x0.head(n) = start.q;  // at rest at the start
  sim::ChainSimulationResult r;
  try {
    if (spec.plant == scenario::PlantKind::kMujoco) {
      mujoco::MujocoChain mj(mujoco::ChainMjcf(chain, spec.mujoco_timestep, false), chain.name);
      r = mj.Simulate(law, x0, o);
    } else {
      r = sim::SimulateChain(plant, law, x0, o);
    }
  } catch (const std::domain_error& e) {
    throw std::runtime_error(fmt::format("identification test: the plant failed ({})", e.what()));
  }
  if (!r.ok() || static_cast<long>(log.read.size()) < samples) {
    throw std::runtime_error(fmt::format("identification test: the plant failed ({})",
                                         r.ok() ? "fewer samples than the test" : r.message));
  }
  ident::MotionData data;
  data.source = "the identification test";
  data.t.resize(samples);
  data.q.resize(samples, n);
  data.u.resize(samples, n);
  *tracking_error = Eigen::VectorXd::Zero(n);
  for (long k = 0; k < samples; ++k) {
    const auto i = static_cast<size_t>(k);
    data.t(k) = static_cast<double>(k) * T;
    data.q.row(k) = log.read[i].transpose();
    data.u.row(k) =
        (k == 0 ? log.torque[i] : Eigen::VectorXd((log.torque[i - 1] + log.torque[i]) / 2.0))
            .transpose();
    *tracking_error = tracking_error->cwiseMax((log.reference[i] - log.read[i]).cwiseAbs());
  }
  *saturated = log.saturated;
  return data;
}

}  // namespace

namespace {

// What the fit cannot see, said with its flags: motors at their efforts during the test, and
// Coulomb friction the base parameters do not model.
void AddRobotTestFlags(const model::SerialChain& chain, const RobotIdentificationStudy& st,
                       std::vector<std::string>* flags) {
  if (st.saturated > 0) {
    flags->push_back(fmt::format(
        "a motor was at its effort at {} of {} samples: the tracking was poor there (the "
        "torques recorded are the ones applied)",
        st.saturated, st.data.t.size()));
  }
  const bool friction = std::any_of(chain.joints.begin(), chain.joints.end(),
                                    [](const model::ChainJoint& j) { return j.friction > 0.0; });
  if (friction) {
    flags->push_back(
        "the arm's file has Coulomb friction, which the base parameters do not model: the "
        "estimate absorbs it (biased)");
  }
}

}  // namespace

RobotIdentificationStudy RunRobotIdentificationStudy(const scenario::Scenario& s) {
  ARMCTL_DEMAND(s.robot && s.identification, "a [robot] scenario with [identification]");
  RobotIdentificationStudy st;
  st.spec = &*s.identification;
  const scenario::IdentificationSpec& spec = *st.spec;
  const model::SerialChain& chain = s.robot->chain;
  model::ChainDynamics dynamics(chain);
  st.base = ident::FindBaseParameters(dynamics);
  const ident::ExcitationModel model = ident::ChainExcitationModel(dynamics, st.base);

  // 1. The excitation, designed for the chain's base regressor within the limits.
  const ident::ExcitationOptions options = ExcitationOptionsOf(spec);
  st.excitation = ident::DesignExcitation(model, spec.limits, options);

  // 2, 3. The test, and its identification against the file's base parameters.
  st.data = RecordRobotTest(spec, *s.robot, st.excitation, &st.tracking_error, &st.saturated);
  st.identification = ident::IdentifyBase({st.data}, model.regressor, {});
  AddRobotTestFlags(chain, st, &st.identification.flags);
  st.truth = st.base.Of(model::ChainDynamicParameters(chain));
  st.error_in_std.resize(st.truth.size());
  for (Eigen::Index i = 0; i < st.truth.size(); ++i) {
    const double sd = st.identification.std(i);
    const double error = st.identification.value(i) - st.truth(i);
    st.error_in_std(i) = sd > 0.0 ? error / sd : std::numeric_limits<double>::infinity();
  }
  return st;
}

ident::MotionData RecordTest(const scenario::IdentificationSpec& spec,
                             const model::ArmParameters& plant, const model::ArmParameters& arm,
                             const ident::Excitation& excitation, Eigen::Vector2d* tracking_error) {
  const double T = spec.sampling.sample_time;
  const long steps = std::lround(T / spec.mujoco_timestep);
  const long samples = std::lround(spec.periods * excitation.duration / T);
  const double wn = spec.tracking_bandwidth;
  TestPlant test(spec, arm);
  sim::Sensor sensor(spec.sampling.sensor, T);

  ident::MotionData data;
  data.source = "the identification test";
  data.t.resize(samples);
  data.q.resize(samples, 2);
  data.u.resize(samples, 2);
  *tracking_error = Eigen::Vector2d::Zero();
  const ident::FourierTrajectory& reference = excitation.trajectory;
  const ident::FourierTrajectory::Point start = reference.At(0.0);
  test.Reset((model::Vector4d() << start.q, 0.0, 0.0).finished());  // at rest at the start
  Eigen::Vector2d previous = Eigen::Vector2d::Zero();
  for (long k = 0; k < samples; ++k) {
    // Read the encoders, compute the torque, record the row, hold the torque for a period.
    const double t = static_cast<double>(k) * T;
    const ident::FourierTrajectory::Point ref = reference.At(t);
    const model::Vector4d y = sensor.Measure(test.state());
    const Eigen::Vector2d e = ref.q - y.head<2>(), ed = ref.qd - y.tail<2>();
    const Eigen::Vector2d u = model::InverseDynamics(plant, ref.q, ref.qd, ref.qdd) +
                              model::MassMatrix(plant, ref.q) * (wn * wn * e + 2.0 * wn * ed);
    *tracking_error = tracking_error->cwiseMax((ref.q - test.state().head<2>()).cwiseAbs());
    data.t(k) = t;
    data.q.row(k) = y.head<2>().transpose();
    // The torque row: the mean over the period centred on the sample (the held torques before
    // and after it), as a current sensor averaging over one period reads it.
    data.u.row(k) = (k == 0 ? u : Eigen::Vector2d((previous + u) / 2.0)).transpose();
    previous = u;
    test.Advance(u, steps);
  }
  return data;
}

scenario::Scenario DesignedOn(const scenario::Scenario& s, const model::ArmParameters& arm,
                              const model::ArmParameters& true_arm) {
  scenario::Scenario on = s;
  on.plant = arm;
  for (auto& sim : on.simulations) sim.arm = true_arm;
  return on;
}

IdentificationStudy RunIdentificationStudy(const scenario::Scenario& s, unsigned threads) {
  scenario::RequireTwoLinkArm(s, "the identification study");
  IdentificationStudy st;
  st.spec = &*s.identification;
  const scenario::IdentificationSpec& spec = *st.spec;
  st.true_arm = spec.arm.value_or(s.plant);

  // 1. The excitation, designed on the model the test starts from.
  const ident::ExcitationOptions options = ExcitationOptionsOf(spec);
  st.excitation = ident::DesignExcitation(s.plant, spec.limits, options);

  // 2, 3. The test on the true arm, and its identification against the truth.
  st.data = RecordTest(spec, s.plant, st.true_arm, st.excitation, &st.tracking_error);
  st.identification = ident::Identify({st.data}, s.plant);
  st.truth = model::BaseOf(st.true_arm);
  for (int i = 0; i < model::kBaseParameterCount; ++i) {
    const double sd = st.identification.std(i);
    const double error = st.identification.value(i) - st.truth(i);
    st.error_in_std(i) = sd > 0.0 ? error / sd : std::numeric_limits<double>::infinity();
  }

  // 4. The designs on each arm, run on the true one.
  if (st.identification.ill_conditioned || !st.identification.arm) {
    st.skipped = fmt::format(
        "the test does not determine a physical arm ({})",
        st.identification.flags.empty() ? std::string("no arm") : st.identification.flags.front());
    return st;
  }
  CompareDesigns(s, &st, threads);
  return st;
}

}  // namespace armctl::study
