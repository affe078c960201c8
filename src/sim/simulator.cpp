#include "armctl/sim/simulator.hpp"

#include <fmt/format.h>

#include <array>
#include <boost/numeric/odeint.hpp>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <tuple>
#include <variant>

namespace armctl::sim {

namespace {

namespace odeint = boost::numeric::odeint;

// The integrated state: the plant's 4 numbers, then the observer's 4 (zero without one).
using State = std::array<double, 8>;
using model::Vector4d;

// Velocity-limit mode of each joint: 0 free, +1 / -1 held at +limit / -limit.
using Mode = std::array<int, 2>;

struct Loop;

// The digital controller of a sampled loop: when its instants fall, its sensor's last reading
// (the observer's measurement until the next sample) and the torque it holds.
struct DigitalController {
  SampleClock clock;
  Sensor sensor;
  Vector4d measured = Vector4d::Zero();
  // A discrete observer's estimate is updated here, from the previous sample's torque.
  const DiscreteObserver* discrete_observer = nullptr;
  bool sampled_once = false;
  Eigen::Vector2d commanded = Eigen::Vector2d::Zero();

  DigitalController(const Sampling& s, const Observer* observer)
      : clock(s),
        sensor(s.sensor, s.sample_time),
        discrete_observer(dynamic_cast<const DiscreteObserver*>(observer)) {}

  // Handles the instant clock.next(), where the loop's state is z: at a sample, the sensors
  // are read, a discrete observer updates its estimate (in z), and the controller computes its
  // torque from the reading (or the estimate).
  void Fire(const Loop& loop, State* z);
};

// The closed-loop right-hand side and the pieces shared by every integration path.
struct Loop {
  const OdePlant* plant;  // null for a stepped plant: Input() only
  const Controller* controller;
  const Observer* observer;
  const SimulationOptions& options;
  long* evaluations;
  DigitalController* digital = nullptr;  // set for a sampled loop
  Mode mode{0, 0};                       // changed only between steps, at located events

  // The controller's torque from the state it is given (the estimate with an observer), within
  // the torque limit.
  Eigen::Vector2d Command(const Vector4d& x, const Vector4d& xhat) const {
    if (controller == nullptr) return Eigen::Vector2d::Zero();
    Eigen::Vector2d u = controller->Control(observer != nullptr ? xhat : x);
    if (options.torque_limit) {
      u = u.cwiseMax(-*options.torque_limit).cwiseMin(*options.torque_limit);
    }
    return u;
  }

  // The torque the plant sees: commanded continuously, or held by the digital controller.
  Eigen::Vector2d Input(const Vector4d& x, const Vector4d& xhat) const {
    return digital != nullptr ? digital->clock.applied() : Command(x, xhat);
  }

  // The observer's measurement and premise state: the plant's own, or the last sample's.
  Eigen::Vector2d Measurement(const Vector4d& x) const {
    return digital != nullptr ? Eigen::Vector2d(digital->measured.head<2>()) : x.head<2>();
  }
  const Vector4d& PremiseState(const Vector4d& x) const {
    return digital != nullptr ? digital->measured : x;
  }

  // The plant's own (unlimited) state derivative at z.
  Vector4d FreeDerivative(const State& z) const {
    ++*evaluations;
    const Eigen::Map<const Vector4d> x(z.data());
    const Eigen::Map<const Vector4d> xhat(z.data() + 4);
    return plant->Derivative(x, Input(x, xhat));
  }

