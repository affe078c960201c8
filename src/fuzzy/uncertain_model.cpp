#include "armctl/fuzzy/uncertain_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/model/arm_dynamics.hpp"

namespace armctl::fuzzy {

namespace {

using model::Vector4d;

// sinc's global minimum, at the first positive root of tan x = x.
constexpr double kSincMinimumAt = 4.493409457909064;
constexpr double kSincMinimum = -0.21723362821122166;

double Sinc(double x) { return x == 0.0 ? 1.0 : std::sin(x) / x; }

// The range of sinc over |x| <= bound (it decreases on [0, kSincMinimumAt]).
Interval SincRange(double bound) {
  return {bound <= kSincMinimumAt ? Sinc(bound) : kSincMinimum, 1.0};
}

Interval Product(const Interval& a, const Interval& b) {
  const std::array<double, 4> v{a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi};
  return {*std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end())};
}

struct Constants {
  double a_minus_d, b, d, g1, g2, d1, d2;
};

Constants ConstantsOf(const model::ArmParameters& p) {
  const model::InertiaConstants k = model::Inertia(p);
  const Eigen::Vector2d g = model::GravityCoefficients(p);
  return {k.a - k.d, k.b, k.d, g(0), g(1), p.d1, p.d2};
}

// Unshared premises, in this order.
enum Premise { kW, kAMinusD, kD, kB, kC, kPayload, kCoriolis, kD1, kD2, kS1, kS12, kPremises };

// The vertex at premise values z (unshared) and (p, r), the payload's coefficients l1, l2.
Vertex VertexAt(const std::array<double, kPremises>& z, double p, double r, double l1, double l2) {
  const double mp = z[kPayload];
  const double a_minus_d = z[kAMinusD] + mp * l1 * l1;
  const double d = z[kD] + mp * l2 * l2;
  const double b = z[kCoriolis];  // b with payload, a premise of its own (see the header)
  const double e = z[kB] * z[kC] + mp * l1 * l2 * z[kC];
  Eigen::Matrix2d adj;  // of M
  adj << d, -(d + e), -(d + e), a_minus_d + d + 2.0 * e;
  const Eigen::Matrix2d Minv = z[kW] * adj;
  Eigen::Matrix2d gamma;
  gamma << z[kS1] + z[kS12], z[kS12], z[kS12], z[kS12];
  Eigen::Matrix2d damping;
  damping << -2.0 * b * r + z[kD1], -b * r, b * p, z[kD2];
  Vertex v;
  v.A.setZero();
  v.A.block<2, 2>(0, 2).setIdentity();
  v.A.block<2, 2>(2, 0) = Minv * gamma;
  v.A.block<2, 2>(2, 2) = -Minv * damping;
  v.B.setZero();
  v.B.block<2, 2>(2, 0) = Minv;
  return v;
}

// Membership of the upper bound, clamped.
double Upper(const PremiseBound& b, double z) {
  const double span = b.hi - b.lo;
  return span > 0.0 ? std::clamp((z - b.lo) / span, 0.0, 1.0) : 0.0;
}

}  // namespace

ArmRanges ArmRanges::Between(const model::ArmParameters& nominal,
                             const model::ArmParameters& lowest,
                             const model::ArmParameters& highest, Interval payload) {
  if (!(payload.lo >= 0.0 && payload.lo <= payload.hi && std::isfinite(payload.hi))) {
    throw std::invalid_argument(
        fmt::format("payload: must be 0 <= min <= max (got [{}, {}])", payload.lo, payload.hi));
  }
  if (payload.hi > payload.lo && (lowest.l1 != highest.l1 || lowest.l2 != highest.l2)) {
    throw std::invalid_argument(
        "uncertainty: a payload that varies needs l1 and l2 certain (they are its coefficients)");
  }
  const Constants lo = ConstantsOf(lowest), hi = ConstantsOf(highest);
  const Constants glo = ConstantsOf(model::WithPayload(lowest, payload.lo));
  const Constants ghi = ConstantsOf(model::WithPayload(highest, payload.hi));
  const std::array<std::pair<const char*, std::pair<double, double>>, 7> checks{{
      {"a - d", {lo.a_minus_d, hi.a_minus_d}},
      {"b", {lo.b, hi.b}},
      {"d", {lo.d, hi.d}},
      {"g1", {glo.g1, ghi.g1}},
      {"g2", {glo.g2, ghi.g2}},
      {"d1", {lo.d1, hi.d1}},
      {"d2", {lo.d2, hi.d2}},
  }};
  for (const auto& [name, range] : checks) {
    if (!(range.first <= range.second)) {
      throw std::invalid_argument(
          fmt::format("uncertainty: the lowest arm's {} ({:g}) exceeds the highest's ({:g})", name,
                      range.first, range.second));
    }
  }
  ArmRanges r;
  r.nominal = nominal;
  r.a_minus_d = {lo.a_minus_d, hi.a_minus_d};
  r.b = {lo.b, hi.b};
  r.d = {lo.d, hi.d};
  r.payload = payload;
  r.l1 = lowest.l1;
  r.l2 = lowest.l2;
  r.g1 = {glo.g1, ghi.g1};
  r.g2 = {glo.g2, ghi.g2};
  r.d1 = {lo.d1, hi.d1};
  r.d2 = {lo.d2, hi.d2};
  const double d_lo = lo.d + payload.lo * r.l2 * r.l2;
  const double first_link = lowest.I1 + lowest.m1 * lowest.lc1 * lowest.lc1;
  r.det_lower_bound = d_lo * first_link + lowest.l1 * lowest.l1 * lowest.m2 * lowest.I2;
  return r;
}

