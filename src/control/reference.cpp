#include "armctl/control/reference.hpp"

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "armctl/demand.hpp"
#include "armctl/overloaded.hpp"

namespace armctl::control {

namespace {

DesiredMotion QuinticAt(const QuinticReference& r, double t) {
  const double T = r.duration;
  const double s = std::clamp(t / T, 0.0, 1.0);
  const bool moving = t > 0.0 && t < T;
  // p(s) = 10 s^3 - 15 s^4 + 6 s^5 and its derivatives in t.
  const double p = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
  const double dp = moving ? s * s * (30.0 + s * (-60.0 + 30.0 * s)) / T : 0.0;
  const double ddp = moving ? s * (60.0 + s * (-180.0 + 120.0 * s)) / (T * T) : 0.0;
  const Eigen::VectorXd step = r.to - r.from;
  return {r.from + p * step, dp * step, ddp * step};
}

DesiredMotion SinusoidAt(const SinusoidReference& r, double t) {
  const Eigen::VectorXd w = 2.0 * std::numbers::pi * r.frequency;
  const Eigen::VectorXd phase = w * t;
  const Eigen::VectorXd sin = phase.array().sin().matrix(), cos = phase.array().cos().matrix();
  return {r.offset + r.amplitude.cwiseProduct(sin), r.amplitude.cwiseProduct(w).cwiseProduct(cos),
          -r.amplitude.cwiseProduct(w.cwiseAbs2()).cwiseProduct(sin)};
}

// The slopes at the samples of the cubic spline with not-a-knot ends (de Boor, "A practical
// guide to splines", 2001, chapter IV): continuity of the second derivative at every inner
// sample and of the third at t_1 and t_m-2, a tridiagonal system solved by sparse LU with
// pivoting (its end rows are not diagonally dominant). 3 samples: the parabola's; 2: the line's.
Eigen::MatrixXd NotAKnotSlopes(const Eigen::VectorXd& t, const Eigen::MatrixXd& q) {
  const Eigen::Index m = t.size();
  const Eigen::VectorXd h = t.tail(m - 1) - t.head(m - 1);
  Eigen::MatrixXd delta(m - 1, q.cols());  // the segments' mean slopes
  for (Eigen::Index k = 0; k + 1 < m; ++k) delta.row(k) = (q.row(k + 1) - q.row(k)) / h(k);
  if (m == 2) return Eigen::MatrixXd(delta.replicate(2, 1));
  if (m == 3) {
    const Eigen::RowVectorXd c = (delta.row(1) - delta.row(0)) / (h(0) + h(1));
    Eigen::MatrixXd s(3, q.cols());
    s.row(0) = delta.row(0) - c * h(0);
    s.row(1) = delta.row(0) + c * h(0);
    s.row(2) = delta.row(0) + c * (h(0) + 2.0 * h(1));
    return s;
  }
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<size_t>(3 * m));
  Eigen::MatrixXd b(m, q.cols());
  const double d0 = h(0) + h(1);
  entries.emplace_back(0, 0, h(1));
  entries.emplace_back(0, 1, d0);
  b.row(0) = ((h(0) + 2.0 * d0) * h(1) * delta.row(0) + h(0) * h(0) * delta.row(1)) / d0;
  for (Eigen::Index k = 1; k + 1 < m; ++k) {
    entries.emplace_back(k, k - 1, h(k));
    entries.emplace_back(k, k, 2.0 * (h(k - 1) + h(k)));
    entries.emplace_back(k, k + 1, h(k - 1));
    b.row(k) = 3.0 * (h(k) * delta.row(k - 1) + h(k - 1) * delta.row(k));
  }
  const double a = h(m - 2), c = h(m - 3), d1 = a + c;
  entries.emplace_back(m - 1, m - 2, d1);
  entries.emplace_back(m - 1, m - 1, c);
  b.row(m - 1) = (a * a * delta.row(m - 3) + (2.0 * d1 + a) * c * delta.row(m - 2)) / d1;
  Eigen::SparseMatrix<double> A(m, m);
  A.setFromTriplets(entries.begin(), entries.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(A);
  // Regular in exact arithmetic for increasing times; spacings apart by hundreds of orders of
  // magnitude make it singular in doubles: NaN slopes, which the caller sees as not finite.
  if (lu.info() != Eigen::Success) {
    return Eigen::MatrixXd::Constant(m, q.cols(), std::numeric_limits<double>::quiet_NaN());
  }
  return lu.solve(b);
}

// Segment k's coefficients (rows 6 k .. 6 k + 5) of the Hermite polynomial through positions,
// velocities and, when given, accelerations at both ends (the cubic without them).
void HermiteSegment(Eigen::Index k, double h, const Eigen::MatrixXd& q, const Eigen::MatrixXd& v,
                    const Eigen::MatrixXd* a, Eigen::MatrixXd* c) {
  const Eigen::RowVectorXd dq = q.row(k + 1) - q.row(k);
  const auto v0 = v.row(k), v1 = v.row(k + 1);
  auto rows = c->middleRows(6 * k, 6);
  rows.setZero();
  rows.row(0) = q.row(k);
  rows.row(1) = v0;
  if (a == nullptr) {
    rows.row(2) = (3.0 * dq / h - 2.0 * v0 - v1) / h;
    rows.row(3) = (v0 + v1 - 2.0 * dq / h) / (h * h);
    return;
  }
  const auto a0 = a->row(k), a1 = a->row(k + 1);
  rows.row(2) = 0.5 * a0;
  rows.row(3) =
      (20.0 * dq - (8.0 * v1 + 12.0 * v0) * h - (3.0 * a0 - a1) * h * h) / (2.0 * h * h * h);
  rows.row(4) = (-30.0 * dq + (14.0 * v1 + 16.0 * v0) * h + (3.0 * a0 - 2.0 * a1) * h * h) /
                (2.0 * h * h * h * h);
  rows.row(5) = (12.0 * dq - 6.0 * (v1 + v0) * h - (a0 - a1) * h * h) / (2.0 * h * h * h * h * h);
}

DesiredMotion SplineAt(const SplineReference& r, double t) {
  const Eigen::Index m = r.knots.size(), n = r.joints();
  const auto at_rest = [&](Eigen::Index segment, double tau) {
    DesiredMotion d = {Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n),
                       Eigen::VectorXd::Zero(n)};
    const auto c = r.coefficients.middleRows(6 * segment, 6);
    double power = 1.0;
    for (int p = 0; p < 6; ++p, power *= tau) d.q += power * c.row(p).transpose();
    return d;
  };
  if (t < r.knots(0)) return at_rest(0, 0.0);
  if (t >= r.knots(m - 1)) return at_rest(m - 2, r.knots(m - 1) - r.knots(m - 2));
  const Eigen::Index k =
      std::upper_bound(r.knots.data(), r.knots.data() + m, t) - r.knots.data() - 1;
  const double tau = t - r.knots(k);
  const auto c = r.coefficients.middleRows(6 * k, 6);
  // Horner's rule for the polynomial and its two derivatives.
  Eigen::VectorXd q = c.row(5).transpose(), qd = Eigen::VectorXd::Zero(n),
                  qdd = Eigen::VectorXd::Zero(n);
  for (int p = 4; p >= 0; --p) {
    qdd = qdd * tau + 2.0 * qd;
    qd = qd * tau + q;
    q = q * tau + c.row(p).transpose();
  }
  return {q, qd, qdd};
}

}  // namespace