  void operator()(const State& z, State& dz, double /*t*/) const {
    ++*evaluations;
    const Eigen::Map<const Vector4d> x(z.data());
    const Eigen::Map<const Vector4d> xhat(z.data() + 4);
    const Eigen::Vector2d u = Input(x, xhat);
    Vector4d xdot = plant->Derivative(x, u);
    // A held joint keeps its velocity exactly: zero acceleration in every stage.
    for (int i = 0; i < 2; ++i) {
      if (mode[static_cast<size_t>(i)] != 0) xdot(2 + i) = 0.0;
    }
    Eigen::Map<Vector4d>(dz.data()) = xdot;
    Eigen::Map<Vector4d>(dz.data() + 4) =
        observer != nullptr ? observer->Derivative(xhat, u, Measurement(x), PremiseState(x))
                            : Vector4d::Zero();
  }
};

void DigitalController::Fire(const Loop& loop, State* z) {
  std::optional<Eigen::Vector2d> u;
  if (clock.next_is_sample()) {
    const Vector4d reading = sensor.Measure(Eigen::Map<const Vector4d>(z->data()));
    Eigen::Map<Vector4d> xhat(z->data() + 4);
    if (discrete_observer != nullptr) {
      xhat = sampled_once ? discrete_observer->Update(xhat, commanded, measured, reading)
                          : discrete_observer->Start(xhat, reading);
    }
    measured = reading;
    Eigen::Vector2d command = loop.Command(measured, xhat);
    if (const auto& rate = loop.options.rate_limit) {
      // The actuator's slew: at most rate_i T away from the previous command (0 at first).
      const Eigen::Vector2d step = *rate * loop.options.sampling->sample_time;
      command = command.cwiseMax(commanded - step).cwiseMin(commanded + step);
    }
    u = command;
    commanded = command;
    sampled_once = true;
  }
  clock.Fire(
      u, u && loop.controller != nullptr ? loop.controller->last_solve_seconds() : std::nullopt);
}

// Switching of the saturated integrators. A free joint enters the limit when |qdot_i| reaches
// it; a held joint leaves when its free acceleration turns inward. Event functions are
// positive when the switch is due.
struct VelocityLimit {
  const Loop& loop;
  Eigen::Vector2d limit;  // rad/s per joint

  double EnterFunction(const State& z, int i) const { return std::abs(z[2 + i]) - limit(i); }
  double LeaveFunction(const State& z, int i) const {
    return -static_cast<double>(loop.mode[static_cast<size_t>(i)]) * loop.FreeDerivative(z)(2 + i);
  }
  double Function(const State& z, int i) const {
    return loop.mode[static_cast<size_t>(i)] == 0 ? EnterFunction(z, i) : LeaveFunction(z, i);
  }
  // First joint whose switch is due at z, or -1.
  int Due(const State& z) const {
    for (int i = 0; i < 2; ++i) {
      if (Function(z, i) > 0.0) return i;
    }
    return -1;
  }
  // Applies the switch of joint i at z: enter projects qdot_i onto the limit.
  void Switch(State* z, int i, Loop* mutable_loop) const {
    auto& m = mutable_loop->mode[static_cast<size_t>(i)];
    if (m == 0) {
      m = (*z)[2 + i] > 0.0 ? 1 : -1;
      (*z)[2 + i] = m * limit(i);
    } else {
      m = 0;
    }
  }
  // Initial modes: velocities beyond the limit are projected onto it; a joint at the limit is
  // held when it pushes outward.
  void Start(State* z, Loop* mutable_loop) const {
    for (int i = 0; i < 2; ++i) {
      if (std::abs((*z)[2 + i]) >= limit(i)) {
        (*z)[2 + i] = std::copysign(limit(i), (*z)[2 + i]);
        if (loop.FreeDerivative(*z)(2 + i) * (*z)[2 + i] > 0.0) Switch(z, i, mutable_loop);
      }
    }
  }
};

// Locates the earliest switch in (t0, t1] by bisection, given the state at any time of the
// step (`state_at`). Returns the event time, the joint and the state there.
template <typename StateAt>
std::tuple<double, int, State> LocateSwitch(const VelocityLimit& vl, double t0, double t1,
                                            const StateAt& state_at) {
  int joint = -1;
  double earliest = t1;
  State z_event{};
  for (int i = 0; i < 2; ++i) {
    if (vl.Function(state_at(t1), i) <= 0.0) continue;
    double lo = t0, hi = t1;
    for (int k = 0; k < 60 && hi - lo > 1e-13 * std::max(1.0, hi); ++k) {
      const double mid = 0.5 * (lo + hi);
      (vl.Function(state_at(mid), i) > 0.0 ? hi : lo) = mid;
    }
    if (joint < 0 || hi < earliest) {
      earliest = hi;
      joint = i;
      z_event = state_at(hi);
    }
  }
  return {earliest, joint, z_event};
}

// Collects the output grid, the time each joint spends at the limit, and checks the guards.
class Recorder {
 public:
  Recorder(const Loop& loop, const SimulationOptions& options, bool has_observer)
      : loop_(loop), options_(options), has_observer_(has_observer) {
    samples_ = static_cast<long>(std::floor(options.t_end / options.output_dt + 1e-9)) + 1;
    t_.resize(samples_);
    x_.resize(samples_, 4);
    u_.resize(samples_, 2);
    if (has_observer) xhat_.resize(samples_, 4);
  }