ArmRanges ArmRanges::FromBase(const model::ArmParameters& nominal,
                              const model::BaseParameters& lowest,
                              const model::BaseParameters& highest) {
  for (int i = 0; i < model::kBaseParameterCount; ++i) {
    if (!(lowest(i) <= highest(i))) {
      throw std::invalid_argument(fmt::format(
          "uncertainty: {} has min {:g} above max {:g}",
          model::BaseParameterInfos()[static_cast<size_t>(i)].name, lowest(i), highest(i)));
    }
  }
  ArmRanges r;
  r.nominal = nominal;
  r.a_minus_d = {lowest(0) - highest(2), highest(0) - lowest(2)};
  r.b = {lowest(1), highest(1)};
  r.d = {lowest(2), highest(2)};
  r.g1 = {lowest(3), highest(3)};
  r.g2 = {lowest(4), highest(4)};
  r.d1 = {lowest(5), highest(5)};
  r.d2 = {lowest(6), highest(6)};
  r.l1 = nominal.l1;
  r.l2 = nominal.l2;
  // det M = J2 (J1 - J2) - J12^2 cos^2 q2: at its least at J1 lo, J12 hi and an end of J2's
  // interval (concave in J2), with cos^2 q2 = 1.
  const auto det = [&](double j2) { return j2 * (lowest(0) - j2) - highest(1) * highest(1); };
  r.det_lower_bound = std::min(det(lowest(2)), det(highest(2)));
  if (!(r.det_lower_bound > 0.0 && r.a_minus_d.lo > 0.0 && lowest(2) > 0.0)) {
    throw std::invalid_argument(
        fmt::format("uncertainty: the box of base parameters holds arms whose mass matrix is "
                    "singular (det M down to {:.3g} kg^2 m^4): narrow it",
                    r.det_lower_bound));
  }
  return r;
}

ArmRanges ArmRanges::Nominal(const model::ArmParameters& nominal) {
  return Between(nominal, nominal, nominal);
}

bool ArmRanges::Contains(const model::ArmParameters& link, double mp) const {
  const Constants c = ConstantsOf(link);
  const Constants g = ConstantsOf(model::WithPayload(link, mp));
  const auto in = [](const Interval& i, double v) {
    const double slack = 1e-12 * std::max(1.0, std::abs(v));
    return i.lo - slack <= v && v <= i.hi + slack;
  };
  return in(a_minus_d, c.a_minus_d) && in(b, c.b) && in(d, c.d) && in(payload, mp) &&
         in(g1, g.g1) && in(g2, g.g2) && in(d1, c.d1) && in(d2, c.d2) &&
         (payload.hi == payload.lo || (link.l1 == l1 && link.l2 == l2));
}