SplineReference FitSplineReference(std::string source, const Eigen::VectorXd& t,
                                   const Eigen::MatrixXd& q,
                                   const std::optional<Eigen::MatrixXd>& qd,
                                   const std::optional<Eigen::MatrixXd>& qdd) {
  const Eigen::Index m = t.size();
  ARMCTL_DEMAND(m >= 2 && m <= kMaxReferenceSamples && q.rows() == m, "2 to 1e6 samples");
  ARMCTL_DEMAND(!qdd || qd, "accelerations only with velocities");
  SplineReference r;
  r.source = std::move(source);
  r.knots = t;
  r.coefficients.resize(6 * (m - 1), q.cols());
  const Eigen::MatrixXd v = qd ? *qd : NotAKnotSlopes(t, q);
  for (Eigen::Index k = 0; k + 1 < m; ++k) {
    const double h = t(k + 1) - t(k);
    ARMCTL_DEMAND(h > 0.0, "strictly increasing times");
    HermiteSegment(k, h, q, v, qdd ? &*qdd : nullptr, &r.coefficients);
  }
  return r;
}

ReferenceRange RangeOf(const SplineReference& r) {
  const Eigen::Index n = r.joints(), segments = r.knots.size() - 1;
  ReferenceRange range{Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity()),
                       Eigen::VectorXd::Constant(n, -std::numeric_limits<double>::infinity()),
                       Eigen::VectorXd::Zero(n)};
  for (Eigen::Index k = 0; k < segments; ++k) {
    const double h = r.knots(k + 1) - r.knots(k);
    const auto c = r.coefficients.middleRows(6 * k, 6);
    for (int i = 0; i <= kRangePoints + 1; ++i) {
      const double tau = h * i / (kRangePoints + 1);
      for (Eigen::Index j = 0; j < n; ++j) {
        double q = 0.0, qdd = 0.0;
        for (int p = 5; p >= 0; --p) q = q * tau + c(p, j);
        for (int p = 5; p >= 2; --p) qdd = qdd * tau + p * (p - 1) * c(p, j);
        // NaN wins: a spline that is not finite somewhere has no range.
        range.q_min(j) = std::isnan(q) ? q : std::min(range.q_min(j), q);
        range.q_max(j) = std::isnan(q) ? q : std::max(range.q_max(j), q);
        range.peak_acceleration(j) =
            std::isnan(qdd) ? qdd : std::max(range.peak_acceleration(j), std::abs(qdd));
      }
    }
  }
  return range;
}

DesiredMotion DesiredAt(const JointReference& reference, double t) {
  return std::visit(Overloaded{[t](const QuinticReference& r) { return QuinticAt(r, t); },
                               [t](const SinusoidReference& r) { return SinusoidAt(r, t); },
                               [t](const SplineReference& r) { return SplineAt(r, t); }},
                    reference);
}

const char* ToString(const JointReference& reference) {
  return std::visit(Overloaded{[](const QuinticReference&) { return "quintic"; },
                               [](const SinusoidReference&) { return "sinusoid"; },
                               [](const SplineReference&) { return "csv"; }},
                    reference);
}

AffineTrackingLaw::AffineTrackingLaw(Eigen::MatrixXd K, Eigen::VectorXd u0)
    : K_(std::move(K)), u0_(std::move(u0)), dx_(2 * u0_.size()) {}

void AffineTrackingLaw::Torque(const DesiredMotion& d, const Eigen::VectorXd& x,
                               const Eigen::VectorXd& /*w*/, Eigen::VectorXd& u) {
  const Eigen::Index n = u0_.size();
  dx_.head(n) = x.head(n) - d.q;
  dx_.tail(n) = x.tail(n) - d.qd;
  u = u0_;
  u.noalias() -= K_ * dx_;
}

std::unique_ptr<TrackingLaw> AffineTrackingLaw::Clone() const {
  return std::make_unique<AffineTrackingLaw>(*this);
}

}  // namespace armctl::control