  bool done() const { return recorded_ >= samples_; }
  double next_time() const { return static_cast<double>(recorded_) * options_.output_dt; }

  void Record(const State& z) {
    Vector4d x = Eigen::Map<const Vector4d>(z.data());
    const Vector4d xhat = Eigen::Map<const Vector4d>(z.data() + 4);
    if (options_.velocity_limit) {
      const Eigen::Vector2d& v = *options_.velocity_limit;
      x.tail<2>() = x.tail<2>().cwiseMax(-v).cwiseMin(v);
    }
    t_(recorded_) = next_time();
    x_.row(recorded_) = x.transpose();
    u_.row(recorded_) = loop_.Input(x, xhat).transpose();
    if (has_observer_) xhat_.row(recorded_) = xhat.transpose();
    ++recorded_;
  }

  // Records every grid time in (.., t1] from the interpolant.
  template <typename StateAt>
  void RecordUpTo(double t1, const StateAt& state_at) {
    while (!done() && next_time() <= t1 * (1.0 + 1e-14)) Record(state_at(next_time()));
  }

  // Records every grid time before the instant t (one at t is recorded after the instant, with
  // the torque it brings).
  template <typename StateAt>
  void RecordBefore(double t, const StateAt& state_at) {
    while (!done() && next_time() < t * (1.0 - 1e-12)) Record(state_at(next_time()));
  }

  // Time held at the limit: accumulated over [t0, t1] in the current modes.
  void Held(double t0, double t1) {
    for (int i = 0; i < 2; ++i) {
      if (loop_.mode[static_cast<size_t>(i)] != 0) held_(i) += t1 - t0;
    }
  }

  // Empty when the state is acceptable, else why the run diverged.
  std::string Guard(const State& z, long steps) const {
    for (double v : z) {
      if (!std::isfinite(v)) return "the state became non-finite";
      if (std::abs(v) > options_.state_bound) {
        return fmt::format("a state exceeded the bound {:g}", options_.state_bound);
      }
    }
    if (steps > options_.max_steps) return fmt::format("more than {} steps", options_.max_steps);
    return {};
  }

  SimulationResult Finish(SimulationStatus status, std::string message, double end_time, long steps,
                          long evaluations) {
    SimulationResult r;
    r.status = status;
    r.message = std::move(message);
    r.end_time = end_time;
    r.t = t_.head(recorded_);
    r.x = x_.topRows(recorded_);
    r.u = u_.topRows(recorded_);
    if (has_observer_) r.xhat = xhat_.topRows(recorded_);
    r.steps = steps;
    r.rhs_evaluations = evaluations;
    r.time_at_velocity_limit = held_;
    r.velocity_limit_switches = switches;
    return r;
  }

  long switches = 0;

