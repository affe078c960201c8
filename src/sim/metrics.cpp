#include "armctl/sim/metrics.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace armctl::sim {

namespace {

double Trapezoid(const Eigen::VectorXd& t, const Eigen::VectorXd& f) {
  double sum = 0.0;
  for (Eigen::Index k = 1; k < t.size(); ++k) sum += 0.5 * (t(k) - t(k - 1)) * (f(k) + f(k - 1));
  return sum;
}

}  // namespace

std::optional<double> SettlingTime(const Eigen::Ref<const Eigen::VectorXd>& t,
                                   const Eigen::Ref<const Eigen::VectorXd>& error, double band) {
  const double peak = error.cwiseAbs().maxCoeff();
  if (peak == 0.0) return 0.0;
  return TimeWithin(t, error, band * peak);
}

std::optional<double> TimeWithin(const Eigen::Ref<const Eigen::VectorXd>& t,
                                 const Eigen::Ref<const Eigen::VectorXd>& error, double limit) {
  const Eigen::VectorXd magnitude = error.cwiseAbs();
  Eigen::Index last = -1;  // last sample outside the band
  for (Eigen::Index k = magnitude.size(); k-- > 0;) {
    if (magnitude(k) > limit) {
      last = k;
      break;
    }
  }
  if (last < 0) return t(0);
  if (last == magnitude.size() - 1) return std::nullopt;
  // Interpolate where |e| crosses the band between samples `last` and `last + 1`.
  const double a = magnitude(last), b = magnitude(last + 1);
  const double s = (a - limit) / (a - b);
  return t(last) + s * (t(last + 1) - t(last));
}

double NormIntegral(const SimulationResult& result, const Eigen::VectorXd& target) {
  const Eigen::VectorXd norm = (result.x.rowwise() - target.transpose()).rowwise().norm();
  double integral = 0.0;
  for (Eigen::Index q = 1; q < result.t.size(); ++q) {
    integral += 0.5 * (result.t(q) - result.t(q - 1)) * (norm(q) + norm(q - 1));
  }
  return integral;
}

namespace {

// The tracking axes (metrics.hpp): against the reference's rows, or the target's angles.
void AddTrackingMetrics(const SimulationResult& r, const Eigen::VectorXd& target_q,
                        const MetricsOptions& options, RunMetrics* m) {
  const Eigen::Index n = r.t.size(), joints = r.u.cols();
  const double duration = r.t(n - 1) - r.t(0);
  Eigen::MatrixXd e = r.x.leftCols(joints);
  if (r.reference.rows() == n && r.reference.cols() == joints) {
    e -= r.reference;
  } else {
    e.rowwise() -= target_q.transpose();
  }
  m->rms_tracking_error.resize(joints);
  m->peak_tracking_error = e.cwiseAbs().colwise().maxCoeff().transpose();
  for (Eigen::Index i = 0; i < joints; ++i) {
    const Eigen::VectorXd ei2 = e.col(i).cwiseAbs2();
    m->rms_tracking_error(i) = duration > 0.0 ? std::sqrt(Trapezoid(r.t, ei2) / duration) : 0.0;
  }
  m->torque_variation = Eigen::VectorXd::Zero(joints);
  double saturated = 0.0;
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    m->torque_variation += (r.u.row(k + 1) - r.u.row(k)).cwiseAbs().transpose();
    if (options.torque_limit && options.torque_limit->size() == joints &&
        (r.u.row(k).cwiseAbs().transpose().array() >= options.torque_limit->array() * (1.0 - 1e-9))
            .any()) {
      saturated += r.t(k + 1) - r.t(k);
    }
  }
  if (duration > 0.0) {
    m->torque_variation /= duration;
    m->saturation_fraction = saturated / duration;
  }
}

}  // namespace

RunMetrics ComputeMetrics(const SimulationResult& result,
                          const std::optional<Eigen::VectorXd>& target,
                          const MetricsOptions& options) {
  const Eigen::Index n = result.t.size();
  const Eigen::Index joints = result.u.cols();
  // The caller's contract (metrics.hpp).
  assert(result.ok() && n >= 2 && result.x.cols() == 2 * joints);
  assert(!target || target->size() == 2 * joints);
  assert(!options.validity_box || joints == 2);
  const Eigen::VectorXd ref = target.value_or(Eigen::VectorXd(result.x.row(n - 1).transpose()));
  const Eigen::MatrixXd e = result.x.rowwise() - ref.transpose();
  RunMetrics m;
  m.states.assign(static_cast<size_t>(2 * joints), StateMetrics{});
  m.position_band.resize(joints);
  m.final_position_error.resize(joints);
  for (Eigen::Index i = 0; i < 2 * joints; ++i) {
    StateMetrics& s = m.states[static_cast<size_t>(i)];
    const Eigen::VectorXd ei = e.col(i);
    s.settling_time = SettlingTime(result.t, ei, options.settling_band);
    s.iae = Trapezoid(result.t, ei.cwiseAbs());
    s.ise = Trapezoid(result.t, ei.cwiseAbs2());
    s.peak_abs_error = ei.cwiseAbs().maxCoeff();
    if (i < joints && std::abs(ei(0)) >= options.position_band_floor) {
      const double beyond = (-std::copysign(1.0, ei(0)) * ei.array()).maxCoeff();
      s.overshoot_percent = std::max(0.0, beyond) / std::abs(ei(0)) * 100.0;
    }
  }
  // Settling on position: every joint within its band, from the time the last one enters it.
  m.position_settling_time = 0.0;
  for (Eigen::Index i = 0; i < joints; ++i) {
    const double band =
        std::max(options.position_band * std::abs(e(0, i)), options.position_band_floor);
    m.position_band(i) = band;
    m.final_position_error(i) = e(n - 1, i);
    const std::optional<double> within = TimeWithin(result.t, e.col(i), band);
    m.position_settling_time = within && m.position_settling_time
                                   ? std::optional(std::max(*within, *m.position_settling_time))
                                   : std::nullopt;
  }
  m.norm_settling_time = SettlingTime(result.t, e.rowwise().norm(), options.settling_band);
  m.control_energy = Trapezoid(result.t, result.u.rowwise().squaredNorm());
  m.peak_torque = result.u.cwiseAbs().colwise().maxCoeff().transpose();
  m.peak_velocity = result.x.rightCols(joints).cwiseAbs().colwise().maxCoeff().transpose();
  m.time_at_velocity_limit =
      joints == 2 ? Eigen::VectorXd(result.time_at_velocity_limit) : Eigen::VectorXd::Zero(joints);
  if (result.xhat.rows() == n) {
    m.estimation_settling_time =
        SettlingTime(result.t, (result.x - result.xhat).rowwise().norm(), options.settling_band);
  }
  m.final_error_norm = e.row(n - 1).norm();
  AddTrackingMetrics(result, ref.head(joints), options, &m);
  if (options.validity_box) {
    for (Eigen::Index k = 0; k < n && !m.left_box_time; ++k) {
      if ((result.x.row(k).cwiseAbs().transpose().array() > options.validity_box->array()).any()) {
        m.left_box_time = result.t(k);
      }
    }
  }
  return m;
}

}  // namespace armctl::sim