UncertainArmModel::UncertainArmModel(const ArmRanges& ranges, const Vector4d& box,
                                     GravityCompensation gravity)
    : ranges_(ranges), box_(box), gravity_(gravity) {
  RequireSectorBox(box);
  // Stage 1: the premise bounds.
  const double s_hi = std::sin(box(1)), c_lo = std::cos(box(1));
  shared_ = {{"q1dot sin q2", -box(2) * s_hi, box(2) * s_hi},
             {"q2dot sin q2", -box(3) * s_hi, box(3) * s_hi}};
  const double mp_lo = ranges.payload.lo, mp_hi = ranges.payload.hi;
  const double d_hi = ranges.d.hi + mp_hi * ranges.l2 * ranges.l2;
  const double am_hi = ranges.a_minus_d.hi + mp_hi * ranges.l1 * ranges.l1;
  const double b_lo = ranges.b.lo + mp_lo * ranges.l1 * ranges.l2;
  const Interval det{ranges.det_lower_bound, d_hi * am_hi - (b_lo * c_lo) * (b_lo * c_lo)};
  if (!(det.lo > 0.0 && det.lo <= det.hi)) {
    throw std::invalid_argument(
        "uncertainty: too wide to bound the inverse mass matrix (det M may vanish in the box)");
  }
  const Eigen::Vector2d g_nominal = gravity == GravityCompensation::kNominal
                                        ? model::GravityCoefficients(ranges.nominal)
                                        : Eigen::Vector2d::Zero();
  const Interval s1 =
      Product({ranges.g1.lo - g_nominal(0), ranges.g1.hi - g_nominal(0)}, SincRange(box(0)));
  const Interval s12 = Product({ranges.g2.lo - g_nominal(1), ranges.g2.hi - g_nominal(1)},
                               SincRange(box(0) + box(1)));
  const auto pad = [](const Interval& i) {  // outward by 1e-12 relative, for rounding
    const double slack = 1e-12 * std::max({1.0, std::abs(i.lo), std::abs(i.hi)});
    return i.lo == i.hi ? i : Interval{i.lo - slack, i.hi + slack};
  };
  const std::array<std::pair<const char*, Interval>, kPremises> all{{
      {"1/det M", pad({1.0 / det.hi, 1.0 / det.lo})},
      {"(a - d) of the link", ranges.a_minus_d},
      {"d of the link", ranges.d},
      {"b of the link", ranges.b},
      {"cos q2", {c_lo, 1.0}},
      {"payload", ranges.payload},
      {"b with payload",
       {ranges.b.lo + mp_lo * ranges.l1 * ranges.l2, ranges.b.hi + mp_hi * ranges.l1 * ranges.l2}},
      {"d1", ranges.d1},
      {"d2", ranges.d2},
      {"dg1 sinc q1", pad(s1)},
      {"dg2 sinc(q1 + q2)", pad(s12)},
  }};
  for (size_t k = 0; k < all.size(); ++k) {
    unshared_.push_back({all[k].first, all[k].second.lo, all[k].second.hi});
    if (all[k].second.hi > all[k].second.lo) varying_.push_back(static_cast<int>(k));
  }
  // Stage 2: the vertices, shared corner s (p at max when bit 1 is set, r bit 0) times
  // unshared corner u (the last varying premise fastest).
  const int nu = unshared_corners();
  const int count = kSharedCorners * nu;
  vertices_.reserve(static_cast<size_t>(count));
  for (int s = 0; s < kSharedCorners; ++s) {
    const double p = (s & 2) != 0 ? shared_[0].hi : shared_[0].lo;
    const double r = (s & 1) != 0 ? shared_[1].hi : shared_[1].lo;
    for (int u = 0; u < nu; ++u) {
      std::array<double, kPremises> z{};
      for (size_t k = 0; k < z.size(); ++k) z[k] = unshared_[k].lo;
      const int nv = static_cast<int>(varying_.size());
      for (int j = 0; j < nv; ++j) {
        const auto& b = unshared_[static_cast<size_t>(varying_[static_cast<size_t>(j)])];
        z[static_cast<size_t>(varying_[static_cast<size_t>(j)])] =
            ((u >> (nv - 1 - j)) & 1) != 0 ? b.hi : b.lo;
      }
      vertices_.push_back(VertexAt(z, p, r, ranges.l1, ranges.l2));
    }
  }
}

std::vector<double> UncertainArmModel::UnsharedValues(const Vector4d& x,
                                                      const model::ArmParameters& link,
                                                      double payload) const {
  const Constants c = ConstantsOf(link);
  const model::ArmParameters arm = model::WithPayload(link, payload);
  const Constants g = ConstantsOf(arm);
  const Eigen::Vector2d g_nominal = gravity_ == GravityCompensation::kNominal
                                        ? model::GravityCoefficients(ranges_.nominal)
                                        : Eigen::Vector2d::Zero();
  return {1.0 / model::MassMatrix(arm, x.head<2>()).determinant(),
          c.a_minus_d,
          c.d,
          c.b,
          std::cos(x(1)),
          payload,
          g.b,
          c.d1,
          c.d2,
          (g.g1 - g_nominal(0)) * Sinc(x(0)),
          (g.g2 - g_nominal(1)) * Sinc(x(0) + x(1))};
}

void UncertainArmModel::Weights(const Vector4d& x, const model::ArmParameters& link, double payload,
                                double* shared, std::vector<double>* unshared) const {
  const double s2 = std::sin(x(1));
  const double mp = Upper(shared_[0], x(2) * s2), mr = Upper(shared_[1], x(3) * s2);
  shared[0] = (1.0 - mp) * (1.0 - mr);
  shared[1] = (1.0 - mp) * mr;
  shared[2] = mp * (1.0 - mr);
  shared[3] = mp * mr;
  const std::vector<double> z = UnsharedValues(x, link, payload);
  unshared->assign(static_cast<size_t>(unshared_corners()), 1.0);
  const int nv = static_cast<int>(varying_.size());
  for (int u = 0; u < unshared_corners(); ++u) {
    double h = 1.0;
    for (int j = 0; j < nv; ++j) {
      const size_t k = static_cast<size_t>(varying_[static_cast<size_t>(j)]);
      const double m = Upper(unshared_[k], z[k]);
      h *= ((u >> (nv - 1 - j)) & 1) != 0 ? m : 1.0 - m;
    }
    (*unshared)[static_cast<size_t>(u)] = h;
  }
}

Eigen::Vector2d UncertainArmModel::Compensation(const Eigen::Vector2d& q) const {
  return gravity_ == GravityCompensation::kNominal ? model::GravityVector(ranges_.nominal, q)
                                                   : Eigen::Vector2d::Zero();
}

}  // namespace armctl::fuzzy
