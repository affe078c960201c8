#include "armctl/model/base_parameters.hpp"

#include <fmt/format.h>

#include <cmath>

namespace armctl::model {

const std::array<BaseParameterInfo, kBaseParameterCount>& BaseParameterInfos() {
  static const std::array<BaseParameterInfo, kBaseParameterCount> infos = {{
      {"J1", "kg m^2", "I1 + I2 + m1 lc1^2 + m2 (l1^2 + lc2^2): joint 1's inertia at q2 = pi/2"},
      {"J12", "kg m^2", "m2 l1 lc2: the coupling of the two links"},
      {"J2", "kg m^2", "I2 + m2 lc2^2: link 2's inertia about joint 2"},
      {"mg1", "N m", "(m1 lc1 + m2 l1) g: the gravity moment of both links about joint 1"},
      {"mg2", "N m", "m2 lc2 g: the gravity moment of link 2 about joint 2"},
      {"d1", "N m s/rad", "viscous damping of joint 1"},
      {"d2", "N m s/rad", "viscous damping of joint 2"},
  }};
  return infos;
}

BaseParameters BaseOf(const ArmParameters& p) {
  BaseParameters pi;
  pi << p.I1 + p.I2 + p.m1 * p.lc1 * p.lc1 + p.m2 * (p.l1 * p.l1 + p.lc2 * p.lc2),
      p.m2 * p.l1 * p.lc2, p.I2 + p.m2 * p.lc2 * p.lc2, (p.m1 * p.lc1 + p.m2 * p.l1) * p.g,
      p.m2 * p.lc2 * p.g, p.d1, p.d2;
  return pi;
}

Eigen::Matrix<double, 2, kBaseParameterCount> Regressor(const Eigen::Vector2d& q,
                                                        const Eigen::Vector2d& qd,
                                                        const Eigen::Vector2d& qdd) {
  const double s1 = std::sin(q(0)), s2 = std::sin(q(1)), c2 = std::cos(q(1));
  const double s12 = std::sin(q(0) + q(1));
  Eigen::Matrix<double, 2, kBaseParameterCount> Y;
  Y << qdd(0), c2 * (2.0 * qdd(0) + qdd(1)) - s2 * (2.0 * qd(0) * qd(1) + qd(1) * qd(1)), qdd(1),
      -s1, -s12, qd(0), 0.0,  //
      0.0, c2 * qdd(0) + s2 * qd(0) * qd(0), qdd(0) + qdd(1), 0.0, -s12, 0.0, qd(1);
  return Y;
}

std::optional<ArmParameters> Realize(const BaseParameters& base, const ArmParameters& like,
                                     std::string* why, std::string* key) {
  const auto refuse = [&](std::string_view about,
                          std::string reason) -> std::optional<ArmParameters> {
    if (why != nullptr) *why = std::move(reason);
    if (key != nullptr) *key = std::string(about);
    return std::nullopt;
  };
  for (int i = 0; i < kBaseParameterCount; ++i) {
    const auto& info = BaseParameterInfos()[static_cast<size_t>(i)];
    const bool damping = i >= 5;
    if (!std::isfinite(base(i)) || (damping ? base(i) < 0.0 : base(i) <= 0.0)) {
      return refuse(info.name, fmt::format("{} = {:.6g}: a physical arm has {} > {}0", info.name,
                                           base(i), info.name, damping ? "= " : ""));
    }
  }
  if (!(like.g > 0.0 && std::isfinite(like.g))) {
    return refuse("g", fmt::format("g = {:.6g}: the base parameters mg1 and mg2 are gravity "
                                   "moments, which give the links' masses only with g > 0",
                                   like.g));
  }
  const double J1 = base(0), J12 = base(1), J2 = base(2);
  ArmParameters p = like;
  p.d1 = base(5);
  p.d2 = base(6);
  // Link 2: m2 lc2 and m2 l1 lc2 fix l1; lc2 is free where I2 = J2 - m2 lc2^2 stays > 0.
  const double m2lc2 = base(4) / p.g;
  p.l1 = J12 / m2lc2;
  const double lc2_max = J2 / m2lc2;  // I2 = 0 there
  // Joint 1's inertia left for link 1 grows with lc2 (m2 l1^2 = J12 l1 / lc2 shrinks).
  const auto link1_inertia = [&](double lc2) { return J1 - J2 - J12 * p.l1 / lc2; };
  p.lc2 = like.lc2 < lc2_max && link1_inertia(like.lc2) > 0.0 ? like.lc2 : 0.99 * lc2_max;
  if (!(link1_inertia(p.lc2) > 0.0)) {
    return refuse("J1", fmt::format("J1 = {:.6g} is not above what link 2 alone gives joint 1 "
                                    "(J2 + J12^2 / J2 = {:.6g}): no physical arm",
                                    J1, J2 + J12 * J12 / J2));
  }
  p.m2 = m2lc2 / p.lc2;
  p.I2 = J2 - m2lc2 * p.lc2;
  // Link 1: m1 lc1 from the gravity moment; lc1 free where I1 stays > 0.
  const double m1lc1 = base(3) / p.g - p.m2 * p.l1;
  if (!(m1lc1 > 0.0)) {
    return refuse("mg1", fmt::format("mg1 = {:.6g} N m is not above link 2's share m2 l1 g = "
                                     "{:.6g}: no physical arm",
                                     base(3), p.m2 * p.l1 * p.g));
  }
  const double rest = link1_inertia(p.lc2);  // m1 lc1^2 + I1
  const double lc1_max = rest / m1lc1;
  p.lc1 = like.lc1 < lc1_max ? like.lc1 : 0.5 * lc1_max;
  p.m1 = m1lc1 / p.lc1;
  p.I1 = rest - m1lc1 * p.lc1;
  // Link 2's values come from mg2 (with J12 and J2), link 1's from mg1: name the moment.
  for (const ParameterField& field : ArmParameterFields()) {
    if (auto reason = CheckParameterValue(field, p.*field.member)) {
      const std::string_view name = field.name;
      const bool link2 = name == "m2" || name == "l1" || name == "lc2" || name == "I2";
      const std::string_view about = link2 ? "mg2" : "mg1";
      return refuse(about,
                    fmt::format("{} = {:.6g} N m gives no arm that double precision holds "
                                "({} = {:.6g}: {})",
                                about, link2 ? base(4) : base(3), name, p.*field.member, *reason));
    }
  }
  return p;
}

}  // namespace armctl::model