 private:
  const Loop& loop_;
  const SimulationOptions& options_;
  bool has_observer_;
  long samples_ = 0;
  long recorded_ = 0;
  Eigen::VectorXd t_;
  Eigen::MatrixXd x_, u_, xhat_;
  Eigen::Vector2d held_ = Eigen::Vector2d::Zero();
};

State Initial(const ClosedLoop& loop) {
  State z{};
  Eigen::Map<Vector4d>(z.data()) = loop.x0;
  if (loop.observer != nullptr) Eigen::Map<Vector4d>(z.data() + 4) = loop.xhat0;
  return z;
}

SimulationResult Diverged(Recorder& rec, const std::string& why, double t, long steps, long evals) {
  return rec.Finish(SimulationStatus::kDiverged,
                    fmt::format("diverged at t = {:.6g} s: {}", t, why), t, steps, evals);
}

// Adaptive Dormand-Prince with dense output; velocity-limit switches are located on the dense
// output and the stepper restarts there in the new mode. A sampled loop's instants end steps
// the same way: the state there is the dense output's, the stepper restarts after the instant.
SimulationResult RunDopri5(Loop& loop, const ClosedLoop& cl, const SimulationOptions& o,
                           Recorder& rec, long* evals) {
  const double max_dt = o.max_step > 0.0 ? o.max_step : o.t_end;
  auto stepper =
      odeint::make_dense_output(o.abs_tol, o.rel_tol, max_dt, odeint::runge_kutta_dopri5<State>());
  State z = Initial(cl);
  if (loop.digital != nullptr) loop.digital->Fire(loop, &z);  // the sample at t = 0
  std::optional<VelocityLimit> vl;
  if (o.velocity_limit) {
    vl.emplace(VelocityLimit{loop, *o.velocity_limit});
    vl->Start(&z, &loop);
  }
  stepper.initialize(z, 0.0, std::min(1e-4, max_dt));
  rec.Record(z);
  long steps = 0;
  const auto state_at = [&stepper](double t) {
    State out{};
    stepper.calc_state(t, out);
    return out;
  };
  while (!rec.done()) {
    const auto [t0, t1] = stepper.do_step(std::cref(loop));
    ++steps;
    if (std::string why = rec.Guard(stepper.current_state(), steps); !why.empty()) {
      return Diverged(rec, why, t1, steps, *evals);
    }
    // The step ends at the digital controller's next instant when that falls inside it.
    const bool instant = loop.digital != nullptr && loop.digital->clock.next() <= t1;
    const double t_stop = instant ? loop.digital->clock.next() : t1;
    if (vl && vl->Due(instant ? state_at(t_stop) : stepper.current_state()) >= 0) {
      auto [te, joint, ze] = LocateSwitch(*vl, t0, t_stop, state_at);
      rec.RecordUpTo(te, state_at);
      rec.Held(t0, te);
      vl->Switch(&ze, joint, &loop);
      ++rec.switches;
      stepper.initialize(ze, te, std::max(stepper.current_time_step(), 1e-12));
      continue;
    }
    if (instant) {
      State zi = state_at(t_stop);
      rec.RecordBefore(t_stop, state_at);
      rec.Held(t0, t_stop);
      loop.digital->Fire(loop, &zi);
      // The next step ends at the next instant at the latest: one step per period when the
      // error allows, none wasted beyond it.
      const double to_next = loop.digital->clock.next() - t_stop;
      stepper.initialize(zi, t_stop,
                         std::max(std::min(stepper.current_time_step(), to_next), 1e-12));
      continue;
    }
    rec.RecordUpTo(t1, state_at);
    rec.Held(t0, std::min(t1, o.t_end));
  }
  return rec.Finish(SimulationStatus::kOk, "", o.t_end, steps, *evals);
}

// Classic RK4 with step dt, shortened to land on output times, on a sampled loop's instants
// and on located switches.
SimulationResult RunRk4(Loop& loop, const ClosedLoop& cl, const SimulationOptions& o, Recorder& rec,
                        long* evals) {
  odeint::runge_kutta4<State> stepper;
  State z = Initial(cl);
  if (loop.digital != nullptr) loop.digital->Fire(loop, &z);  // the sample at t = 0
  std::optional<VelocityLimit> vl;
  if (o.velocity_limit) {
    vl.emplace(VelocityLimit{loop, *o.velocity_limit});
    vl->Start(&z, &loop);
  }
  rec.Record(z);
  long steps = 0;
  double t = 0.0;
  while (!rec.done()) {
    const double t_target = rec.next_time();
    const double t_instant = loop.digital != nullptr ? loop.digital->clock.next() : t_target;
    const double h = std::min({o.dt, t_target - t, t_instant - t});
    const State z0 = z;
    const auto state_at = [&](double s) {
      State out = z0;
      if (s > t) stepper.do_step(std::cref(loop), out, t, s - t);
      return out;
    };
    State z1 = state_at(t + h);
    ++steps;
    if (std::string why = rec.Guard(z1, steps); !why.empty()) {
      return Diverged(rec, why, t + h, steps, *evals);
    }
    if (vl && vl->Due(z1) >= 0) {
      auto [te, joint, ze] = LocateSwitch(*vl, t, t + h, state_at);
      rec.Held(t, te);
      vl->Switch(&ze, joint, &loop);
      ++rec.switches;
      z = ze;
      t = te;
      if (t >= t_target * (1.0 - 1e-14)) rec.Record(z);
      continue;
    }
    rec.Held(t, t + h);
    z = z1;
    t += h;
    if (loop.digital != nullptr && t_instant <= t_target && t >= t_instant * (1.0 - 1e-14)) {
      t = t_instant;
      loop.digital->Fire(loop, &z);
    }
    if (t >= t_target * (1.0 - 1e-14)) {
      t = t_target;
      rec.Record(z);
    }
  }
  return rec.Finish(SimulationStatus::kOk, "", o.t_end, steps, *evals);
}

// A stepped plant: the input is held over each physics step; the observer follows by RK4 over
// the step with the measurement interpolated linearly between its two ends. The velocity
// limit is the plant's own (SetVelocityLimit); the modes for the held-time metric are read
// from the velocities after each step.
SimulationResult RunStepped(SteppedPlant& plant, Loop& loop, const ClosedLoop& cl,
                            const SimulationOptions& o, Recorder& rec, long* evals) {
  const double h = plant.step_size();
  const long per_output = std::lround(o.output_dt / h);
  plant.Reset(cl.x0);
  plant.SetVelocityLimit(o.velocity_limit);
  State z = Initial(cl);
  long steps = 0;
  // The digital controller's instants fall on physics steps (Simulate checks): those due at
  // the current step's start.
  const auto fire_due = [&] {
    while (loop.digital != nullptr &&
           loop.digital->clock.next() <= (static_cast<double>(steps) + 0.5) * h) {
      loop.digital->Fire(loop, &z);
    }
  };
  fire_due();
  rec.Record(z);
  std::string error;
  while (!rec.done()) {
    for (long k = 0; k < per_output; ++k) {
      fire_due();
      Vector4d x = Eigen::Map<const Vector4d>(z.data());
      Vector4d xhat = Eigen::Map<const Vector4d>(z.data() + 4);
      const Eigen::Vector2d u = loop.Input(x, xhat);
      const Eigen::Vector2d y0 = x.head<2>();
      const Vector4d x_start = x;
      if (!plant.Step(u, &x, &error)) {
        const double t = static_cast<double>(steps) * h;
        return rec.Finish(
            SimulationStatus::kFailed,
            fmt::format("plant '{}' failed at t = {:.6g} s: {}", plant.name(), t, error), t, steps,
            *evals);
      }
      if (o.velocity_limit) {
        const Eigen::Vector2d& v = *o.velocity_limit;
        for (int i = 0; i < 2; ++i) {
          loop.mode[static_cast<size_t>(i)] =
              std::abs(x(2 + i)) >= v(i) ? (x(2 + i) > 0 ? 1 : -1) : 0;
        }
      }
      rec.Held(static_cast<double>(steps) * h, static_cast<double>(steps + 1) * h);
      ++steps;
      if (cl.observer != nullptr) {
        const Eigen::Vector2d y1 = x.head<2>();
        // Continuous: the measurement interpolated over the step; sampled: the last reading.
        const auto f = [&](const Vector4d& e, double s) {
          ++*evals;
          if (loop.digital != nullptr) {
            return cl.observer->Derivative(e, u, loop.Measurement(x), loop.PremiseState(x));
          }
          return cl.observer->Derivative(e, u, y0 + s * (y1 - y0), s < 0.5 ? x_start : x);
        };
        const Vector4d k1 = f(xhat, 0.0);
        const Vector4d k2 = f(xhat + 0.5 * h * k1, 0.5);
        const Vector4d k3 = f(xhat + 0.5 * h * k2, 0.5);
        const Vector4d k4 = f(xhat + h * k3, 1.0);
        xhat += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      }
      Eigen::Map<Vector4d>(z.data()) = x;
      Eigen::Map<Vector4d>(z.data() + 4) = xhat;
    }
    const double t = static_cast<double>(steps) * h;
    if (std::string why = rec.Guard(z, steps); !why.empty()) {
      return Diverged(rec, why, t, steps, *evals);
    }
    fire_due();
    rec.Record(z);
  }
  return rec.Finish(SimulationStatus::kOk, "", o.t_end, steps, *evals);
}

// True when `a` is an integer multiple of `b` (both > 0), to 1e-9 relative.
bool IsMultiple(double a, double b) {
  const double k = std::round(a / b);
  return k >= 1.0 && std::abs(a - k * b) <= 1e-9 * a;
}

}  // namespace

std::optional<InvalidOption> SimulationOptions::Check() const {
  const auto bad = [](std::string field, std::string reason) {
    return std::optional<InvalidOption>(InvalidOption{std::move(field), std::move(reason)});
  };
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(t_end)) return bad("t_end", fmt::format("must be > 0 (got {})", t_end));
  if (!positive(output_dt) || output_dt > t_end) {
    return bad("output_dt", fmt::format("must be > 0 and <= t_end (got {})", output_dt));
  }
  if (t_end / output_dt + 1.0 > kMaxOutputSamples) {
    return bad("t_end", fmt::format("t_end / output_dt = {:.3g} output samples, more than the "
                                    "bound {:g} of a run (raise output_dt or shorten the run)",
                                    t_end / output_dt, kMaxOutputSamples));
  }
  if (!positive(rel_tol)) return bad("rel_tol", fmt::format("must be > 0 (got {})", rel_tol));
  if (!positive(abs_tol)) return bad("abs_tol", fmt::format("must be > 0 (got {})", abs_tol));
  if (!(std::isfinite(max_step) && max_step >= 0.0)) {
    return bad("max_step", fmt::format("must be >= 0 (got {})", max_step));
  }
  if (integrator == Integrator::kRk4) {
    if (!positive(dt)) return bad("dt", fmt::format("must be > 0 (got {})", dt));
    if (!IsMultiple(output_dt, dt)) {
      return bad("dt", fmt::format("output_dt ({}) must be a multiple of dt ({})", output_dt, dt));
    }
    if (t_end / dt > static_cast<double>(max_steps)) {
      return bad("dt", fmt::format("t_end / dt = {:.3g} steps, more than the bound {} of a run",
                                   t_end / dt, max_steps));
    }
  }
  if (velocity_limit && !(positive((*velocity_limit)(0)) && positive((*velocity_limit)(1)))) {
    return bad("velocity_limit", fmt::format("both must be > 0 (got [{}, {}])",
                                             (*velocity_limit)(0), (*velocity_limit)(1)));
  }
  if (torque_limit && !(positive((*torque_limit)(0)) && positive((*torque_limit)(1)))) {
    return bad("torque_limit", fmt::format("both must be > 0 (got [{}, {}])", (*torque_limit)(0),
                                           (*torque_limit)(1)));
  }
  if (rate_limit && !(positive((*rate_limit)(0)) && positive((*rate_limit)(1)))) {
    return bad("rate_limit",
               fmt::format("both must be > 0 (got [{}, {}])", (*rate_limit)(0), (*rate_limit)(1)));
  }
  if (rate_limit && !sampling) {
    return bad("rate_limit",
               "limits the torque's change per sample: only a digital controller (sample_time) "
               "has one");
  }
  if (!positive(state_bound)) {
    return bad("state_bound", fmt::format("must be > 0 (got {})", state_bound));
  }
  if (max_steps <= 0) return bad("max_steps", fmt::format("must be > 0 (got {})", max_steps));
  if (sampling) return CheckSampling(*sampling);
  return std::nullopt;
}

