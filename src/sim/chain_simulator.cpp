#include "armctl/sim/chain_simulator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "armctl/demand.hpp"
#include "armctl/linear/discretization.hpp"

namespace armctl::sim {

namespace odeint = boost::numeric::odeint;

bool ChainSimulationOptions::Validate(int dof, std::string* why) const {
  const auto fail = [why](const char* field, const std::string& reason) {
    if (why != nullptr) *why = fmt::format("{}: {}", field, reason);
    return false;
  };
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(t_end)) return fail("t_end", fmt::format("must be > 0 (got {})", t_end));
  if (!positive(output_dt) || output_dt > t_end) {
    return fail("output_dt", fmt::format("must be in (0, t_end] (got {})", output_dt));
  }
  if (t_end / output_dt + 1.0 > SimulationOptions::kMaxOutputSamples) {
    return fail("output_dt", "more than 1e6 output samples");
  }
  if (!positive(rel_tol)) return fail("rel_tol", fmt::format("must be > 0 (got {})", rel_tol));
  if (!positive(abs_tol)) return fail("abs_tol", fmt::format("must be > 0 (got {})", abs_tol));
  if (!positive(state_bound)) {
    return fail("state_bound", fmt::format("must be > 0 (got {})", state_bound));
  }
  if (max_steps < 1) return fail("max_steps", fmt::format("must be >= 1 (got {})", max_steps));
  if (sample_time && !(positive(*sample_time) && *sample_time <= t_end)) {
    return fail("sample_time", fmt::format("must be in (0, t_end] (got {})", *sample_time));
  }
  if (!(std::isfinite(delay) && delay >= 0.0 && delay <= sample_time.value_or(0.0))) {
    return fail("delay", sample_time ? fmt::format("must be in [0, sample_time = {}] (got {})",
                                                   *sample_time, delay)
                                     : std::string("only a digital controller (sample_time) has "
                                                   "one"));
  }
  if (delay_is_solve_time && (!sample_time || delay != 0.0)) {
    return fail("delay_is_solve_time", "a digital controller's, without a fixed delay");
  }
  if (disturbances.size() > kMaxDisturbances) {
    return fail("disturbances",
                fmt::format("at most {} per run (got {})", kMaxDisturbances, disturbances.size()));
  }
  for (size_t i = 0; i < disturbances.size(); ++i) {
    const JointDisturbance& d = disturbances[i];
    const std::string field = fmt::format("disturbance[{}]", i + 1);
    if (d.joint < 0 || d.joint >= dof) {
      return fail(field.c_str(),
                  fmt::format("joint {} is not one of the arm's {} joints", d.joint + 1, dof));
    }
    if (!(std::isfinite(d.start) && d.start >= 0.0)) {
      return fail(field.c_str(), fmt::format("start must be >= 0 s (got {})", d.start));
    }
    if (!(d.duration > 0.0)) {
      return fail(field.c_str(), fmt::format("duration must be > 0 s (got {})", d.duration));
    }
    if (!(std::isfinite(d.torque) && std::abs(d.torque) <= kMaxDisturbance)) {
      return fail(field.c_str(), fmt::format("torque must be finite, |torque| <= {:g} (got {})",
                                             kMaxDisturbance, d.torque));
    }
  }
  if (plant_change) {
    if (!(std::isfinite(plant_change->start) && plant_change->start >= 0.0 &&
          plant_change->start <= t_end)) {
      return fail("plant_change",
                  fmt::format("start must be in [0, t_end] (got {})", plant_change->start));
    }
    if (plant_change->arm.dof() != dof) {
      return fail("plant_change",
                  fmt::format("the arm has {} joints, the plant {}", plant_change->arm.dof(), dof));
    }
  }
  if (!(std::isfinite(sensor.q_resolution) && sensor.q_resolution >= 0.0)) {
    return fail("sensor.q_resolution", fmt::format("must be >= 0 (got {})", sensor.q_resolution));
  }
  const Eigen::VectorXd& noise = sensor.noise_std;
  const bool noisy = noise.size() > 0 && noise.cwiseAbs().maxCoeff() > 0.0;
  if (noise.size() > 0 && !(noise.allFinite() && noise.minCoeff() >= 0.0)) {
    return fail("sensor.noise_std", "every entry must be >= 0 and finite");
  }
  if (noisy && noise.size() != 2L * dof) {
    return fail("sensor.noise_std",
                fmt::format("needs {} entries, one per state (got {})", 2 * dof, noise.size()));
  }
  if (noisy && sensor.velocity == VelocitySource::kDifference && noise.tail(dof).norm() > 0.0) {
    return fail("sensor.noise_std",
                "velocities differenced from the angles have no noise of their own: the last "
                "n entries must be 0");
  }
  if (torque_limit) {
    if (torque_limit->size() != dof) {
      return fail("torque_limit",
                  fmt::format("needs {} entries (got {})", dof, torque_limit->size()));
    }
    for (int i = 0; i < dof; ++i) {  // +inf: that joint unlimited
      if (!((*torque_limit)(i) > 0.0)) {
        return fail("torque_limit",
                    fmt::format("entry {} must be > 0 (got {})", i + 1, (*torque_limit)(i)));
      }
    }
  }
  return true;
}

