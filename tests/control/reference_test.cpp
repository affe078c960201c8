// The spline through a sampled reference (control/reference.hpp, issue 38's `csv` reference),
// checked by the properties that define each fit: the not-a-knot cubic interpolates, is C2, its
// third derivative is continuous at the second and the last-but-one knots, and it reproduces a
// cubic exactly; the Hermite fits reproduce the polynomials of their degree and meet the given
// derivatives; the velocity and acceleration are the position's derivatives.

#include "armctl/control/reference.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace armctl::control {
namespace {

// Segment k's polynomial's derivative of `order` (0..3) at tau, from its coefficients.
Eigen::VectorXd SegmentDerivative(const SplineReference& r, Eigen::Index k, double tau, int order) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(r.joints());
  for (int p = order; p <= 5; ++p) {
    double factor = 1.0;
    for (int i = 0; i < order; ++i) factor *= p - i;
    v += factor * std::pow(tau, p - order) * r.coefficients.row(6 * k + p).transpose();
  }
  return v;
}

// Uneven, strictly increasing times from 0.3 s.
Eigen::VectorXd UnevenTimes(Eigen::Index m, std::mt19937& rng) {
  std::uniform_real_distribution<double> step(0.02, 0.3);
  Eigen::VectorXd t(m);
  t(0) = 0.3;
  for (Eigen::Index k = 1; k < m; ++k) t(k) = t(k - 1) + step(rng);
  return t;
}

// q(t) = sum_p c_p t^p per joint (columns), its derivatives.
struct Polynomial {
  Eigen::MatrixXd c;  // (degree + 1) x n
  Eigen::MatrixXd At(const Eigen::VectorXd& t, int order) const {
    Eigen::MatrixXd v = Eigen::MatrixXd::Zero(t.size(), c.cols());
    for (Eigen::Index k = 0; k < t.size(); ++k) {
      for (Eigen::Index p = order; p < c.rows(); ++p) {
        double factor = 1.0;
        for (int i = 0; i < order; ++i) factor *= static_cast<double>(p - i);
        v.row(k) += factor * std::pow(t(k), static_cast<double>(p - order)) * c.row(p);
      }
    }
    return v;
  }
};

// The fitted reference at t against the polynomial's values, to tol.
void ExpectReproduces(const SplineReference& r, const Polynomial& poly, double tol) {
  const Eigen::Index m = r.knots.size();
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(97, r.knots(0), r.knots(m - 1) - 1e-9);
  const Eigen::MatrixXd q = poly.At(t, 0), qd = poly.At(t, 1), qdd = poly.At(t, 2);
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    const DesiredMotion d = DesiredAt(JointReference(r), t(k));
    EXPECT_LT((d.q - q.row(k).transpose()).norm(), tol) << "t = " << t(k);
    EXPECT_LT((d.qd - qd.row(k).transpose()).norm(), 10 * tol) << "t = " << t(k);
    EXPECT_LT((d.qdd - qdd.row(k).transpose()).norm(), 100 * tol) << "t = " << t(k);
  }
}

TEST(SplineReferenceTest, NotAKnotInterpolatesIsC2AndHasOneCubicOverTheFirstAndLastTwoSegments) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-1.0, 1.0);
  const Eigen::Index m = 9;
  const Eigen::VectorXd t = UnevenTimes(m, rng);
  Eigen::MatrixXd q(m, 2);
  for (Eigen::Index k = 0; k < m; ++k) q.row(k) << angle(rng), angle(rng);
  const SplineReference r = FitSplineReference("samples", t, q);
  ASSERT_EQ(r.coefficients.rows(), 6 * (m - 1));
  for (Eigen::Index k = 0; k + 1 < m; ++k) {
    const double h = t(k + 1) - t(k);
    EXPECT_LT((SegmentDerivative(r, k, 0.0, 0) - q.row(k).transpose()).norm(), 1e-14);
    EXPECT_LT((SegmentDerivative(r, k, h, 0) - q.row(k + 1).transpose()).norm(), 1e-12);
    // Degree 3: no quartic or quintic terms.
    EXPECT_EQ(r.coefficients.middleRows(6 * k + 4, 2).norm(), 0.0);
    if (k + 2 >= m) continue;
    for (int order = 1; order <= 2; ++order) {  // continuous slope and curvature at t_k+1
      EXPECT_NEAR(
          (SegmentDerivative(r, k, h, order) - SegmentDerivative(r, k + 1, 0.0, order)).norm(), 0.0,
          1e-9)
          << "order " << order << " at knot " << k + 1;
    }
  }
  // Not a knot: the third derivative does not jump at t_1 and t_m-2.
  for (const Eigen::Index knot : {Eigen::Index{1}, m - 2}) {
    const double h = t(knot) - t(knot - 1);
    EXPECT_NEAR((SegmentDerivative(r, knot - 1, h, 3) - SegmentDerivative(r, knot, 0.0, 3)).norm(),
                0.0, 1e-7)
        << "knot " << knot;
  }
  // At an inner knot the third derivative does jump (the check above can fail).
  const double h3 = t(4) - t(3);
  EXPECT_GT((SegmentDerivative(r, 3, h3, 3) - SegmentDerivative(r, 4, 0.0, 3)).norm(), 1e-3);
}