std::optional<InvalidOption> SimulationOptions::CheckSampling(const Sampling& s) const {
  const auto bad = [](std::string field, std::string reason) {
    return std::optional<InvalidOption>(InvalidOption{std::move(field), std::move(reason)});
  };
  const double T = s.sample_time;
  if (!(std::isfinite(T) && T > 0.0 && T <= t_end)) {
    return bad("sample_time", fmt::format("must be > 0 and <= t_end (got {})", T));
  }
  // Every instant restarts the integrator: as many steps at least.
  if (t_end / T > static_cast<double>(max_steps)) {
    return bad("sample_time", fmt::format("t_end / sample_time = {:.3g} samples, more than the "
                                          "bound {} of a run",
                                          t_end / T, max_steps));
  }
  if (!(std::isfinite(s.delay) && s.delay >= 0.0 && s.delay <= T)) {
    return bad("delay", fmt::format("must be in [0, sample_time = {}] (got {})", T, s.delay));
  }
  if (s.delay_is_solve_time && s.delay != 0.0) {
    return bad("delay", "the solve time or a fixed delay, not both");
  }
  const SensorModel& m = s.sensor;
  if (!(std::isfinite(m.q_resolution) && m.q_resolution >= 0.0)) {
    return bad("sensor.q_resolution", fmt::format("must be >= 0 (got {})", m.q_resolution));
  }
  if (m.noise_std.size() > 0 && !(m.noise_std.allFinite() && m.noise_std.minCoeff() >= 0.0)) {
    return bad("sensor.noise_std", "every entry must be >= 0 and finite");
  }
  if (m.velocity == VelocitySource::kDifference && m.noise_std.size() > 0 &&
      m.noise_std.tail(m.noise_std.size() / 2).norm() > 0.0) {
    return bad("sensor.noise_std",
               "velocities differenced from the angles have no noise of "
               "their own: the velocities' entries must be 0");
  }
  return std::nullopt;
}