ChainSimulationResult& ChainSimulationResult::Finish(SimulationStatus end, std::string why,
                                                     Eigen::Index recorded) {
  status = end;
  message = std::move(why);
  t.conservativeResize(recorded);
  x.conservativeResize(recorded, Eigen::NoChange);
  u.conservativeResize(recorded, Eigen::NoChange);
  if (xhat.size() > 0) xhat.conservativeResize(recorded, Eigen::NoChange);
  if (w.size() > 0) w.conservativeResize(recorded, Eigen::NoChange);
  return *this;
}

namespace {

using ChainState = std::vector<double>;

// A digital controller's own state became NaN or infinite at a sample (SimulateChain ends the
// run as diverged).
struct NonFiniteLawState {
  double t;
};

std::string LawStateDiverged(double t) {
  return fmt::format("diverged at t = {:.6g} s: the controller's own state is no longer finite", t);
}

// True when `lin` is a linearisation of a chain of n joints.
bool Fits(const linear::ArmLinearization& lin, Eigen::Index n) {
  return lin.sys.A.rows() == 2 * n && lin.sys.A.cols() == 2 * n && lin.sys.B.rows() == 2 * n &&
         lin.sys.B.cols() == n && lin.x0.size() == 2 * n && lin.u0.size() == n;
}

void RequireObserver(const ChainObserver& obs, Eigen::Index n) {
  if (obs.model == nullptr || obs.L == nullptr || !Fits(*obs.model, n) || obs.L->rows() != 2 * n ||
      obs.L->cols() != n || obs.xhat0.size() != 2 * n) {
    throw std::invalid_argument(fmt::format("observer: not of the chain's {} joints", n));
  }
}

// The parts' sizes against the chain's n.
void RequireParts(const ChainLoopParts& parts, Eigen::Index n) {
  if (parts.linear != nullptr && !Fits(*parts.linear, n)) {
    throw std::invalid_argument(fmt::format("linear plant: not of the chain's {} joints", n));
  }
  if (parts.observer) RequireObserver(*parts.observer, n);
}

// The right-hand side, with its working vectors. The state is [x], [x; xhat] with an observer,
// and the controller's own state w after them in a continuous loop (a digital controller holds
// its w between samples).
class ChainLoop {
 public:
  ChainLoop(model::ChainDynamics& dynamics, ChainController& controller,
            const ChainSimulationOptions& o, const ChainLoopParts& parts)
      : dyn_(&dynamics),
        ctl_(controller),
        disturbances_(o.disturbances),
        limit_(o.torque_limit),
        parts_(parts),
        n_(dynamics.dof()),
        delay_(o.delay),
        delay_is_solve_time_(o.delay_is_solve_time),
        sample_time_(o.sample_time.value_or(0.0)) {
    x_.resize(2 * n_), q_.resize(n_), qd_.resize(n_), qdd_.resize(n_);
    xhat_.resize(2 * n_), reading_.resize(n_), net_.resize(n_), measured_.resize(2 * n_);
    u_ = Eigen::VectorXd::Zero(n_);  // a digital loop applies none until its first torque
    command_.setZero(n_);
    pending_.setZero(n_);
    if (o.sample_time) sensor_.emplace(o.sensor, *o.sample_time, n_);
    ReadFriction();
    disturbance_.setZero(n_);
    m_ = controller.state_size();
    w_ = controller.InitialState();
    if (w_.size() != m_) {
      throw std::invalid_argument(
          fmt::format("controller: its initial state has {} entries, not its {}", w_.size(), m_));
    }
    wdot_.resize(m_);
  }

