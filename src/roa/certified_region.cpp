#include "armctl/roa/certified_region.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "armctl/demand.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/model/arm_dynamics.hpp"

namespace armctl::roa {

namespace {

using Eigen::MatrixXd;
using model::Vector4d;

// A Lyapunov matrix whose eigenvalues span more than this ratio is singular to working
// precision for CertifyLevel (a margin of 1e4 over 1 / eps, not a tuning knob).
constexpr double kMinRelativeEigenvalue = 1e-12;

// The fraction of each bound's square the LMIs leave unused.
constexpr double kBoundRoom = 1e-3;
// The solver's own re-check of the bounds: they need only hold to its accuracy there, since the
// level is fitted to them exactly afterwards and the region re-checked (CheckEllipsoid).
constexpr double kBoundTolerance = 1e-4;

double Sinc(double x) { return x == 0.0 ? 1.0 : std::sin(x) / x; }

double MinEigenvalue(const MatrixXd& S) {
  return Eigen::SelfAdjointEigenSolver<MatrixXd>(0.5 * (S + S.transpose()), Eigen::EigenvaluesOnly)
      .eigenvalues()(0);
}

// The box's gravity premise bounds: s1 = sinc q1 over |q1| <= b1, s12 = sinc(q1 + q2) over
// |q1 + q2| <= b1 + b2 (sinc decreases on [0, pi]).
struct GravityPremises {
  double s1_lo, s12_lo;
};

GravityPremises GravityBounds(const Vector4d& box) {
  if (!(box(0) + box(1) < std::numbers::pi)) {
    throw std::invalid_argument(
        fmt::format("box: |q1| + |q2| bounds must stay below pi (got {} + {})", box(0), box(1)));
  }
  return {Sinc(box(0)), Sinc(box(0) + box(1))};
}

// -B G(q) = B Gamma [q1; q2]: Gamma at the premises (s1, s12).
Eigen::Matrix2d Gamma(const model::ArmParameters& p, double s1, double s12) {
  const Eigen::Vector2d gc = model::GravityCoefficients(p);
  const double g1 = gc(0), g2 = gc(1);
  Eigen::Matrix2d G;
  G << g1 * s1 + g2 * s12, g2 * s12, g2 * s12, g2 * s12;
  return G;
}

}  // namespace

double EllipsoidVolume(const MatrixXd& P, double level) {
  const double n = static_cast<double>(P.rows());
  const double unit_ball = std::pow(std::numbers::pi, n / 2.0) / std::tgamma(n / 2.0 + 1.0);
  return unit_ball * std::pow(level, n / 2.0) / std::sqrt(P.determinant());
}

Certificate LargestInvariantEllipsoid(const PolytopicLoop& loop, const lmi::LmiOptions& options) {
  if (loop.vertices.empty()) throw std::invalid_argument("a polytopic loop needs a vertex");
  const Eigen::Index n = loop.vertices.front().rows();
  lmi::LmiProblem p;
  const auto X = p.NewSymmetric(static_cast<int>(n), "X");
  const lmi::AffineExpr Xe(X);
  p.Add(Xe > 0, "X > 0");
  const auto lyapunov = [&](const MatrixXd& A) { return A * Xe + Xe * MatrixXd(A.transpose()); };
  for (size_t v = 0; v < loop.vertices.size(); ++v) {
    p.Add(lyapunov(loop.vertices[v]) < 0, fmt::format("decrease on vertex {}", v + 1));
  }
  for (size_t v = 0; v < loop.pair_sums.size(); ++v) {
    p.Add(lyapunov(loop.pair_sums[v]) <= 0, fmt::format("decrease on pair {}", v + 1));
  }
  // The bounds with a little room (the objective pushes the ellipsoid onto them, and a solver's
  // point is on a boundary only to its accuracy); the level is fitted to them exactly below.
  for (const Bound& b : loop.bounds) {
    const MatrixXd c = b.c;
    const double room = (1.0 - kBoundRoom) * b.limit * b.limit;
    // c X c' <= limit^2 is linear in X: a 1 x 1 LMI (the 5 x 5 Schur block is equivalent but
    // ill-conditioned where the ellipsoid is flat).
    p.Add(lmi::Constant(MatrixXd::Constant(1, 1, room)) - c * Xe * MatrixXd(c.transpose()) >= 0,
          b.name);
  }
  p.Minimize(-1.0 * lmi::Trace(Xe));
  // A point the solver returns counts only when it passes the LMI layer's re-check. One that
  // misses it by the solver's accuracy (the largest ellipsoid sits on the boundary of the
  // feasible set) is solved again with more room: a 1000x larger strict margin, then also the
  // other backend.
  lmi::LmiOptions o = options;
  o.nonstrict_tolerance = std::max(o.nonstrict_tolerance, kBoundTolerance);
  lmi::LmiResult r = lmi::Solve(p, o);
  int solves = 1;
  for (int retry = 0; retry < 2 && r.status == lmi::LmiStatus::kNumericalTrouble; ++retry) {
    o.strict_margin *= 1e3;
    if (retry == 1) {
      o.backend =
          o.backend == lmi::SdpBackend::kCsdp ? lmi::SdpBackend::kDsdp : lmi::SdpBackend::kCsdp;
    }
    r = lmi::Solve(p, o);
    ++solves;
  }
  Certificate out;
  out.solves = solves;
  out.method = fmt::format(
      "largest-trace ellipsoid {{x' X^-1 x <= 1}} with A_v X + X A_v' < 0 on {} vertices{} and "
      "{} bounds, by LMIs ({}), re-checked by eigenvalues",
      loop.vertices.size(),
      loop.pair_sums.empty() ? "" : fmt::format(" and {} pair sums", loop.pair_sums.size()),
      loop.bounds.size(), r.solver);
  if (!(r.ok() && r.certified)) {
    out.status = r.ok() ? lmi::LmiStatus::kNumericalTrouble : r.status;
    out.message = fmt::format("no certified ellipsoid: {}", r.message);
    return out;
  }
  // The region from the solution, at the largest level its bounds allow (the vertex conditions
  // do not depend on the level: the LMIs' room is given back), then the same eigenvalue check
  // a given ellipsoid gets.
  const MatrixXd Xv = r.Value(X);
  double level = loop.bounds.empty() ? 1.0 : std::numeric_limits<double>::infinity();
  for (const Bound& b : loop.bounds) {
    level = std::min(level, b.limit * b.limit / (b.c * Xv * b.c.transpose())(0, 0));
  }
  Certificate checked = CheckEllipsoid(loop, Xv.inverse(), level);
  checked.method = out.method;
  checked.solves = solves;
  if (!checked.ok()) checked.message = "the solver's point fails the re-check: " + checked.message;
  return checked;
}

Certificate CheckEllipsoid(const PolytopicLoop& loop, const MatrixXd& P, double level) {
  Certificate out;
  out.method = "a given ellipsoid, checked by eigenvalues";
  double worst = std::numeric_limits<double>::infinity();
  std::string failed;
  const auto check = [&](double value, bool strict, const std::string& what) {
    if (strict) worst = std::min(worst, value);
    if ((strict ? !(value > 0.0) : value < -1e-9) && failed.empty()) failed = what;
  };
  check(MinEigenvalue(P), true, "P > 0");
  // Scaled by ||P|| so the strictness is relative to the matrix, not its units.
  const double scale = P.norm();
  for (size_t v = 0; v < loop.vertices.size(); ++v) {
    const MatrixXd& A = loop.vertices[v];
    check(MinEigenvalue(-(A.transpose() * P + P * A)) / scale, true,
          fmt::format("decrease on vertex {}", v + 1));
  }
  for (size_t v = 0; v < loop.pair_sums.size(); ++v) {
    const MatrixXd& S = loop.pair_sums[v];
    check(MinEigenvalue(-(S.transpose() * P + P * S)) / scale, false,
          fmt::format("decrease on pair {}", v + 1));
  }
  const MatrixXd Pinv = P.inverse();
  for (const Bound& b : loop.bounds) {
    // max of |c x| on the ellipsoid is sqrt(level c P^-1 c').
    const double reach = std::sqrt(level * (b.c * Pinv * b.c.transpose())(0, 0));
    check((b.limit - reach) / b.limit, false, b.name);
  }
  out.min_eigenvalue = worst;
  if (!failed.empty()) {
    out.status = lmi::LmiStatus::kInfeasible;
    out.message = fmt::format("not certified: {} fails", failed);
    return out;
  }
  out.status = lmi::LmiStatus::kFeasible;
  out.region = Ellipsoid{P, level, EllipsoidVolume(P, level)};
  return out;
}

std::vector<Bound> StateBounds(const Vector4d& box,
                               const std::optional<Eigen::Vector2d>& velocity_limit) {
  static const char* kNames[] = {"|q1|", "|q2|", "|q1dot|", "|q2dot|"};
  std::vector<Bound> out;
  for (int k = 0; k < 4; ++k) {
    double limit = box(k);
    if (k >= 2 && velocity_limit) limit = std::min(limit, (*velocity_limit)(k - 2));
    out.push_back(
        {Eigen::RowVector4d::Unit(k), limit, fmt::format("{} <= {:g}", kNames[k], limit)});
  }
  return out;
}

std::vector<MatrixXd> StateFeedbackVertices(const model::ArmParameters& arm,
                                            const Eigen::Matrix<double, 2, 4>& K,
                                            const Vector4d& box) {
  const GravityPremises g = GravityBounds(box);
  const fuzzy::TsModel model(arm, fuzzy::TsModelKind::kExact, box);
  std::vector<MatrixXd> out;
  out.reserve(static_cast<size_t>(model.rules()) * 4);
  for (const fuzzy::Vertex& v : model.vertices()) {
    for (int corner = 0; corner < 4; ++corner) {
      const double s1 = (corner & 2) ? 1.0 : g.s1_lo;
      const double s12 = (corner & 1) ? 1.0 : g.s12_lo;
      Eigen::Matrix<double, 2, 4> feedback = -K;
      feedback.leftCols<2>() += Gamma(arm, s1, s12);
      out.push_back(v.A + v.B * feedback);
    }
  }
  return out;
}

std::array<double, 4> GravityWeights(const Vector4d& box, const Vector4d& x) {
  const GravityPremises g = GravityBounds(box);
  const auto membership = [](double z, double lo) {  // weight of the upper bound 1
    return lo < 1.0 ? std::clamp((z - lo) / (1.0 - lo), 0.0, 1.0) : 0.5;
  };
  const double m1 = membership(Sinc(x(0)), g.s1_lo);
  const double m12 = membership(Sinc(x(0) + x(1)), g.s12_lo);
  return {(1.0 - m1) * (1.0 - m12), (1.0 - m1) * m12, m1 * (1.0 - m12), m1 * m12};
}

namespace {

// The bounds of u = -K x: |K_j x| <= limit_j.
void AddTorqueBounds(const Eigen::Matrix<double, 2, 4>& K, const ArmLimits& limits,
                     std::vector<Bound>* bounds) {
  if (!limits.torque_limit) return;
  for (int j = 0; j < 2; ++j) {
    bounds->push_back({K.row(j), (*limits.torque_limit)(j),
                       fmt::format("|u{}| <= {:g}", j + 1, (*limits.torque_limit)(j))});
  }
}

// A necessary condition of a common P (A_v' P + P A_v < 0 needs A_v Hurwitz; a pair sum's
// <= 0 needs no eigenvalue in the open right half-plane), checked by eigenvalues before any
// solve: a box with an arm the gains cannot hold is refused in microseconds, not after an SDP
// over thousands of blocks. Returns why not, or nullopt.
std::optional<std::string> UnstableVertex(const PolytopicLoop& loop) {
  for (size_t v = 0; v < loop.vertices.size(); ++v) {
    const double growth = loop.vertices[v].eigenvalues().real().maxCoeff();
    if (!(growth < 0.0)) {
      return fmt::format(
          "vertex {} of {} is not Hurwitz (an eigenvalue with real part {:.3g}): no common "
          "Lyapunov matrix exists",
          v + 1, loop.vertices.size(), growth);
    }
  }
  for (size_t v = 0; v < loop.pair_sums.size(); ++v) {
    const double growth = loop.pair_sums[v].eigenvalues().real().maxCoeff();
    if (growth > 1e-12 * std::max(1.0, loop.pair_sums[v].norm())) {
      return fmt::format(
          "pair sum {} of {} has an eigenvalue with real part {:.3g} > 0: no common Lyapunov "
          "matrix exists",
          v + 1, loop.pair_sums.size(), growth);
    }
  }
  return std::nullopt;
}

// A PDC's torque, G(q) - F_i x, within the limits: each rule's |F_i,j x| below limit_j minus
// the largest |G_j(q)| over the box (each |sin| at its largest angle, capped at pi/2).
// Returns why not when gravity alone exceeds a limit.
std::optional<std::string> AddPdcTorqueBounds(const model::ArmParameters& arm,
                                              const std::vector<Eigen::Matrix<double, 2, 4>>& F,
                                              const Vector4d& box, const ArmLimits& limits,
                                              std::vector<Bound>* bounds) {
  if (!limits.torque_limit) return std::nullopt;
  const Eigen::Vector2d gc = model::GravityCoefficients(arm);
  const double g1 = gc(0), g2 = gc(1);
  const double half_pi = std::numbers::pi / 2;
  const double s12 = std::sin(std::min(box(0) + box(1), half_pi));
  const Eigen::Vector2d g(g1 * std::sin(std::min(box(0), half_pi)) + g2 * s12, g2 * s12);
  for (size_t i = 0; i < F.size(); ++i) {
    for (int j = 0; j < 2; ++j) {
      const double room = (*limits.torque_limit)(j)-g(j);
      if (!(room > 0.0)) {
        return fmt::format("the torque limit {:g} N m of joint {} is below gravity's {:g}",
                           (*limits.torque_limit)(j), j + 1, g(j));
      }
      bounds->push_back(
          {F[i].row(j), room, fmt::format("|F{} row {} x| <= {:g}", i + 1, j + 1, room)});
    }
  }
  return std::nullopt;
}

}  // namespace

Certificate CertifyStateFeedback(const model::ArmParameters& arm,
                                 const Eigen::Matrix<double, 2, 4>& K, const ArmLimits& limits,
                                 const lmi::LmiOptions& options) {
  PolytopicLoop loop;
  loop.vertices = StateFeedbackVertices(arm, K, limits.box);
  loop.bounds = StateBounds(limits.box, limits.velocity_limit);
  AddTorqueBounds(K, limits, &loop.bounds);
  Certificate c = LargestInvariantEllipsoid(loop, options);
  c.method =
      "u = -K x on the exact TS embedding of the arm with gravity (64 vertices): " + c.method;
  return c;
}

Certificate CertifyLevel(const model::ArmParameters& arm, const Eigen::Matrix<double, 2, 4>& K,
                         const Eigen::Matrix4d& P, const ArmLimits& limits, double tolerance) {
  // A P singular to working precision (an LQR with Q ~ 0 has a rank-deficient Riccati P) has
  // level sets that are not bounded, and an inverse of rounding noise: no estimate.
  const Eigen::VectorXd lambda =
      Eigen::SelfAdjointEigenSolver<MatrixXd>(MatrixXd(P), Eigen::EigenvaluesOnly).eigenvalues();
  if (!(lambda.minCoeff() > kMinRelativeEigenvalue * lambda.maxCoeff())) {
    Certificate out;
    out.status = lmi::LmiStatus::kNumericalTrouble;
    out.method = "the given P (an LQR's Riccati solution)";
    out.message = fmt::format(
        "the given P is not positive definite to working precision (eigenvalues {:.3g} to "
        "{:.3g}): its level sets are not bounded",
        lambda.minCoeff(), lambda.maxCoeff());
    return out;
  }
  const MatrixXd Pinv = MatrixXd(P).inverse();  // the inverse CheckEllipsoid uses
  // The level set's bounding box at level c (a hair wider, so that the set is inside it to
  // rounding; the vertices over a wider box are conservative), clipped to the limits' box.
  const auto box_at = [&](double c) {
    Vector4d b;
    for (int k = 0; k < 4; ++k) {
      b(k) = std::min(std::sqrt(c * Pinv(k, k)) * (1.0 + 1e-9), limits.box(k));
    }
    return b;
  };
  const auto certified_at = [&](double c) {
    const Vector4d b = box_at(c);
    if (!(b(1) < 0.999 * std::numbers::pi / 2 && b(0) + b(1) < 0.999 * std::numbers::pi)) {
      return Certificate{};
    }
    PolytopicLoop loop;
    loop.vertices = StateFeedbackVertices(arm, K, b);
    loop.bounds = StateBounds(b, limits.velocity_limit);
    AddTorqueBounds(K, limits, &loop.bounds);
    return CheckEllipsoid(loop, P, c);
  };
  // A bracket [lo certified, hi not], geometric from the largest level the box admits.
  double hi = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k) hi = std::min(hi, limits.box(k) * limits.box(k) / Pinv(k, k));
  int solves = 0;
  Certificate best;
  double lo = 0.0;
  Certificate at_hi = certified_at(hi);
  ++solves;
  if (at_hi.ok()) {
    best = at_hi;
    lo = hi;
  } else {
    double c = hi;
    for (int i = 0; i < 60 && !best.ok(); ++i) {
      c /= 4.0;
      best = certified_at(c);
      ++solves;
      if (best.ok()) {
        lo = c;
      } else {
        hi = c;
      }
    }
    while (best.ok() && hi - lo > tolerance * hi) {
      const double mid = 0.5 * (lo + hi);
      Certificate trial = certified_at(mid);
      ++solves;
      if (trial.ok()) {
        lo = mid;
        best = std::move(trial);
      } else {
        hi = mid;
      }
    }
  }
  best.solves = solves;
  best.method = fmt::format(
      "the given P (an LQR's Riccati solution): the largest level c to {:g} relative with "
      "A_v' P + P A_v < 0 on the 64 vertices over the level set's own bounding box, by "
      "bisection ({} eigenvalue checks, no solver)",
      tolerance, solves);
  if (!best.ok()) best.message = "no level of P is certified down to 1e-36 of the box's";
  return best;
}

