#include "armctl/study/identification.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "armctl/model/arm_dynamics.hpp"
#include "armctl/model/base_parameters.hpp"
#include "armctl/mujoco/mujoco_plant.hpp"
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

}  // namespace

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
  ident::ExcitationOptions options;
  options.duration = spec.duration;
  options.harmonics = spec.harmonics;
  options.sample_time = spec.sampling.sample_time;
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