  // The size of the integrated state.
  Eigen::Index size() const { return observer_size() + (sample_time_ > 0.0 ? 0 : m_); }
  // Where w starts in the integrated state (a continuous loop's).
  Eigen::Index observer_size() const { return parts_.observer ? 4 * n_ : 2 * n_; }
  // The controller's state: integrated, or held by a digital controller.
  Eigen::Index law_state_size() const { return m_; }
  const Eigen::VectorXd& law_state() const { return w_; }
  // The integrated state's start: x0, xhat0, w0.
  std::vector<double> Start(const Eigen::VectorXd& x0) const {
    std::vector<double> z(x0.data(), x0.data() + 2 * n_);
    if (parts_.observer) {
      z.insert(z.end(), parts_.observer->xhat0.data(), parts_.observer->xhat0.data() + 2 * n_);
    }
    if (sample_time_ == 0.0) z.insert(z.end(), w_.data(), w_.data() + m_);
    return z;
  }
  // The law's state at the integrated state z (a continuous loop's part of z, else the held w).
  const Eigen::VectorXd& LawStateAt(const double* z) {
    if (sample_time_ == 0.0 && m_ > 0)
      w_ = Eigen::Map<const Eigen::VectorXd>(z + observer_size(), m_);
    return w_;
  }

  // A digital controller's sample at t, the loop's state z there: the sensors read (the angles
  // read are the observer's measurement until the next sample), the law's torque on the reading
  // (or xhat), clamped, applied now or, with a delay, at t + delay.
  void Sample(double t, const double* z) {
    sampled_ = true;
    x_ = Eigen::Map<const Eigen::VectorXd>(z, 2 * n_);
    sensor_->Measure(x_, measured_);
    reading_ = measured_.head(n_);
    const Eigen::VectorXd& seen =
        parts_.observer ? (xhat_ = Eigen::Map<const Eigen::VectorXd>(z + 2 * n_, 2 * n_))
                        : measured_;
    if (m_ > 0 && sampled_before_) {
      // w_k = w_{k-1} + T w'(t_{k-1}): forward Euler at the controller's period.
      w_ += sample_time_ * wdot_;
      if (!w_.allFinite()) throw NonFiniteLawState{t};
    }
    Compute(t, seen, command_);
    if (m_ > 0) {
      ctl_.Rate(t, seen, w_, wdot_);
      RequireRateSize();
    }
    sampled_before_ = true;
    double delay = delay_;
    if (delay_is_solve_time_) {
      const double solve = ctl_.last_solve_seconds().value_or(0.0);
      if (solve > sample_time_) ++late_;
      delay = std::clamp(solve, 0.0, sample_time_);
    }
    if (delay > 0.0) {
      pending_ = command_;
      arrival_ = t + delay;
    } else {
      u_ = command_;
    }
  }
  // Samples whose solve took longer than the period (delay_is_solve_time).
  long late_samples() const { return late_; }