Certificate CertifyPdc(const fuzzy::TsModel& model,
                       const std::vector<Eigen::Matrix<double, 2, 4>>& F, const ArmLimits& limits,
                       const lmi::LmiOptions& options) {
  Certificate out;
  if (model.kind() != fuzzy::TsModelKind::kExact) {
    out.status = lmi::LmiStatus::kInfeasible;
    out.message = fmt::format(
        "the {} TS model does not embed the arm exactly (its B(x) is approximated): only an "
        "\"exact\" model's PDC is certified",
        fuzzy::ToString(model.kind()));
    return out;
  }
  const auto& v = model.vertices();
  PolytopicLoop loop;
  const auto G = [&](size_t i, size_t j) -> MatrixXd { return v[i].A - v[i].B * F[j]; };
  for (size_t i = 0; i < v.size(); ++i) {
    loop.vertices.push_back(G(i, i));
    for (size_t j = i + 1; j < v.size(); ++j) loop.pair_sums.push_back(G(i, j) + G(j, i));
  }
  const Vector4d box = limits.box.cwiseMin(model.box());
  loop.bounds = StateBounds(box, limits.velocity_limit);
  if (auto why = AddPdcTorqueBounds(model.parameters(), F, box, limits, &loop.bounds)) {
    out.status = lmi::LmiStatus::kInfeasible;
    out.message = std::move(*why);
    return out;
  }
  out = LargestInvariantEllipsoid(loop, options);
  out.method = "the PDC on its exact TS model (gravity compensated): " + out.method;
  return out;
}

