#include "armctl/ident/excitation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

#include "armctl/demand.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/model/arm_dynamics.hpp"
#include "armctl/model/base_parameters.hpp"

namespace armctl::ident {

namespace {

constexpr double kInfeasible = std::numeric_limits<double>::infinity();
constexpr int kBisections = 24;  // of the common torque scale: 6e-8 of the amplitude

using Grid = std::vector<double>;

Grid UniformGrid(double duration, long points, bool closed) {
  Grid t(static_cast<size_t>(points));
  const double dt = duration / static_cast<double>(closed ? points - 1 : points);
  for (long i = 0; i < points; ++i) t[static_cast<size_t>(i)] = static_cast<double>(i) * dt;
  return t;
}

// The coefficients of every joint from the free vector: per joint a_1..a_{N-1}, then
// b_2..b_N; a_N and b_1 make qd(0) = qdd(0) = 0.
void Unpack(const Eigen::VectorXd& x, int n, int joints, Eigen::MatrixXd* a, Eigen::MatrixXd* b) {
  a->setZero(joints, n);
  b->setZero(joints, n);
  const long per_joint = 2L * (n - 1);
  for (int j = 0; j < joints; ++j) {
    const auto v = x.segment(static_cast<long>(j) * per_joint, per_joint);
    for (int k = 0; k < n - 1; ++k) (*a)(j, k) = v(k);
    for (int k = 1; k < n; ++k) (*b)(j, k) = v(n - 1 + k - 1);
    (*a)(j, n - 1) = -a->row(j).head(n - 1).sum();
    double weighted = 0.0;
    for (int k = 1; k < n; ++k) weighted += (k + 1) * (*b)(j, k);
    (*b)(j, 0) = -weighted;
  }
}

// The trajectory's values over a grid.
struct Samples {
  Eigen::MatrixXd q, qd, qdd;  // joints x times
};

Samples Sample(const FourierTrajectory& f, const Grid& t) {
  const long n = f.joints(), m = static_cast<long>(t.size());
  Samples s{Eigen::MatrixXd(n, m), Eigen::MatrixXd(n, m), Eigen::MatrixXd(n, m)};
  for (size_t i = 0; i < t.size(); ++i) {
    const FourierTrajectory::Point p = f.At(t[i]);
    const long c = static_cast<long>(i);
    s.q.col(c) = p.q;
    s.qd.col(c) = p.qd;
    s.qdd.col(c) = p.qdd;
  }
  return s;
}

// The sine and cosine of each harmonic at each time of a grid, computed once: a trajectory's
// samples on the grid are then matrix products (the search evaluates thousands of shapes on
// one grid; the sines were 90 % of its time).
struct GridBasis {
  Eigen::RowVectorXd w;      ///< rad/s, the harmonics' angular frequencies
  Eigen::MatrixXd sin, cos;  ///< harmonics x times
};

GridBasis BasisOn(double wf, int harmonics, const Grid& t) {
  GridBasis g;
  g.w = Eigen::RowVectorXd::LinSpaced(harmonics, 1.0, harmonics) * wf;
  g.sin.resize(harmonics, static_cast<long>(t.size()));
  g.cos.resize(harmonics, static_cast<long>(t.size()));
  for (long i = 0; i < static_cast<long>(t.size()); ++i) {
    for (int k = 0; k < harmonics; ++k) {
      g.sin(k, i) = std::sin(g.w(k) * t[static_cast<size_t>(i)]);
      g.cos(k, i) = std::cos(g.w(k) * t[static_cast<size_t>(i)]);
    }
  }
  return g;
}

// As Sample, on a grid's basis: q = c + (a/w) S - (b/w) C, qd = a C + b S,
// qdd = (b w) C - (a w) S.
Samples Sample(const FourierTrajectory& f, const GridBasis& g) {
  const Eigen::MatrixXd a_w = f.a.array().rowwise() / g.w.array();
  const Eigen::MatrixXd b_w = f.b.array().rowwise() / g.w.array();
  const Eigen::MatrixXd aw = f.a.array().rowwise() * g.w.array();
  const Eigen::MatrixXd bw = f.b.array().rowwise() * g.w.array();
  Samples s;
  s.q = (a_w * g.sin - b_w * g.cos).colwise() + f.c;
  s.qd = f.a * g.cos + f.b * g.sin;
  s.qdd = bw * g.cos - aw * g.sin;
  return s;
}

// The condition number of the regressor stacked over the samples, columns scaled to unit norm:
// the square root of that of its scaled Gram matrix.
double ScaledCondition(const ExcitationModel& model, const Samples& s) {
  const long p = model.regressor.parameters();
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(p, p), Y;
  Eigen::VectorXd q, qd, qdd;
  for (long i = 0; i < s.q.cols(); ++i) {
    q = s.q.col(i), qd = s.qd.col(i), qdd = s.qdd.col(i);
    model.regressor.regressor(q, qd, qdd, Y);
    gram.noalias() += Y.transpose() * Y;
  }
  const Eigen::VectorXd d = gram.diagonal().cwiseSqrt();
  if (!(d.minCoeff() > 0.0)) return kInfeasible;
  const Eigen::MatrixXd scaled =
      d.cwiseInverse().asDiagonal() * gram * d.cwiseInverse().asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled, Eigen::EigenvaluesOnly);
  const double low = eig.eigenvalues()(0), high = eig.eigenvalues()(p - 1);
  return low > high * 1e-28 ? std::sqrt(high / low) : kInfeasible;
}

// The largest |tau| of the nominal arm over the samples, per joint.
Eigen::VectorXd PeakTorque(const ExcitationModel& model, const Samples& s) {
  Eigen::VectorXd peak = Eigen::VectorXd::Zero(s.q.rows()), q, qd, qdd, u;
  for (long i = 0; i < s.q.cols(); ++i) {
    q = s.q.col(i), qd = s.qd.col(i), qdd = s.qdd.col(i);
    model.inverse_dynamics(q, qd, qdd, u);
    ARMCTL_DEMAND(u.size() == peak.size(), "ExcitationModel: n torques");
    peak = peak.cwiseMax(u.cwiseAbs());
  }
  return peak;
}

// The largest |tau_j| / u_max_j of the nominal arm over the samples.
double TorqueRatio(const ExcitationModel& model, const Samples& s, const Eigen::VectorXd& u_max) {
  return PeakTorque(model, s).cwiseQuotient(u_max).maxCoeff();
}

// A trajectory fitted to the limits, with its samples on the grid it was fitted on.
struct Fitted {
  FourierTrajectory trajectory;
  Samples samples;
};

// A coefficient shape made a trajectory within the limits on a grid (see the header), from the
// shape's samples there (`unit`: offsets zero): each joint centred and scaled to its range and
// velocity limit, then all scaled about their centres until the torques fit. nullopt when
// even standing still at the centre needs more torque than allowed.
std::optional<Fitted> FitToLimits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double wf,
                                  const ExcitationModel& model, const ExcitationLimits& limits,
                                  const Samples& unit) {
  const int joints = limits.joints();
  Eigen::VectorXd scale(joints), middle(joints);
  for (int j = 0; j < joints; ++j) {
    const double high = unit.q.row(j).maxCoeff(), low = unit.q.row(j).minCoeff();
    const double speed = unit.qd.row(j).cwiseAbs().maxCoeff();
    if (!(high - low > 0.0) || !(speed > 0.0)) return std::nullopt;  // a joint that does not move
    scale(j) =
        std::min((limits.q_max(j) - limits.q_min(j)) / (high - low), limits.qd_max(j) / speed);
    middle(j) = (high + low) / 2.0;
  }
  const Eigen::VectorXd centre = (limits.q_max + limits.q_min) / 2.0;
  // The scaled trajectory's samples are the shape's, scaled about the centre: linear in the
  // scale, so the bisection evaluates no sine.
  const auto scaled = [&](double lambda) {
    const Eigen::VectorXd s = lambda * scale;
    Fitted f{FourierTrajectory{wf, centre - s.cwiseProduct(middle), s.asDiagonal() * a,
                               s.asDiagonal() * b},
             Samples{}};
    f.samples.q = (s.asDiagonal() * (unit.q.colwise() - middle)).colwise() + centre;
    f.samples.qd = s.asDiagonal() * unit.qd;
    f.samples.qdd = s.asDiagonal() * unit.qdd;
    return f;
  };
  const auto fits = [&](double lambda) {
    return TorqueRatio(model, scaled(lambda).samples, limits.u_max) <= 1.0;
  };
  if (fits(1.0)) return scaled(1.0);
  if (!fits(0.0)) return std::nullopt;
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < kBisections; ++i) {
    const double mid = (lo + hi) / 2.0;
    (fits(mid) ? lo : hi) = mid;
  }
  return scaled(lo);
}