  // When the pending torque arrives (a delayed digital controller's), or none.
  std::optional<double> arrival() const { return arrival_; }
  // The pending torque becomes the applied one.
  void Arrive() {
    u_ = pending_;
    arrival_.reset();
  }

  // The clamped torque at (t, x); the applied one in a digital loop.
  const Eigen::VectorXd& Torque(double t, const Eigen::VectorXd& x) {
    if (sample_time_ > 0.0) return u_;
    Compute(t, x, u_);
    return u_;
  }

  // The torque at the integrated state z: the law on x, or on xhat with an observer.
  const Eigen::VectorXd& TorqueAt(double t, const double* z) {
    LawStateAt(z);
    if (parts_.observer) {
      xhat_ = Eigen::Map<const Eigen::VectorXd>(z + 2 * n_, 2 * n_);
      return Torque(t, xhat_);
    }
    x_ = Eigen::Map<const Eigen::VectorXd>(z, 2 * n_);
    return Torque(t, x_);
  }

  long evaluations() const { return evaluations_; }

  // From now on the plant is `changed` (PlantChange). Its friction stays the joints' (a payload
  // changes the masses, not the bearings), velocity scales included.
  void ChangePlant(model::ChainDynamics& changed) { dyn_ = &changed; }

  // The disturbances acting from t on (the run's loop calls it at t = 0 and at every edge, so
  // that the right-hand side never switches within a step).
  void SetDisturbances(double t) {
    disturbed_ = false;
    disturbance_.setZero();
    for (const JointDisturbance& d : disturbances_) {
      const double end = d.start + d.duration;
      if (t >= d.start * (1.0 - 1e-12) && t < end * (1.0 - 1e-12)) {
        disturbance_(d.joint) += d.torque;
        disturbed_ = true;
      }
    }
  }

  void operator()(const ChainState& z, ChainState& dz, double t) {
    ++evaluations_;
    x_ = Eigen::Map<const Eigen::VectorXd>(z.data(), 2 * n_);
    TorqueAt(t, z.data());
    Eigen::Map<Eigen::VectorXd> out(dz.data(), 2 * n_);
    // The torque on the joints: the motor's, and the disturbances acting since the last edge.
    const Eigen::VectorXd& applied = disturbed_ ? (net_ = u_ + disturbance_) : u_;
    if (const linear::ArmLinearization* lin = parts_.linear) {
      out.noalias() = lin->sys.A * (x_ - lin->x0);
      out.noalias() += lin->sys.B * (applied - lin->u0);
    } else {
      q_ = x_.head(n_);
      qd_ = x_.tail(n_);
      if (has_coulomb_) {
        net_ = applied -
               coulomb_.cwiseProduct(qd_.cwiseQuotient(coulomb_scale_).array().tanh().matrix());
        dyn_->ForwardDynamics(q_, qd_, net_, qdd_);
      } else {
        dyn_->ForwardDynamics(q_, qd_, applied, qdd_);
      }
      out.head(n_) = qd_;
      out.tail(n_) = qdd_;
    }
    if (const auto& obs = parts_.observer) {
      // xhat' = A (xhat - x0) + B (u - u0) + L (q - qhat), q the plant's own or, in a digital
      // loop, the last sample's reading.
      const linear::ArmLinearization& m = *obs->model;
      Eigen::Map<Eigen::VectorXd> dxhat(dz.data() + 2 * n_, 2 * n_);
      dxhat.noalias() = m.sys.A * (xhat_ - m.x0);
      dxhat.noalias() += m.sys.B * (u_ - m.u0);
      if (sampled_) {
        dxhat.noalias() += *obs->L * (reading_ - xhat_.head(n_));
      } else {
        dxhat.noalias() += *obs->L * (x_.head(n_) - xhat_.head(n_));
      }
    }
    if (m_ > 0 && sample_time_ == 0.0) {
      // The controller's own state, integrated with the plant: on xhat with an observer.
      ctl_.Rate(t, parts_.observer ? xhat_ : x_, w_, wdot_);
      RequireRateSize();
      Eigen::Map<Eigen::VectorXd>(dz.data() + observer_size(), m_) = wdot_;
    }
  }