Certificate CertifyRobustStateFeedback(const fuzzy::UncertainArmModel& arm,
                                       const Eigen::Matrix<double, 2, 4>& K,
                                       const ArmLimits& limits, const lmi::LmiOptions& options) {
  if (arm.gravity() != fuzzy::GravityCompensation::kNone || arm.box() != limits.box) {
    throw std::invalid_argument(
        "robust state feedback: the polytope must be over the limits' box, gravity uncompensated");
  }
  PolytopicLoop loop;
  for (int s = 0; s < fuzzy::UncertainArmModel::kSharedCorners; ++s) {
    for (int u = 0; u < arm.unshared_corners(); ++u) {
      const fuzzy::Vertex& v = arm.vertex(s, u);
      loop.vertices.push_back(v.A - v.B * K);
    }
  }
  loop.bounds = StateBounds(limits.box, limits.velocity_limit);
  AddTorqueBounds(K, limits, &loop.bounds);
  if (auto why = UnstableVertex(loop)) {
    Certificate out;
    out.status = lmi::LmiStatus::kInfeasible;
    out.message = std::move(*why);
    return out;
  }
  Certificate c = LargestInvariantEllipsoid(loop, options);
  c.method = fmt::format(
      "u = -K x on every arm of the parameter box: one P for the {} vertices of the uncertain "
      "arm's embedding with gravity: {}",
      loop.vertices.size(), c.method);
  return c;
}