bool SimulationOptions::Validate(std::string* why) const {
  const std::optional<InvalidOption> bad = Check();
  if (bad && why != nullptr) *why = fmt::format("{}: {}", bad->field, bad->reason);
  return !bad;
}

const char* ToString(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kOk:
      return "ok";
    case SimulationStatus::kDiverged:
      return "diverged";
    case SimulationStatus::kFailed:
      return "failed";
  }
  return "?";
}

SimulationResult Simulate(const ClosedLoop& loop, const SimulationOptions& options) {
  std::string why;
  if (!options.Validate(&why)) throw std::invalid_argument(why);
  const bool null_plant = std::visit([](const auto* p) { return p == nullptr; }, loop.plant);
  assert(!null_plant && "Simulate: the closed loop has no plant");
  if (null_plant) throw std::logic_error("Simulate: no plant");
  if (!loop.x0.allFinite() || !loop.xhat0.allFinite()) {
    throw std::invalid_argument("x0, xhat0: must be finite");
  }
  long evaluations = 0;
  if (const auto* d = dynamic_cast<const DiscreteObserver*>(loop.observer)) {
    const double T = d->sample_time();
    if (!options.sampling || !(std::abs(options.sampling->sample_time - T) <= 1e-12 * T)) {
      throw std::invalid_argument(fmt::format(
          "sample_time: the observer is a discrete design at {} s and runs at no other period{}", T,
          options.sampling ? fmt::format(" (got {})", options.sampling->sample_time) : ""));
    }
  }
  // A controller with a state of its own runs as a fresh copy (Controller::ForRun).
  const std::unique_ptr<Controller> own =
      loop.controller != nullptr ? loop.controller->ForRun() : nullptr;
  const Controller* controller = own ? own.get() : loop.controller;
  if (controller != nullptr) {
    if (const auto T = controller->sample_time()) {
      if (!options.sampling || !(std::abs(options.sampling->sample_time - *T) <= 1e-12 * *T)) {
        throw std::invalid_argument(fmt::format(
            "sample_time: the controller is digital at {} s and runs at no other period{}", *T,
            options.sampling ? fmt::format(" (got {})", options.sampling->sample_time) : ""));
      }
    }
  }
  std::optional<DigitalController> digital;
  if (options.sampling) digital.emplace(*options.sampling, loop.observer);
  const auto with_report = [&](SimulationResult r) {
    if (controller != nullptr) r.solver = controller->solver_report();
    if (r.solver && digital) r.solver->steps_late = digital->clock.late_samples();
    return r;
  };
  if (SteppedPlant* const* stepped = std::get_if<SteppedPlant*>(&loop.plant)) {
    const double h = (*stepped)->step_size();
    if (!IsMultiple(options.output_dt, h)) {
      throw std::invalid_argument(
          fmt::format("output_dt: must be a multiple of the plant's physics step {} (got {})", h,
                      options.output_dt));
    }
    if (options.sampling &&
        !(IsMultiple(options.sampling->sample_time, h) &&
          (options.sampling->delay == 0.0 || IsMultiple(options.sampling->delay, h)))) {
      throw std::invalid_argument(fmt::format(
          "sample_time, delay: must be multiples of the plant's physics step {} (got {}, {})", h,
          options.sampling->sample_time, options.sampling->delay));
    }
    Loop rhs{nullptr, controller, loop.observer, options, &evaluations};
    if (digital) rhs.digital = &*digital;
    Recorder recorder(rhs, options, loop.observer != nullptr);
    return with_report(RunStepped(**stepped, rhs, loop, options, recorder, &evaluations));
  }
  Loop rhs{std::get<const OdePlant*>(loop.plant), controller, loop.observer, options, &evaluations};
  if (digital) rhs.digital = &*digital;
  Recorder recorder(rhs, options, loop.observer != nullptr);
  return with_report(options.integrator == Integrator::kDopri5
                         ? RunDopri5(rhs, loop, options, recorder, &evaluations)
                         : RunRk4(rhs, loop, options, recorder, &evaluations));
}

}  // namespace armctl::sim