// Nelder-Mead minimisation of f from x0 with an initial step, at most `budget` evaluations
// (the standard coefficients: reflection 1, expansion 2, contraction 1/2, shrink 1/2).
template <typename F>
Eigen::VectorXd NelderMead(const F& f, const Eigen::VectorXd& x0, double step, int budget,
                           int* evaluations) {
  const long n = x0.size();
  std::vector<Eigen::VectorXd> x(static_cast<size_t>(n + 1), x0);
  std::vector<double> fx(static_cast<size_t>(n + 1));
  const auto eval = [&](const Eigen::VectorXd& v) {
    ++*evaluations;
    return f(v);
  };
  for (long i = 0; i < n; ++i) x[static_cast<size_t>(i + 1)](i) += step;
  for (size_t i = 0; i < x.size(); ++i) fx[i] = eval(x[i]);
  std::vector<size_t> order(x.size());
  int used = static_cast<int>(x.size());
  while (used < budget) {
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t l, size_t r) { return fx[l] < fx[r]; });
    const size_t best = order.front(), worst = order.back(), second = order[order.size() - 2];
    if (std::isfinite(fx[best]) && fx[worst] - fx[best] <= 1e-10 * fx[best]) break;
    Eigen::VectorXd centroid = Eigen::VectorXd::Zero(n);
    for (size_t i = 0; i + 1 < order.size(); ++i) centroid += x[order[i]];
    centroid /= static_cast<double>(n);
    const Eigen::VectorXd reflected = centroid + (centroid - x[worst]);
    const double fr = eval(reflected);
    ++used;
    if (fr < fx[best]) {
      const Eigen::VectorXd expanded = centroid + 2.0 * (centroid - x[worst]);
      const double fe = eval(expanded);
      ++used;
      if (fe < fr) {
        x[worst] = expanded, fx[worst] = fe;
      } else {
        x[worst] = reflected, fx[worst] = fr;
      }
      continue;
    }
    if (fr < fx[second]) {
      x[worst] = reflected, fx[worst] = fr;
      continue;
    }
    const Eigen::VectorXd contracted = centroid + 0.5 * (x[worst] - centroid);
    const double fc = eval(contracted);
    ++used;
    if (fc < fx[worst]) {
      x[worst] = contracted, fx[worst] = fc;
      continue;
    }
    for (size_t i = 0; i < x.size(); ++i) {  // shrink towards the best
      if (i == best) continue;
      x[i] = x[best] + 0.5 * (x[i] - x[best]);
      fx[i] = eval(x[i]);
      ++used;
    }
  }
  return x[static_cast<size_t>(std::min_element(fx.begin(), fx.end()) - fx.begin())];
}