Certificate CertifyRobustPdc(const fuzzy::TsModel& model,
                             const std::vector<Eigen::Matrix<double, 2, 4>>& F,
                             const fuzzy::UncertainArmModel& arm, const ArmLimits& limits,
                             const lmi::LmiOptions& options) {
  if (arm.gravity() != fuzzy::GravityCompensation::kNominal) {
    throw std::invalid_argument("robust PDC: the polytope must compensate the nominal gravity");
  }
  constexpr int kShared = fuzzy::UncertainArmModel::kSharedCorners;
  // The exact model's rules 4 a + s share the (p, r) memberships with the polytope when both
  // are over the same box; any other rule set is a blend unrelated to the arm's corners.
  const bool shared = model.kind() == fuzzy::TsModelKind::kExact && model.box() == arm.box();
  PolytopicLoop loop;
  for (int u = 0; u < arm.unshared_corners(); ++u) {
    if (shared) {
      for (int a = 0; a < model.rules() / kShared; ++a) {
        const auto M = [&](int s, int s2) -> MatrixXd {
          const fuzzy::Vertex& v = arm.vertex(s, u);
          const int rule = a * kShared + s2;
          return v.A - v.B * F[static_cast<size_t>(rule)];
        };
        for (int s = 0; s < kShared; ++s) {
          loop.vertices.push_back(M(s, s));
          for (int s2 = s + 1; s2 < kShared; ++s2) loop.pair_sums.push_back(M(s, s2) + M(s2, s));
        }
      }
    } else {
      for (int s = 0; s < kShared; ++s) {
        const fuzzy::Vertex& v = arm.vertex(s, u);
        for (const auto& Fj : F) loop.vertices.push_back(v.A - v.B * Fj);
      }
    }
  }
  const Vector4d box = limits.box.cwiseMin(arm.box());
  loop.bounds = StateBounds(box, limits.velocity_limit);
  Certificate out;
  auto why = AddPdcTorqueBounds(arm.ranges().nominal, F, box, limits, &loop.bounds);
  if (!why) why = UnstableVertex(loop);
  if (why) {
    out.status = lmi::LmiStatus::kInfeasible;
    out.message = std::move(*why);
    return out;
  }
  out = LargestInvariantEllipsoid(loop, options);
  out.method = fmt::format(
      "the PDC on every arm of the parameter box: one P for {} vertices and {} pair sums of the "
      "uncertain arm's embedding ({}): {}",
      loop.vertices.size(), loop.pair_sums.size(),
      shared ? "the rules' (p, r) memberships shared, the rest in every combination"
             : "every rule with every vertex",
      out.method);
  return out;
}