TEST(SplineReferenceTest, ReproducesThePolynomialOfItsDegree) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coefficient(-2.0, 2.0);
  const auto random_poly = [&](int degree) {
    Polynomial p{Eigen::MatrixXd(degree + 1, 2)};
    for (Eigen::Index i = 0; i < p.c.size(); ++i) p.c(i) = coefficient(rng);
    return p;
  };
  const Eigen::VectorXd t = UnevenTimes(12, rng);
  // Positions alone: the not-a-knot spline of a cubic is the cubic; of 3 samples of a parabola
  // and 2 of a line, the parabola and the line.
  const Polynomial cubic = random_poly(3);
  ExpectReproduces(FitSplineReference("cubic", t, cubic.At(t, 0)), cubic, 1e-11);
  const Polynomial parabola = random_poly(2);
  const Eigen::VectorXd t3 = t.head(3);
  ExpectReproduces(FitSplineReference("parabola", t3, parabola.At(t3, 0)), parabola, 1e-12);
  const Polynomial line = random_poly(1);
  const Eigen::VectorXd t2 = t.head(2);
  ExpectReproduces(FitSplineReference("line", t2, line.At(t2, 0)), line, 1e-12);
  // With velocities: the cubic Hermite; with accelerations too: the quintic Hermite.
  ExpectReproduces(FitSplineReference("hermite", t, cubic.At(t, 0), cubic.At(t, 1)), cubic, 1e-11);
  const Polynomial quintic = random_poly(5);
  ExpectReproduces(
      FitSplineReference("quintic", t, quintic.At(t, 0), quintic.At(t, 1), quintic.At(t, 2)),
      quintic, 1e-9);
  // A quintic through positions alone is not reproduced: the check above can fail.
  const SplineReference cubic_of_quintic = FitSplineReference("q", t, quintic.At(t, 0));
  const double mid = 0.5 * (t(5) + t(6));
  EXPECT_GT((DesiredAt(JointReference(cubic_of_quintic), mid).q -
             quintic.At(Eigen::VectorXd::Constant(1, mid), 0).row(0).transpose())
                .norm(),
            1e-6);
}

TEST(SplineReferenceTest, HermiteFitsMeetTheGivenDerivativesAtTheSamples) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  const Eigen::Index m = 7;
  const Eigen::VectorXd t = UnevenTimes(m, rng);
  Eigen::MatrixXd q(m, 3), qd(m, 3), qdd(m, 3);
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    q(i) = value(rng);
    qd(i) = value(rng);
    qdd(i) = value(rng);
  }
  const SplineReference c1 = FitSplineReference("c1", t, q, qd);
  const SplineReference c2 = FitSplineReference("c2", t, q, qd, qdd);
  for (Eigen::Index k = 0; k + 1 < m; ++k) {
    const double h = t(k + 1) - t(k);
    for (const SplineReference* r : {&c1, &c2}) {
      EXPECT_LT((SegmentDerivative(*r, k, 0.0, 1) - qd.row(k).transpose()).norm(), 1e-12);
      EXPECT_LT((SegmentDerivative(*r, k, h, 0) - q.row(k + 1).transpose()).norm(), 1e-12);
      EXPECT_LT((SegmentDerivative(*r, k, h, 1) - qd.row(k + 1).transpose()).norm(), 1e-11);
    }
    EXPECT_LT((SegmentDerivative(c2, k, 0.0, 2) - qdd.row(k).transpose()).norm(), 1e-12);
    EXPECT_LT((SegmentDerivative(c2, k, h, 2) - qdd.row(k + 1).transpose()).norm(), 1e-9);
  }
}