// Standing still at the centre of the joint ranges must be possible at all.
void RequireHoldingAtTheCentre(const ExcitationModel& model, const ExcitationLimits& limits) {
  const Eigen::VectorXd centre = (limits.q_max + limits.q_min) / 2.0;
  const Eigen::VectorXd rest = Eigen::VectorXd::Zero(centre.size());
  Eigen::VectorXd hold;
  model.inverse_dynamics(centre, rest, rest, hold);
  ARMCTL_DEMAND(hold.size() == centre.size(), "ExcitationModel: n torques");
  Eigen::Index j = 0;
  if ((hold.cwiseAbs() - limits.u_max).maxCoeff(&j) <= 0.0) return;
  const auto list = [](const Eigen::VectorXd& v, const char* spec) {
    std::string text;
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      text += (i > 0 ? ", " : "") + fmt::format(fmt::runtime(spec), v(i));
    }
    return text;
  };
  throw std::invalid_argument(fmt::format(
      "limits: holding the arm at the centre of the joint ranges ({}) rad needs {:.4g} N m at "
      "joint {}, more than its torque limit {:g} (the holding torques: {} N m)",
      list(centre, "{:.3g}"), std::abs(hold(j)), j + 1, limits.u_max(j), list(hold, "{:.4g}")));
}

}  // namespace