// ---- the certificate's region ---------------------------------------------------------------

double EnergyFunction::operator()(const model::Vector4d& dx) const {
  const Eigen::Vector2d e = dx.head<2>();
  model::Vector4d x;
  x << target + e, dx.tail<2>();
  return model::KineticEnergy(arm, x) + 0.5 * e.dot(kp.asDiagonal() * e);
}

double Certificate::Value(const Eigen::VectorXd& dx) const {
  ARMCTL_DEMAND(ok(), "Certificate::Value of a certificate without a region");
  if (region) return dx.dot(region->P * dx);
  return energy->V(model::Vector4d(dx));
}

double Certificate::Level() const {
  ARMCTL_DEMAND(ok(), "Certificate::Level of a certificate without a region");
  return region ? region->level : energy->level;
}

double Certificate::Volume() const {
  ARMCTL_DEMAND(ok(), "Certificate::Volume of a certificate without a region");
  return region ? region->volume : energy->volume;
}

namespace {

// The distance from the centre to the edge of a box of half-widths (b1, b2) along (c, s).
double BoxRadius(double b1, double b2, double c, double s) {
  double r = std::numeric_limits<double>::infinity();
  if (std::abs(c) > 0.0) r = std::min(r, b1 / std::abs(c));
  if (std::abs(s) > 0.0) r = std::min(r, b2 / std::abs(s));
  return r;
}

}  // namespace