TEST(SplineReferenceTest, VelocityAndAccelerationAreThePositionsDerivatives) {
  std::mt19937 rng(8);
  const Eigen::Index m = 20;
  const Eigen::VectorXd t = UnevenTimes(m, rng);
  Eigen::MatrixXd q(m, 2);
  q.col(0) = t.array().sin();
  q.col(1) = (2.0 * t.array()).cos();
  const JointReference r = FitSplineReference("wave", t, q);
  const double step = 1e-5;
  for (double s = t(0) + 0.01; s < t(m - 1) - 0.01; s += 0.037) {
    const DesiredMotion d = DesiredAt(r, s);
    const DesiredMotion after = DesiredAt(r, s + step), before = DesiredAt(r, s - step);
    EXPECT_LT((d.qd - (after.q - before.q) / (2 * step)).norm(), 1e-7) << s;
    // qdd is continuous and piecewise linear: a central difference of qd meets it but at a knot.
    EXPECT_LT((d.qdd - (after.qd - before.qd) / (2 * step)).norm(), 1e-4) << s;
  }
}

TEST(SplineReferenceTest, HeldAtRestBeforeTheFirstSampleAndAfterTheLast) {
  const Eigen::Vector3d t(0.5, 1.0, 2.0);
  Eigen::MatrixXd q(3, 1);
  q << 0.1, 0.4, -0.2;
  const JointReference r = FitSplineReference("s", t, q);
  for (const auto& [at, angle] : {std::pair{0.0, 0.1}, std::pair{3.0, -0.2}}) {
    const DesiredMotion d = DesiredAt(r, at);
    EXPECT_NEAR(d.q(0), angle, 1e-14) << at;
    EXPECT_EQ(d.qd(0), 0.0) << at;
    EXPECT_EQ(d.qdd(0), 0.0) << at;
  }
  // At the samples themselves the spline moves (its parabola's slope).
  EXPECT_NEAR(DesiredAt(r, 0.5).q(0), 0.1, 1e-14);
  EXPECT_GT(std::abs(DesiredAt(r, 0.5).qd(0)), 0.1);
  EXPECT_NEAR(DesiredAt(r, 2.0).q(0), -0.2, 1e-14);
  EXPECT_STREQ(ToString(r), "csv");
}

TEST(SplineReferenceTest, TheRangeHoldsEverySampleAndTheCubicsPeakAcceleration) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> angle(-1.0, 1.0);
  const Eigen::Index m = 15;
  const Eigen::VectorXd t = UnevenTimes(m, rng);
  Eigen::MatrixXd q(m, 2);
  for (Eigen::Index i = 0; i < q.size(); ++i) q(i) = angle(rng);
  const SplineReference r = FitSplineReference("s", t, q);
  const ReferenceRange range = RangeOf(r);
  // A cubic's acceleration is linear on each segment: its peak is at a knot.
  Eigen::VectorXd peak = Eigen::VectorXd::Zero(2);
  for (Eigen::Index k = 0; k + 1 < m; ++k) {
    peak = peak.cwiseMax(SegmentDerivative(r, k, 0.0, 2).cwiseAbs());
    peak = peak.cwiseMax(SegmentDerivative(r, k, t(k + 1) - t(k), 2).cwiseAbs());
  }
  EXPECT_LT((range.peak_acceleration - peak).norm(), 1e-9 * peak.norm());
  for (Eigen::Index k = 0; k < m; ++k) {
    EXPECT_TRUE((q.row(k).transpose().array() >= range.q_min.array()).all()) << k;
    EXPECT_TRUE((q.row(k).transpose().array() <= range.q_max.array()).all()) << k;
  }
}

}  // namespace
}  // namespace armctl::control