std::string ExcitationLimits::Validate() const {
  const long n = q_min.size();
  if (n < 1 || n > kMaxMotionJoints || q_max.size() != n || qd_max.size() != n ||
      u_max.size() != n) {
    return fmt::format(
        "limits: q_min, q_max, qd_max and u_max need one entry per joint, 1 to {} (got {}, {}, "
        "{}, {})",
        kMaxMotionJoints, q_min.size(), q_max.size(), qd_max.size(), u_max.size());
  }
  for (int j = 0; j < n; ++j) {
    const int joint = j + 1;
    if (!(std::isfinite(q_min(j)) && std::isfinite(q_max(j)) && q_min(j) < q_max(j))) {
      return fmt::format("q{}: the joint range must be finite with min < max (got {} .. {})", joint,
                         q_min(j), q_max(j));
    }
    if (!(q_min(j) >= -2.0 * std::numbers::pi && q_max(j) <= 2.0 * std::numbers::pi)) {
      return fmt::format("q{}: the joint range must lie in [-2 pi, 2 pi] rad (got {} .. {})", joint,
                         q_min(j), q_max(j));
    }
    if (!(qd_max(j) > 0.0 && qd_max(j) <= 1e3)) {
      return fmt::format("dq{}: the velocity limit must be in (0, 1000] rad/s (got {})", joint,
                         qd_max(j));
    }
    if (!(u_max(j) > 0.0 && u_max(j) <= 1e6)) {
      return fmt::format("u{}: the torque limit must be in (0, 1e6] N m (got {})", joint, u_max(j));
    }
  }
  return {};
}

std::string ExcitationOptions::Validate() const {
  if (!(duration >= 0.1 && duration <= 1e4)) {
    return fmt::format("duration: must be in [0.1, 10000] s (got {})", duration);
  }
  if (!(harmonics >= 2 && harmonics <= 20)) {
    return fmt::format("harmonics: must be in [2, 20] (got {})", harmonics);
  }
  if (!(sample_time > 0.0 && duration / sample_time <= static_cast<double>(kMaxExcitationRows))) {
    return fmt::format("sample_time: must be > 0 with at most {} samples per period (got {} s)",
                       kMaxExcitationRows, sample_time);
  }
  // Ten samples per period of the highest harmonic, so that the reference is smooth.
  if (!(harmonics * sample_time * 10.0 <= duration)) {
    return fmt::format(
        "sample_time: {} s gives fewer than 10 samples per period of the highest harmonic "
        "({} s); use a longer duration, fewer harmonics or a shorter sample time",
        sample_time, duration / harmonics);
  }
  if (!(starts >= 1 && starts <= 64)) {
    return fmt::format("starts: must be in [1, 64] (got {})", starts);
  }
  if (!(evaluations >= 10 && evaluations <= 1'000'000)) {
    return fmt::format("evaluations: must be in [10, 1000000] (got {})", evaluations);
  }
  return {};
}

FourierTrajectory::Point FourierTrajectory::At(double t) const {
  Point p{c, Eigen::VectorXd::Zero(c.size()), Eigen::VectorXd::Zero(c.size())};
  for (long k = 0; k < a.cols(); ++k) {
    const double w = wf * static_cast<double>(k + 1);
    const double s = std::sin(w * t), co = std::cos(w * t);
    p.q += (a.col(k) * s - b.col(k) * co) / w;
    p.qd += a.col(k) * co + b.col(k) * s;
    p.qdd += w * (b.col(k) * co - a.col(k) * s);
  }
  return p;
}

ExcitationModel TwoLinkExcitationModel(const model::ArmParameters& nominal) {
  ExcitationModel m;
  m.regressor = TwoLinkRegressorModel();
  m.inverse_dynamics = [nominal](const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                 const Eigen::VectorXd& qdd, Eigen::VectorXd& tau) {
    tau = model::InverseDynamics(nominal, q, qd, qdd);
  };
  return m;
}

Excitation DesignExcitation(const model::ArmParameters& nominal, const ExcitationLimits& limits,
                            const ExcitationOptions& options) {
  return DesignExcitation(TwoLinkExcitationModel(nominal), limits, options);
}