 private:
  // The plant's Coulomb friction, from its chain.
  void ReadFriction() {
    coulomb_.resize(n_);
    for (Eigen::Index i = 0; i < n_; ++i) {
      coulomb_(i) = dyn_->chain().joints[static_cast<size_t>(i)].friction;
    }
    has_coulomb_ = (coulomb_.array() > 0.0).any();
    if (has_coulomb_) coulomb_scale_ = model::CoulombVelocityScales(*dyn_);
  }

  model::ChainDynamics* dyn_;
  ChainController& ctl_;
  const std::vector<JointDisturbance>& disturbances_;
  Eigen::VectorXd disturbance_;
  bool disturbed_ = false;
  const std::optional<Eigen::VectorXd>& limit_;
  const ChainLoopParts& parts_;
  Eigen::Index n_;
  // The law's torque at (t, x), of the chain's size, clamped to the limits.
  void Compute(double t, const Eigen::VectorXd& x, Eigen::VectorXd& out) {
    ctl_.Torque(t, x, w_, out);
    if (out.size() != n_) {
      throw std::invalid_argument(
          fmt::format("law: wrote {} torques, the chain has {} joints", out.size(), n_));
    }
    if (limit_) out = out.cwiseMax(-*limit_).cwiseMin(*limit_);
  }

  void RequireRateSize() const {
    if (wdot_.size() != m_) {
      throw std::invalid_argument(
          fmt::format("controller: wrote {} state rates, its state has {}", wdot_.size(), m_));
    }
  }

  Eigen::VectorXd x_, u_, q_, qd_, qdd_, xhat_, reading_, net_, measured_, command_, pending_;
  bool sampled_before_ = false;  // a digital loop: w'(t_{k-1}) is in wdot_
  Eigen::Index m_ = 0;           // the controller's state size
  Eigen::VectorXd w_, wdot_;     // its state and rate
  double delay_;
  bool delay_is_solve_time_;
  double sample_time_;  // 0: a continuous loop
  long late_ = 0;
  std::optional<StateSensor> sensor_;
  std::optional<double> arrival_;
  Eigen::VectorXd coulomb_;        // each joint's Coulomb friction, N m (N)
  Eigen::VectorXd coulomb_scale_;  // and its velocity scale (CoulombVelocityScales)
  bool has_coulomb_ = false;
  bool sampled_ = false;  // a digital loop: the observer reads reading_
  long evaluations_ = 0;
};

}  // namespace

HeldObserverStep::HeldObserverStep(const ChainObserver& observer, double h) {
  if (observer.model == nullptr) throw std::invalid_argument("observer: no model");
  const Eigen::Index n = observer.model->u0.size();
  RequireObserver(observer, n);
  const linear::StateSpace& sys = observer.model->sys;
  Eigen::MatrixXd inputs(2 * n, 2 * n);
  inputs << sys.B, *observer.L;
  Eigen::MatrixXd closed = sys.A;  // A - L C, C = [I 0] reading the angles
  closed.leftCols(n) -= *observer.L;
  const linear::DiscreteModel held = linear::ZeroOrderHold(closed, inputs, h);
  phi_ = held.Ad;
  gamma_ = held.Bd;
  x0_ = observer.model->x0;
  u0_ = observer.model->u0;
  e_.resize(2 * n);
  w_.resize(2 * n);
}