std::vector<Eigen::Vector2d> Certificate::SliceAtRest(int points) const {
  ARMCTL_DEMAND(ok() && points > 0, "Certificate::SliceAtRest of a certificate without a region");
  std::vector<Eigen::Vector2d> out;
  for (int k = 0; k <= points; ++k) {
    const double t = 2.0 * std::numbers::pi * (k % points) / points;
    const Eigen::Vector2d u(std::cos(t), std::sin(t));
    if (region) {
      // q = sqrt(level) L^-T u with P_qq = L L' lies on q' P_qq q = level: the ellipsoid's
      // section by dq = 0.
      const Eigen::LLT<Eigen::Matrix2d> llt(Eigen::Matrix2d(region->P.topLeftCorner(2, 2)));
      const Eigen::Matrix2d Linv_t = llt.matrixU().solve(Eigen::Matrix2d::Identity());
      out.push_back(std::sqrt(region->level) * Linv_t * u);
    } else {
      // At rest V = 1/2 e' Kp e: that ellipse, clipped to the box the set is measured in.
      const double quad = 0.5 * u.dot(energy->V.kp.asDiagonal() * u);
      const double r = std::min(std::sqrt(energy->level / quad),
                                BoxRadius(energy->box(0), energy->box(1), u(0), u(1)));
      out.push_back(r * u);
    }
  }
  return out;
}