Excitation DesignExcitation(const ExcitationModel& model, const ExcitationLimits& limits,
                            const ExcitationOptions& options) {
  if (std::string why = limits.Validate(); !why.empty()) throw std::invalid_argument(why);
  if (limits.joints() != model.joints()) {
    throw std::invalid_argument(
        fmt::format("limits: {} joints given, the arm has {}", limits.joints(), model.joints()));
  }
  if (std::string why = options.Validate(); !why.empty()) throw std::invalid_argument(why);
  const int n = options.harmonics;
  const int joints = model.joints();
  const double wf = 2.0 * std::numbers::pi / options.duration;
  // The search grid: 40 points per period of the highest harmonic.
  const Grid search = UniformGrid(options.duration, std::max<long>(200, 40L * n), false);
  const GridBasis basis = BasisOn(wf, n, search);

  RequireHoldingAtTheCentre(model, limits);

  // The objective: the scaled regressor's condition number of a shape fitted to the limits.
  const auto objective = [&](const Eigen::VectorXd& x) {
    Eigen::MatrixXd a, b;
    Unpack(x, n, joints, &a, &b);
    const Samples unit = Sample(FourierTrajectory{wf, Eigen::VectorXd::Zero(joints), a, b}, basis);
    const auto fitted = FitToLimits(a, b, wf, model, limits, unit);
    return fitted ? ScaledCondition(model, fitted->samples) : kInfeasible;
  };

  // Nelder-Mead from several random starts (coefficients falling off as 1/k), the best kept.
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd best_x;
  double best_f = kInfeasible;
  int evaluations = 0;
  for (int start = 0; start < options.starts; ++start) {
    Eigen::VectorXd x0(2L * joints * (n - 1));
    for (long i = 0; i < x0.size(); ++i) {
      const long k = i % (n - 1);
      x0(i) = normal(rng) / static_cast<double>(k + 1);
    }
    const Eigen::VectorXd x = NelderMead(objective, x0, 0.3, options.evaluations, &evaluations);
    if (const double fx = objective(x); fx < best_f || best_x.size() == 0) {
      best_f = fx;
      best_x = x;
    }
    if (options.progress) options.progress(start + 1, options.starts, best_f);
  }

  // The trajectory fitted to the limits at every output sample, and what it reaches there.
  Eigen::MatrixXd a, b;
  Unpack(best_x, n, joints, &a, &b);
  const long rows = std::lround(options.duration / options.sample_time) + 1;
  const Grid output = UniformGrid(options.duration, rows, true);
  const auto fitted =
      FitToLimits(a, b, wf, model, limits,
                  Sample(FourierTrajectory{wf, Eigen::VectorXd::Zero(joints), a, b}, output));
  if (!fitted || !std::isfinite(best_f)) {
    throw std::invalid_argument(
        "limits: no trajectory found that moves every joint within the limits");
  }
  Excitation e;
  e.trajectory = fitted->trajectory;
  e.duration = options.duration;
  e.sample_time = options.duration / static_cast<double>(rows - 1);
  const Samples& s = fitted->samples;
  e.condition_number = ScaledCondition(model, s);
  e.q_low = s.q.rowwise().minCoeff();
  e.q_high = s.q.rowwise().maxCoeff();
  e.qd_peak = s.qd.cwiseAbs().rowwise().maxCoeff();
  e.u_peak = PeakTorque(model, s);
  e.evaluations = evaluations;
  return e;
}

std::string ExcitationCsvHeader(int joints) {
  std::string header = "t";
  for (const char* prefix : {"q", "dq", "ddq", "u"}) {
    for (int j = 1; j <= joints; ++j) header += fmt::format(",{}{}", prefix, j);
  }
  return header;
}

std::string ExcitationCsv(const Excitation& e, const model::ArmParameters& nominal) {
  return ExcitationCsv(e, TwoLinkExcitationModel(nominal));
}

std::string ExcitationCsv(const Excitation& e, const ExcitationModel& model) {
  const long rows = std::lround(e.duration / e.sample_time) + 1;
  const int n = e.trajectory.joints();
  ARMCTL_DEMAND(n == model.joints(), "ExcitationCsv: an excitation of the model's joints");
  std::string out = ExcitationCsvHeader(n);
  out += '\n';
  out.reserve(out.size() + static_cast<size_t>(rows) * 80 * static_cast<size_t>(n));
  Eigen::VectorXd u;
  const auto row = std::back_inserter(out);
  for (long i = 0; i < rows; ++i) {
    const double t = static_cast<double>(i) * e.sample_time;
    const FourierTrajectory::Point p = e.trajectory.At(t);
    model.inverse_dynamics(p.q, p.qd, p.qdd, u);
    fmt::format_to(row, "{}", t);
    for (const Eigen::VectorXd* v :
         {&p.q, &p.qd, &p.qdd, static_cast<const Eigen::VectorXd*>(&u)}) {
      for (int j = 0; j < n; ++j) fmt::format_to(row, ",{}", (*v)(j));
    }
    out += '\n';
  }
  return out;
}

}  // namespace armctl::ident