void HeldObserverStep::Advance(const Eigen::VectorXd& u, const Eigen::VectorXd& y,
                               Eigen::VectorXd& xhat) {
  const Eigen::Index n = u0_.size();
  ARMCTL_DEMAND(u.size() == n && y.size() == n && xhat.size() == 2 * n,
                "HeldObserverStep: u, y and xhat of the observer's chain");
  e_ = xhat - x0_;
  w_ << u - u0_, y - x0_.head(n);
  xhat = x0_;
  xhat.noalias() += phi_ * e_;
  xhat.noalias() += gamma_ * w_;
}

void ChainController::Rate(double /*t*/, const Eigen::VectorXd& /*x*/, const Eigen::VectorXd& /*w*/,
                           Eigen::VectorXd& wdot) {
  wdot.resize(0);
}

ChainSimulationResult SimulateChain(model::ChainDynamics& dynamics, const ChainLaw& law,
                                    const Eigen::VectorXd& x0, const ChainSimulationOptions& o,
                                    const ChainLoopParts& parts) {
  LawController controller(law);
  return SimulateChain(dynamics, controller, x0, o, parts);
}

ChainSimulationResult SimulateChain(model::ChainDynamics& dynamics, ChainController& controller,
                                    const Eigen::VectorXd& x0, const ChainSimulationOptions& o,
                                    const ChainLoopParts& parts) {
  const Eigen::Index n = dynamics.dof();
  if (x0.size() != 2 * n) {
    throw std::invalid_argument(
        fmt::format("x0: needs {} entries (q then dq), got {}", 2 * n, x0.size()));
  }
  if (std::string why; !o.Validate(n, &why)) throw std::invalid_argument(why);
  RequireParts(parts, n);
  if (o.plant_change && parts.linear != nullptr) {
    throw std::invalid_argument("plant_change: the linear plant's arm does not change");
  }
  ChainLoop loop(dynamics, controller, o, parts);
  const Eigen::Index m = loop.law_state_size();
  const Eigen::Index size = loop.size();
  const int samples = static_cast<int>(std::floor(o.t_end / o.output_dt + 1e-9)) + 1;
  ChainSimulationResult out;
  out.t.resize(samples);
  out.x.resize(samples, 2 * n);
  out.u.resize(samples, n);
  if (parts.observer) out.xhat.resize(samples, 2 * n);
  if (m > 0) out.w.resize(samples, m);
  int recorded = 0;
  ChainState z = loop.Start(x0), at(static_cast<size_t>(size));
  const auto record = [&](double t, const ChainState& s) {
    out.t(recorded) = t;
    out.x.row(recorded) = Eigen::Map<const Eigen::RowVectorXd>(s.data(), 2 * n);
    if (parts.observer) {
      out.xhat.row(recorded) = Eigen::Map<const Eigen::RowVectorXd>(s.data() + 2 * n, 2 * n);
    }
    out.u.row(recorded) = loop.TorqueAt(t, s.data()).transpose();
    if (m > 0) out.w.row(recorded) = loop.law_state().transpose();
    ++recorded;
  };
  const auto finish = [&](SimulationStatus status, std::string message) {
    out.rhs_evaluations = loop.evaluations();
    out.late_samples = loop.late_samples();
    return out.Finish(status, std::move(message), recorded);
  };
  // Integrate, sampling the dense output on the grid; guard every accepted step. A digital
  // controller's instant (a sample, or a delayed torque's arrival) ends a step: the state there
  // from the dense output, the torque changed, the stepper restarted (the grid's points before
  // the instant recorded under the old torque).
  auto stepper =
      odeint::make_dense_output(o.abs_tol, o.rel_tol, odeint::runge_kutta_dopri5<ChainState>());
  const double T = o.sample_time.value_or(0.0);
  const double same = 1e-9 * T;  // instants this close are one (a delay of T lands on a sample)
  long instant = 0;              // the next sample is instant * T
  const auto next_instant = [&] {
    const double sample = static_cast<double>(instant) * T;
    const std::optional<double> arrival = loop.arrival();
    return arrival && *arrival < sample - same ? *arrival : sample;
  };
  // The disturbances' edges and the plant's change: the integrator stops at each.
  std::vector<double> events;
  for (const JointDisturbance& d : o.disturbances) {
    events.push_back(d.start);
    if (std::isfinite(d.duration)) events.push_back(d.start + d.duration);
  }
  std::optional<model::ChainDynamics> changed;
  if (o.plant_change) {
    changed.emplace(o.plant_change->arm);
    if (o.plant_change->start <= 0.0) loop.ChangePlant(*changed);
    events.push_back(o.plant_change->start);
  }
  std::erase_if(events, [&](double e) { return !(e > 0.0 && e < o.t_end); });
  std::sort(events.begin(), events.end());
  size_t next_event = 0;
  loop.SetDisturbances(0.0);
  if (o.sample_time) {
    loop.Sample(0.0, z.data());
    instant = 1;
  }
  const double first_step = std::min(1e-4, o.sample_time.value_or(o.t_end));
  stepper.initialize(z, 0.0, first_step);
  record(0.0, z);
  while (recorded < samples) {
    const double t1 = stepper.do_step(std::ref(loop)).second;
    ++out.steps;
    // The plant's (and observer's) state within its bound; the controller's own, finite.
    const ChainState& now = stepper.current_state();
    for (size_t i = 0; i < now.size(); ++i) {
      const bool law_state = static_cast<Eigen::Index>(i) >= loop.observer_size();
      if (!std::isfinite(now[i]) || (!law_state && std::abs(now[i]) > o.state_bound)) {
        return finish(SimulationStatus::kDiverged,
                      law_state
                          ? LawStateDiverged(t1)
                          : fmt::format("diverged at t = {:.6g} s: the state left |x| <= {:g}", t1,
                                        o.state_bound));
      }
    }
    if (out.steps > o.max_steps) {
      return finish(SimulationStatus::kDiverged,
                    fmt::format("diverged at t = {:.6g} s: more than {} steps", t1, o.max_steps));
    }
    // The next instant the step must end at: a sample, a delayed torque's arrival, an event.
    constexpr double kNever = std::numeric_limits<double>::infinity();
    const double t_instant = o.sample_time ? next_instant() : kNever;
    const double t_event = next_event < events.size() ? events[next_event] : kNever;
    const double t_next = std::min(t_instant, t_event);
    const bool stop = t_next <= t1;
    const double t_stop = stop ? t_next : t1;
    while (recorded < samples && (stop ? recorded * o.output_dt < t_stop - 1e-12 * t_stop
                                       : recorded * o.output_dt <= t_stop)) {
      const double t = recorded * o.output_dt;
      stepper.calc_state(t, at);
      record(t, at);
    }
    if (stop) {
      stepper.calc_state(t_stop, at);
      bool edge = false;
      for (; next_event < events.size() && events[next_event] <= t_stop * (1.0 + 1e-12);
           ++next_event) {
        if (changed && events[next_event] == o.plant_change->start) loop.ChangePlant(*changed);
        edge = true;
      }
      if (edge) loop.SetDisturbances(t_stop);
      if (o.sample_time) {
        if (const auto arrival = loop.arrival(); arrival && *arrival <= t_stop + same) {
          loop.Arrive();
        }
        if (static_cast<double>(instant) * T <= t_stop + same) {
          try {
            loop.Sample(t_stop, at.data());
          } catch (const NonFiniteLawState& e) {
            return finish(SimulationStatus::kDiverged, LawStateDiverged(e.t));
          }
          ++instant;
        }
      }
      // The restart's first step: the last one's, within the period and the run (a step whose
      // error estimate is exactly zero, at rest, would otherwise grow at every restart).
      const double step =
          std::min({stepper.current_time_step(), o.sample_time.value_or(kNever), o.t_end});
      stepper.initialize(at, t_stop, std::max(step, 1e-12));
    }
  }
  return finish(SimulationStatus::kOk, "");
}

}  // namespace armctl::sim
