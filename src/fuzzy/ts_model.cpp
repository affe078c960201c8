#include "armctl/fuzzy/ts_model.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>

namespace armctl::fuzzy {

namespace {

// The nonlinear quantities of A(x), B(x) (see the header), from the model's inertia constants:
// M = [[a + 2bc, d + bc], [d + bc, d]], adj M = [[d, -(d + bc)], [-(d + bc), a + 2bc]],
// det M = d (a - d) - b^2 c^2.
using Inertia = model::InertiaConstants;

Eigen::Matrix2d Adjugate(const Inertia& k, double c) {
  Eigen::Matrix2d adj;
  adj << k.d, -(k.d + k.b * c), -(k.d + k.b * c), k.a + 2.0 * k.b * c;
  return adj;
}

double Determinant(const Inertia& k, double c) { return k.d * (k.a - k.d) - k.b * k.b * c * c; }

// -M^-1 (Cr + Dc) from (w, c, p, r): multilinear in the four.
Eigen::Matrix2d LowerRightA(const Inertia& k, const model::ArmParameters& prm, double w, double c,
                            double p, double r) {
  Eigen::Matrix2d damping;
  damping << -2.0 * k.b * r + prm.d1, -k.b * r, k.b * p, prm.d2;
  return -w * Adjugate(k, c) * damping;
}

// The quantities at a state.
struct StateTerms {
  double w, c, p, r;
};

StateTerms TermsAt(const Inertia& k, const Vector4d& x) {
  const double s = std::sin(x(1));
  const double c = std::cos(x(1));
  return {1.0 / Determinant(k, c), c, x(2) * s, x(3) * s};
}

// Bounds of f(q2, q1dot, q2dot) over |q2| <= b2 where f is affine in the velocities for fixed
// q2 (true of every entry of A(x) and M^-1): the velocity extremes are at the 4 corners, and
// over q2 the extremes are found by dense sampling refined by golden-section search around the
// best sample, then padded outward by 1e-9 relative. (The tests check them on a 10x finer grid
// and at random states.)
std::pair<double, double> BoundsOverBox(const std::function<double(double, double, double)>& f,
                                        const Vector4d& box) {
  constexpr int kSamples = 2001;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  const double b2 = box(1);
  for (double v1 : {-box(2), box(2)}) {
    for (double v2 : {-box(3), box(3)}) {
      const auto g = [&](double q2) { return f(q2, v1, v2); };
      // Dense sampling.
      int arg_lo = 0, arg_hi = 0;
      std::vector<double> values(kSamples);
      for (int i = 0; i < kSamples; ++i) {
        const double q2 = -b2 + 2.0 * b2 * i / (kSamples - 1);
        values[static_cast<size_t>(i)] = g(q2);
        if (values[static_cast<size_t>(i)] < values[static_cast<size_t>(arg_lo)]) arg_lo = i;
        if (values[static_cast<size_t>(i)] > values[static_cast<size_t>(arg_hi)]) arg_hi = i;
      }
      // Golden-section refinement in the bracket of the best sample.
      const auto refine = [&](int best, double sign) {
        const double h = 2.0 * b2 / (kSamples - 1);
        double a = std::max(-b2, -b2 + (best - 1) * h), b = std::min(b2, -b2 + (best + 1) * h);
        const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
        double x1 = b - phi * (b - a), x2 = a + phi * (b - a);
        double f1 = sign * g(x1), f2 = sign * g(x2);
        for (int it = 0; it < 60; ++it) {
          if (f1 > f2) {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + phi * (b - a);
            f2 = sign * g(x2);
          } else {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - phi * (b - a);
            f1 = sign * g(x1);
          }
        }
        return sign * std::min({f1, f2, sign * values[static_cast<size_t>(best)]});
      };
      lo = std::min(lo, refine(arg_lo, 1.0));
      hi = std::max(hi, refine(arg_hi, -1.0));
    }
  }
  const double pad = 1e-9 * std::max({1.0, std::abs(lo), std::abs(hi)});
  return {lo - pad, hi + pad};
}

}  // namespace

void RequireSectorBox(const Vector4d& box) {
  for (int i = 0; i < 4; ++i) {
    if (!(box(i) > 0.0) || !std::isfinite(box(i))) {
      throw std::invalid_argument(fmt::format("box: entry {} must be > 0 (got {})", i + 1, box(i)));
    }
  }
  if (box(1) >= std::numbers::pi / 2) {
    throw std::invalid_argument(
        fmt::format("box: |q2| bound must be < pi/2 so cos q2 is monotone (got {})", box(1)));
  }
}

TsModel::TsModel(const model::ArmParameters& p, TsModelKind kind, const Vector4d& box)
    : p_(p), kind_(kind), box_(box) {
  RequireSectorBox(box);
  const Inertia k = model::Inertia(p);
  const double c_lo = std::cos(box(1)), c_hi = 1.0;
  const double s_hi = std::sin(box(1));
  // Entries of -M^-1 (Cr + Dc) and of M^-1 as functions of (q2, q1dot, q2dot).
  const auto a_entry = [&](int row, int col) {
    return [&, row, col](double q2, double v1, double v2) {
      const double s = std::sin(q2), c = std::cos(q2);
      return LowerRightA(k, p_, 1.0 / Determinant(k, c), c, v1 * s, v2 * s)(row, col);
    };
  };
  const auto minv_entry = [&](int row, int col) {
    return [&, row, col](double q2, double, double) {
      const double c = std::cos(q2);
      return (Adjugate(k, c) / Determinant(k, c))(row, col);
    };
  };
  const auto add_bound = [&](std::string name,
                             const std::function<double(double, double, double)>& f) {
    const auto [lo, hi] = BoundsOverBox(f, box_);
    bounds_.push_back({std::move(name), lo, hi});
  };

  switch (kind) {
    case TsModelKind::kThesis:
    case TsModelKind::kNaive:
      add_bound("a33", a_entry(0, 0));
      add_bound("a34", a_entry(0, 1));
      add_bound("a43", a_entry(1, 0));
      add_bound("a44", a_entry(1, 1));
      if (kind == TsModelKind::kThesis) {
        bounds_.push_back({"cos q2", c_lo, c_hi});
      } else {
        add_bound("Minv11", minv_entry(0, 0));
        add_bound("Minv12", minv_entry(0, 1));
        add_bound("Minv22", minv_entry(1, 1));
      }
      break;
    case TsModelKind::kExact:
      // Analytic: det M decreases with c^2, so w = 1/det grows with c on [cos b2, 1].
      bounds_.push_back({"1/det M", 1.0 / Determinant(k, c_lo), 1.0 / Determinant(k, c_hi)});
      bounds_.push_back({"cos q2", c_lo, c_hi});
      bounds_.push_back({"q1dot sin q2", -box(2) * s_hi, box(2) * s_hi});
      bounds_.push_back({"q2dot sin q2", -box(3) * s_hi, box(3) * s_hi});
      break;
  }

  // The vertex systems: each rule takes each premise at one of its bounds.
  const int np = premises();
  for (int rule = 0; rule < (1 << np); ++rule) {
    std::array<double, 8> z{};
    for (int j = 0; j < np; ++j) {
      const bool at_max = (rule >> (np - 1 - j)) & 1;
      z[static_cast<size_t>(j)] =
          at_max ? bounds_[static_cast<size_t>(j)].hi : bounds_[static_cast<size_t>(j)].lo;
    }
    Vertex v;
    v.A.setZero();
    v.A.block<2, 2>(0, 2).setIdentity();
    v.B.setZero();
    Eigen::Matrix2d A22 = Eigen::Matrix2d::Zero(), B22 = Eigen::Matrix2d::Zero();
    switch (kind) {
      case TsModelKind::kThesis:
        A22 << z[0], z[1], z[2], z[3];
        B22 = Adjugate(k, z[4]) / Determinant(k, z[4]);
        break;
      case TsModelKind::kExact:
        A22 = LowerRightA(k, p_, z[0], z[1], z[2], z[3]);
        B22 = z[0] * Adjugate(k, z[1]);
        break;
      case TsModelKind::kNaive:
        A22 << z[0], z[1], z[2], z[3];
        B22 << z[4], z[5], z[5], z[6];
        break;
    }
    v.A.block<2, 2>(2, 2) = A22;
    v.B.block<2, 2>(2, 0) = B22;
    vertices_.push_back(v);
  }
}

void TsModel::Premises(const Vector4d& x, double* z) const {
  const Inertia k = model::Inertia(p_);
  const StateTerms t = TermsAt(k, x);
  switch (kind_) {
    case TsModelKind::kExact:
      z[0] = t.w;
      z[1] = t.c;
      z[2] = t.p;
      z[3] = t.r;
      return;
    case TsModelKind::kThesis:
    case TsModelKind::kNaive: {
      const Eigen::Matrix2d A22 = LowerRightA(k, p_, t.w, t.c, t.p, t.r);
      z[0] = A22(0, 0);
      z[1] = A22(0, 1);
      z[2] = A22(1, 0);
      z[3] = A22(1, 1);
      if (kind_ == TsModelKind::kThesis) {
        z[4] = t.c;
      } else {
        const Eigen::Matrix2d Minv = t.w * Adjugate(k, t.c);
        z[4] = Minv(0, 0);
        z[5] = Minv(0, 1);
        z[6] = Minv(1, 1);
      }
      return;
    }
  }
}

void TsModel::Weights(const Vector4d& x, double* h) const {
  const int np = premises();
  std::array<double, 8> z{}, up{};
  Premises(x, z.data());
  for (int j = 0; j < np; ++j) {
    const PremiseBound& b = bounds_[static_cast<size_t>(j)];
    const double span = b.hi - b.lo;
    up[static_cast<size_t>(j)] =
        span > 0.0 ? std::clamp((z[static_cast<size_t>(j)] - b.lo) / span, 0.0, 1.0) : 0.5;
  }
  // Products of the memberships, built premise by premise (the last varies fastest).
  int count = 1;
  h[0] = 1.0;
  for (int j = 0; j < np; ++j) {
    const double m2 = up[static_cast<size_t>(j)], m1 = 1.0 - m2;
    for (std::ptrdiff_t i = count - 1; i >= 0; --i) {
      h[2 * i + 1] = h[i] * m2;
      h[2 * i] = h[i] * m1;
    }
    count *= 2;
  }
}

Eigen::Matrix4d TsModel::BlendedA(const Vector4d& x) const {
  std::array<double, 128> h{};
  Weights(x, h.data());
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  for (int i = 0; i < rules(); ++i)
    A += h[static_cast<size_t>(i)] * vertices_[static_cast<size_t>(i)].A;
  return A;
}

Eigen::Matrix<double, 4, 2> TsModel::BlendedB(const Vector4d& x) const {
  std::array<double, 128> h{};
  Weights(x, h.data());
  Eigen::Matrix<double, 4, 2> B = Eigen::Matrix<double, 4, 2>::Zero();
  for (int i = 0; i < rules(); ++i)
    B += h[static_cast<size_t>(i)] * vertices_[static_cast<size_t>(i)].B;
  return B;
}

Eigen::Matrix4d TsModel::TrueA(const Vector4d& x) const {
  const Inertia k = model::Inertia(p_);
  const StateTerms t = TermsAt(k, x);
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  A.block<2, 2>(0, 2).setIdentity();
  A.block<2, 2>(2, 2) = LowerRightA(k, p_, t.w, t.c, t.p, t.r);
  return A;
}

Eigen::Matrix<double, 4, 2> TsModel::TrueB(const Vector4d& x) const {
  Eigen::Matrix<double, 4, 2> B = Eigen::Matrix<double, 4, 2>::Zero();
  B.block<2, 2>(2, 0) = model::MassMatrixInverse(p_, x.head<2>());
  return B;
}

}  // namespace armctl::fuzzy
