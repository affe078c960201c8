#include "armctl/ident/identification.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "armctl/linalg/decompositions.hpp"

namespace armctl::ident {

namespace {

constexpr int kDegree = 4;         // of the Savitzky-Golay polynomial
constexpr int kMinHalfWindow = 3;  // 2m + 1 > kDegree + 1: a smoother, not an interpolant
constexpr int kMaxHalfWindow = 200;
constexpr long kChoiceSamples = 20000;      // the window is chosen on about this many samples
constexpr long kEquationsPerParameter = 5;  // stacked equations per base parameter, at least

// The Savitzky-Golay weights: row d gives the d-th coefficient of the polynomial fitted to a
// window, in the window's own unit (the offset divided by m), at its centre.
Eigen::MatrixXd SavitzkyGolayWeights(int m) {
  Eigen::MatrixXd V(2 * m + 1, kDegree + 1);
  for (int j = -m; j <= m; ++j) {
    const double x = static_cast<double>(j) / m;
    for (int k = 0; k <= kDegree; ++k) V(j + m, k) = std::pow(x, k);
  }
  // (V'V)^-1 V' = R^-1 Q1' by a thin QR (V = Q1 R): the least-squares solution for every
  // window at once, in memory linear in the window.
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(V);
  const Eigen::MatrixXd Q1 = qr.householderQ() * Eigen::MatrixXd::Identity(2 * m + 1, kDegree + 1);
  const Eigen::MatrixXd R = qr.matrixQR().topRows(kDegree + 1).triangularView<Eigen::Upper>();
  return R.triangularView<Eigen::Upper>().solve(Q1.transpose());
}

// sum_j w_j x(k - m + j), for each column of x.
Eigen::RowVectorXd Apply(const Eigen::RowVectorXd& w, const Eigen::MatrixXd& x, long k, int m) {
  return w * x.middleRows(k - m, 2 * m + 1);
}

struct Fit {
  Eigen::VectorXd value;
  Eigen::MatrixXd covariance;
  double condition_number = 0.0;
  Eigen::VectorXd residual;
};

// Least squares A x = b with the columns scaled to unit norm; the covariance is s^2 (A'A)^-1
// with s^2 the residual variance. A singular regressor gives infinite variances, never NaN.
Fit LeastSquares(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  const Eigen::Index n = A.cols();
  Eigen::VectorXd scale = A.colwise().norm().transpose();
  for (int i = 0; i < n; ++i) {
    if (!(scale(i) > 0.0)) scale(i) = 1.0;  // a column of zeros: not excited at all
  }
  const Eigen::MatrixXd As = A * scale.cwiseInverse().asDiagonal();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(As);
  const Eigen::MatrixXd R = qr.matrixQR().topRows(n).triangularView<Eigen::Upper>();
  const Eigen::VectorXd qtb = (qr.householderQ().transpose() * b).head(n);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  const double tolerance = sigma(0) * 1e-14;
  Eigen::VectorXd inverse(n);
  for (int i = 0; i < n; ++i) {
    inverse(i) = sigma(i) > tolerance ? 1.0 / sigma(i) : 0.0;
  }
  const Eigen::VectorXd xs = svd.matrixV() * inverse.asDiagonal() * svd.matrixU().transpose() * qtb;
  Fit fit;
  fit.value = xs.cwiseQuotient(scale);
  fit.residual = b - A * fit.value;
  const double dof = std::max<double>(1.0, static_cast<double>(A.rows() - n));
  const double s2 = fit.residual.squaredNorm() / dof;
  fit.condition_number =
      sigma(n - 1) > tolerance ? sigma(0) / sigma(n - 1) : std::numeric_limits<double>::infinity();
  Eigen::VectorXd variance_scale(n);
  for (int i = 0; i < n; ++i) {
    variance_scale(i) = sigma(i) > tolerance ? 1.0 / (sigma(i) * sigma(i))
                                             : std::numeric_limits<double>::infinity();
  }
  const Eigen::MatrixXd cov_scaled =
      svd.matrixV() * variance_scale.asDiagonal() * svd.matrixV().transpose();
  fit.covariance =
      s2 * scale.cwiseInverse().asDiagonal() * cov_scaled * scale.cwiseInverse().asDiagonal();
  if (sigma(n - 1) <= tolerance) {
    fit.covariance.setConstant(std::numeric_limits<double>::infinity());
  }
  return fit;
}

// The stacked regressor and torques of every file's interior samples, both averaged over
// blocks of `block` consecutive samples (the same linear filter on both sides keeps
// tau = Y pi exact): joint 1's equation, then joint 2's and so on, per block; each joint's rows
// divided by `joint_scale`.
void Stack(const RegressorModel& model, const std::vector<Derivatives>& files,
           const Eigen::VectorXd& joint_scale, long block, Eigen::MatrixXd* A, Eigen::VectorXd* b) {
  const Eigen::Index n = model.joints, p = model.parameters();
  long rows = 0;
  for (const auto& d : files) rows += n * (d.q.rows() / block);
  A->resize(rows, p);
  b->resize(rows);
  Eigen::MatrixXd Y(n, p), Ysum(n, p);
  Eigen::VectorXd u(n), q(n), qd(n), qdd(n);
  long r = 0;
  for (const auto& d : files) {
    for (long start = 0; start + block <= d.q.rows(); start += block, r += n) {
      Ysum.setZero();
      u.setZero();
      for (long k = start; k < start + block; ++k) {
        q = d.q.row(k).transpose();
        qd = d.qd.row(k).transpose();
        qdd = d.qdd.row(k).transpose();
        model.regressor(q, qd, qdd, Y);
        Ysum += Y;
        u += d.u.row(k).transpose();
      }
      for (Eigen::Index j = 0; j < n; ++j) {
        const double scale = joint_scale(j) * static_cast<double>(block);
        A->row(r + j) = Ysum.row(j) / scale;
        (*b)(r + j) = u(j) / scale;
      }
    }
  }
}

// Each joint's root-mean-square residual, the rows interleaved by joint.
Eigen::VectorXd JointRms(const Eigen::VectorXd& residual, Eigen::Index joints) {
  const long rows = residual.size() / joints;
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(joints);
  for (long k = 0; k < rows; ++k) {
    for (Eigen::Index j = 0; j < joints; ++j) {
      sum(j) += residual(joints * k + j) * residual(joints * k + j);
    }
  }
  return (sum / static_cast<double>(std::max<long>(1, rows))).cwiseSqrt();
}

// The problems of an estimate, one line each (a 2-link arm's physical realisation apart).
void Judge(const IdentifyOptions& options, const RegressorModel& model, Identification* id) {
  if (!(id->condition_number <= options.max_condition)) {
    id->ill_conditioned = true;
    id->flags.push_back(fmt::format(
        "ill conditioned: the scaled regressor's condition number is {} (above {:g}): the data "
        "do not excite every parameter; move every joint over its range, fast and slow",
        std::isfinite(id->condition_number) ? fmt::format("{:.3g}", id->condition_number)
                                            : std::string("infinite"),
        options.max_condition));
  }
  for (int i = 0; i < model.parameters(); ++i) {
    const std::string& name = model.names[static_cast<size_t>(i)];
    const double v = id->value(i), s = id->std(i);
    if (!(s > 0.0 && std::isfinite(s))) {
      // No noise level to judge it by (torques fitted exactly, as with none at all) or a
      // singular regressor: the value means nothing.
      id->ill_conditioned = true;
      id->flags.push_back(fmt::format("{}: not identifiable from these data (std {})", name,
                                      std::isnan(s) ? "undefined"
                                      : s > 0.0     ? "infinite"
                                                    : "0"));
    } else if (model.nonzero_parameters && !(3.0 * s < std::abs(v))) {
      id->ill_conditioned = true;
      id->flags.push_back(
          fmt::format("{} = {:.4g} +- {:.2g}: not distinguished from zero at 3 "
                      "sigma",
                      name, v, s));
    }
  }
}

}  // namespace

Derivatives Differentiate(const MotionData& data, int m, long stride) {
  const long n = data.t.size();
  const Eigen::MatrixXd W = SavitzkyGolayWeights(m);
  const double h = data.sample_time() * m;  // the window's unit of time
  const long interior = (n - 2L * m + stride - 1) / stride;
  const Eigen::Index joints = data.q.cols();
  Derivatives d;
  d.half_window = m;
  d.q.resize(interior, joints);
  d.qd.resize(interior, joints);
  d.qdd.resize(interior, joints);
  d.u.resize(interior, joints);
  for (long i = 0; i < interior; ++i) {
    const long k = m + i * stride;
    d.u.row(i) = data.u.row(k);
    d.q.row(i) = Apply(W.row(0), data.q, k, m);
    if (data.qd) {
      d.qd.row(i) = Apply(W.row(0), *data.qd, k, m);
      d.qdd.row(i) = Apply(W.row(1), *data.qd, k, m) / h;
    } else {
      d.qd.row(i) = Apply(W.row(1), data.q, k, m) / h;
      d.qdd.row(i) = 2.0 * Apply(W.row(2), data.q, k, m) / (h * h);
    }
  }
  return d;
}

std::vector<Derivatives> DifferentiateAll(const std::vector<MotionData>& data, int m, long stride) {
  std::vector<Derivatives> files;
  files.reserve(data.size());
  for (const MotionData& file : data) files.push_back(Differentiate(file, m, stride));
  return files;
}

// The gain of the acceleration filter of half-width m at angular frequency w (1 is exact).
double AccelerationGain(int m, double h, double w) {
  const Eigen::RowVectorXd w2 = SavitzkyGolayWeights(m).row(2);
  double response = 0.0;
  for (int j = -m; j <= m; ++j) response += w2(j + m) * std::cos(w * j * h);
  return 2.0 * response / ((m * h) * (m * h)) / (-w * w);
}

// The motion's effective angular frequency, rms(qdd) / rms(qd), at half-width m.
double EffectiveFrequency(const std::vector<Derivatives>& files) {
  double qd2 = 0.0, qdd2 = 0.0;
  for (const auto& d : files) {
    qd2 += d.qd.squaredNorm();
    qdd2 += d.qdd.squaredNorm();
  }
  return qd2 > 0.0 ? std::sqrt(qdd2 / qd2) : 0.0;
}

namespace {

struct WindowChoice {
  int half_window = kMinHalfWindow;
  long block = 1;        ///< samples averaged per equation, in the search
  double frequency = 0;  ///< the motion's effective angular frequency [rad/s]
};

// The samples of a block: the motion's effective frequency w moves by at most about 1 rad
// over it (the average attenuates it by 4 % at most; both sides alike, so the fit is not
// biased by it), and at least 10 equations per parameter remain.
long BlockLength(double w, double T, long interior, int parameters) {
  const double by_motion = w > 0.0 ? 1.0 / (w * T) : 1.0;
  const double by_count = static_cast<double>(interior) / (10.0 * parameters);
  return std::max<long>(1, static_cast<long>(std::min(by_motion, by_count)));
}

// See ChooseHalfWindow. The cap first: from the widest window (the least noisy), the motion's
// effective frequency and the widest window exact to 0.1 % at twice it, repeated at that
// window until it stays; then the window of the smallest residual up to the cap.
WindowChoice ChooseWindow(const RegressorModel& model, const std::vector<MotionData>& data,
                          std::optional<int> given) {
  long shortest = std::numeric_limits<long>::max(), total = 0;
  for (const MotionData& file : data) {
    shortest = std::min<long>(shortest, file.t.size());
    total += file.t.size();
  }
  const int top = static_cast<int>(std::min<long>(kMaxHalfWindow, shortest / 4));
  const long stride = std::max<long>(1, total / kChoiceSamples);  // ~kChoiceSamples judged
  const double h = data.front().sample_time();
  std::vector<int> ladder;
  for (int m = kMinHalfWindow; m <= top; m = std::max(m + 1, static_cast<int>(m * 1.3))) {
    ladder.push_back(m);
  }
  if (ladder.empty()) ladder.push_back(kMinHalfWindow);
  // The cap, at a fixed point of the frequency it is measured with.
  size_t cap = ladder.size() - 1;
  double w = 0.0;
  for (int pass = 0; pass < 8; ++pass) {
    w = EffectiveFrequency(DifferentiateAll(data, ladder[cap], stride));
    size_t next = cap;
    while (w > 0.0 && next > 0 &&
           std::abs(AccelerationGain(ladder[next], h, 2.0 * w) - 1.0) > 1e-3) {
      --next;
    }
    if (next == cap) break;
    cap = next;
  }
  WindowChoice choice;
  choice.frequency = w;
  choice.block = BlockLength(w, h, total / static_cast<long>(data.size()), model.parameters());
  if (given) {
    choice.half_window = *given;
    return choice;
  }
  // The smallest residual up to the cap.
  const long strided_block = std::max<long>(1, choice.block / stride);
  double best_rms = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  for (size_t i = 0; i <= cap; ++i) {
    Stack(model, DifferentiateAll(data, ladder[i], stride), Eigen::VectorXd::Ones(model.joints),
          strided_block, &A, &b);
    const double rms =
        LeastSquares(A, b).residual.norm() / std::sqrt(static_cast<double>(b.size()));
    if (rms < best_rms) {
      best_rms = rms;
      choice.half_window = ladder[i];
    }
  }
  return choice;
}

// Derivatives of finite data can still overflow (a sample time of 1e-300 s, angles of 1e300):
// bad data, not an estimate.
void RequireFiniteDerivatives(const std::vector<MotionData>& data,
                              const std::vector<Derivatives>& files) {
  for (size_t i = 0; i < files.size(); ++i) {
    const Derivatives& d = files[i];
    if (!(d.q.allFinite() && d.qd.allFinite() && d.qdd.allFinite())) {
      throw DataError(fmt::format(
          "{}: the angles' derivatives overflow (sampled every {:.3g} s): the times or angles "
          "are not those of a motion (seconds and radians)",
          data[i].source, data[i].sample_time()));
    }
  }
}

// At least kEquationsPerParameter stacked equations per base parameter.
void RequireEquations(const RegressorModel& model, const std::vector<Derivatives>& files,
                      long block, long shortest, int m) {
  long equations = 0;
  for (const auto& d : files) equations += model.joints * (d.q.rows() / block);
  const long needed = kEquationsPerParameter * model.parameters();
  if (equations < needed) {
    throw DataError(fmt::format(
        "a differentiator window of {} samples leaves {} equations in files of {} samples or "
        "more, fewer than the {} that {} parameters need: use a narrower window or more samples",
        2 * m + 1, equations, shortest, needed, model.parameters()));
  }
}

// Every file has the model's joints.
void RequireJoints(const RegressorModel& model, const std::vector<MotionData>& data) {
  for (const MotionData& file : data) {
    if (file.q.cols() != model.joints) {
      throw DataError(fmt::format("{}: a motion of {} joints for an arm of {}", file.source,
                                  file.q.cols(), model.joints));
    }
  }
}

}  // namespace

RegressorModel TwoLinkRegressorModel() {
  RegressorModel m;
  m.joints = 2;
  m.nonzero_parameters = true;
  for (const auto& info : model::BaseParameterInfos()) m.names.emplace_back(info.name);
  m.regressor = [](const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                   Eigen::MatrixXd& Y) {
    Y = model::Regressor(Eigen::Vector2d(q), Eigen::Vector2d(qd), Eigen::Vector2d(qdd));
  };
  return m;
}

int ChooseHalfWindow(const std::vector<MotionData>& data) {
  return ChooseWindow(TwoLinkRegressorModel(), data, std::nullopt).half_window;
}

Identification Identify(const std::vector<MotionData>& data, const model::ArmParameters& like,
                        const IdentifyOptions& options) {
  Identification id = IdentifyBase(data, TwoLinkRegressorModel(), options);
  std::string why;
  id.arm = model::Realize(id.value, like, &why);
  if (!id.arm) id.flags.push_back("physically impossible: " + why);
  return id;
}

Identification IdentifyBase(const std::vector<MotionData>& data, const RegressorModel& model,
                            const IdentifyOptions& options) {
  RequireJoints(model, data);
  // Stage 1: the differentiator's window (one, in samples, for files of one rate), and the
  // derivatives of each file.
  for (const MotionData& file : data) {
    const double T = file.sample_time(), T0 = data.front().sample_time();
    if (std::abs(T - T0) > kRateTolerance * T0) {
      throw DataError(
          fmt::format("{}: sampled every {:.6g} s, {} every {:.6g} s: identify files "
                      "of one rate together (resample one)",
                      file.source, T, data.front().source, T0));
    }
  }
  long shortest = std::numeric_limits<long>::max();
  for (const MotionData& file : data) shortest = std::min<long>(shortest, file.t.size());
  const WindowChoice choice = ChooseWindow(model, data, options.half_window);  // given m kept
  const int m = choice.half_window;
  if (m < kMinHalfWindow || 2L * m + 1 + model.parameters() > shortest) {
    throw DataError(fmt::format("{} samples are too few for a differentiator window of {}",
                                shortest, 2 * m + 1));
  }
  const std::vector<Derivatives> files = DifferentiateAll(data, m, 1);
  RequireFiniteDerivatives(data, files);
  Identification id;
  id.names = model.names;
  long fewest = std::numeric_limits<long>::max();
  for (const auto& d : files) {
    id.half_windows.push_back(m);
    id.samples += d.q.rows();
    fewest = std::min<long>(fewest, d.q.rows());
  }
  // The block from the samples the window leaves (fewer than the file's), and enough equations
  // for every parameter.
  id.block = BlockLength(choice.frequency, data.front().sample_time(), fewest, model.parameters());
  RequireEquations(model, files, id.block, shortest, m);
  // Stage 2: ordinary least squares, for each joint's residual level.
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  Stack(model, files, Eigen::VectorXd::Ones(model.joints), id.block, &A, &b);
  // Finite derivatives can still overflow in the regressor (squared velocities of angles of
  // 1e300): bad data, not an estimate.
  if (!A.allFinite() || !b.allFinite()) {
    throw DataError(fmt::format(
        "{}: the dynamics' regressor overflows: the angles, velocities or torques are not those "
        "of a motion (radians, N m)",
        data.front().source));
  }
  const Eigen::VectorXd ols_rms = JointRms(LeastSquares(A, b).residual, model.joints);
  if (!ols_rms.allFinite()) {
    throw DataError(fmt::format(
        "{}: the least-squares fit overflows: the angles, times or torques are not those of a "
        "motion (radians, seconds, N m)",
        data.front().source));
  }
  // Stage 3: each joint weighted by its residual level (a floor keeps noise-free data finite).
  const double floor = 1e-12 * std::max(1.0, b.cwiseAbs().maxCoeff());
  const Eigen::VectorXd joint_scale = ols_rms.cwiseMax(floor);
  Stack(model, files, joint_scale, id.block, &A, &b);
  const Fit fit = LeastSquares(A, b);
  // Data of an absurd scale (torques of 1e300 N m) overflow in the fit's sums of squares even
  // with a finite regressor: bad data, never a NaN estimate.
  if (!fit.value.allFinite()) {
    throw DataError(fmt::format(
        "{}: the least-squares fit overflows: the angles, times or torques are not those of a "
        "motion (radians, seconds, N m)",
        data.front().source));
  }
  id.value = fit.value;
  id.covariance = fit.covariance;
  id.std = fit.covariance.diagonal().cwiseSqrt();
  id.condition_number = fit.condition_number;
  id.residual_rms = JointRms(fit.residual, model.joints).cwiseProduct(joint_scale);
  // Stage 4: what the estimate can be trusted for.
  Judge(options, model, &id);
  return id;
}

}  // namespace armctl::ident