// ---- the PD-plus-gravity loop -----------------------------------------------------------------

namespace {

// min over every q of lambda_min(M(q)). M depends on q2 through cos q2 alone and affinely, so
// lambda_min, concave on an affine family, is least at cos q2 = 1 or -1.
double LeastInertia(const model::ArmParameters& arm) {
  double least = std::numeric_limits<double>::infinity();
  for (const double q2 : {0.0, std::numbers::pi}) {
    const Eigen::Matrix2d M = model::MassMatrix(arm, Eigen::Vector2d(0.0, q2));
    least = std::min(least, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(M),
                                                                           Eigen::EigenvaluesOnly)
                                .eigenvalues()
                                .minCoeff());
  }
  return least;
}

// The range of cos q over q in [lo, hi].
std::pair<double, double> CosineRange(double lo, double hi) {
  double c_lo = std::min(std::cos(lo), std::cos(hi)), c_hi = std::max(std::cos(lo), std::cos(hi));
  const double two_pi = 2.0 * std::numbers::pi;
  if (std::floor(hi / two_pi) * two_pi >= lo) c_hi = 1.0;  // a multiple of 2 pi inside
  if (std::floor((hi - std::numbers::pi) / two_pi) * two_pi + std::numbers::pi >= lo) c_lo = -1.0;
  return {c_lo, c_hi};
}

// An upper bound of V over the box about x*: the kinetic term at the velocity box's corners and
// the ends of cos q2's range (dq' M dq is convex in dq and affine in cos q2), plus the spring's
// largest value at the position box's corners.
double MaxOverBox(const EnergyFunction& V, const model::Vector4d& box) {
  const auto [c_lo, c_hi] = CosineRange(V.target(1) - box(1), V.target(1) + box(1));
  double kinetic = 0.0;
  for (const double c : {c_lo, c_hi}) {
    const Eigen::Matrix2d M = model::MassMatrix(V.arm, Eigen::Vector2d(0.0, std::acos(c)));
    for (const double s1 : {-1.0, 1.0}) {
      for (const double s2 : {-1.0, 1.0}) {
        const Eigen::Vector2d dq(s1 * box(2), s2 * box(3));
        kinetic = std::max(kinetic, 0.5 * dq.dot(M * dq));
      }
    }
  }
  const Eigen::Vector2d e = box.head<2>();
  return kinetic + 0.5 * e.dot(V.kp.asDiagonal() * e);
}

// The largest level whose sublevel set keeps every limit unreached, with the reason of the
// tightest one; +inf without limits, <= 0 when a limit cannot be kept at all.
std::pair<double, std::string> LevelWithinLimits(const model::ArmParameters& arm,
                                                 const Eigen::Vector2d& kp,
                                                 const Eigen::Vector2d& kd,
                                                 const ArmLimits& limits) {
  const double lambda = LeastInertia(arm);
  double level = std::numeric_limits<double>::infinity();
  std::string why = "no torque or velocity limit";
  if (limits.velocity_limit) {
    // |dq_i| <= |dq| and |dq|^2 <= 2 V / lambda_min: the smaller joint limit bounds both.
    const double v = limits.velocity_limit->minCoeff();
    level = 0.5 * lambda * v * v;
    why = fmt::format("|dq| <= {:g} rad/s", v);
  }
  if (limits.torque_limit) {
    const Eigen::Vector2d gc = model::GravityCoefficients(arm).cwiseAbs();
    const Eigen::Vector2d gravity_max(gc(0) + gc(1), gc(1));
    for (int j = 0; j < 2; ++j) {
      // |u_j| <= max |G_j| + sqrt(2 c) (sqrt(Kp_j) + Kd_j / sqrt(lambda_min)).
      const double room = (*limits.torque_limit)(j)-gravity_max(j);
      if (room <= 0.0) {
        return {0.0, fmt::format("the torque limit of joint {} ({:g} N m) does not exceed the "
                                 "largest gravity torque ({:.4g} N m)",
                                 j + 1, (*limits.torque_limit)(j), gravity_max(j))};
      }
      const double slope = std::sqrt(kp(j)) + kd(j) / std::sqrt(lambda);
      const double c = 0.5 * (room / slope) * (room / slope);
      if (c < level) {
        level = c;
        why = fmt::format("|u{}| <= {:g} N m", j + 1, (*limits.torque_limit)(j));
      }
    }
  }
  return {level, why};
}

}  // namespace

double EnergyRegionVolume(const EnergyFunction& V, double level, const model::Vector4d& box,
                          int cells) {
  long inside = 0;
  model::Vector4d dx;
  const auto mid = [&](int k, int i) { return box(k) * (-1.0 + (2.0 * i + 1.0) / cells); };
  for (int a = 0; a < cells; ++a) {
    dx(0) = mid(0, a);
    for (int b = 0; b < cells; ++b) {
      dx(1) = mid(1, b);
      for (int c = 0; c < cells; ++c) {
        dx(2) = mid(2, c);
        for (int d = 0; d < cells; ++d) {
          dx(3) = mid(3, d);
          inside += V(dx) <= level;
        }
      }
    }
  }
  return 16.0 * box.prod() * static_cast<double>(inside) / std::pow(cells, 4);
}

Certificate CertifyPdGravity(const model::ArmParameters& arm, const Eigen::Vector2d& kp,
                             const Eigen::Vector2d& kd, const Eigen::Vector2d& target,
                             const ArmLimits& limits) {
  Certificate out;
  out.method =
      "the Takegaki-Arimoto energy V = 1/2 dq' M(q) dq + 1/2 e' Kp e, dV/dt = -dq' (Kd + D) dq "
      "<= 0 on the exact model, LaSalle";
  if (!(kp.array() > 0.0).all() || !(kd.array() > 0.0).all()) {
    out.status = lmi::LmiStatus::kInfeasible;
    out.message = "the gains are not positive: no energy certificate";
    return out;
  }
  const auto [level, why] = LevelWithinLimits(arm, kp, kd, limits);
  if (!(level > 0.0)) {
    out.status = lmi::LmiStatus::kInfeasible;
    out.message = why;
    return out;
  }
  EnergyRegion region{{arm, kp, target}, level, limits.box, false, 0.0};
  region.whole_box = MaxOverBox(region.V, limits.box) <= level;
  region.volume =
      region.whole_box ? 16.0 * limits.box.prod() : EnergyRegionVolume(region.V, level, limits.box);
  out.method += std::isinf(level)
                    ? ": every state (no limit can be reached)"
                    : fmt::format(": the sublevel set V <= {:.4g} J, where {} holds", level, why);
  if (region.whole_box) out.method += "; it holds the whole box";
  out.status = lmi::LmiStatus::kFeasible;
  out.min_eigenvalue = std::min(kp.minCoeff(), kd.minCoeff() + std::min(arm.d1, arm.d2));
  out.energy = std::move(region);
  return out;
}

}  // namespace armctl::roa
