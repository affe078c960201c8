#include "armctl/linear/equilibria.hpp"

#include <numbers>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/linearization.hpp"

namespace armctl::linear {

const char* ToString(Stability s) {
  switch (s) {
    case Stability::kAsymptoticallyStable:
      return "asymptotically stable";
    case Stability::kUnstable:
      return "unstable";
    case Stability::kMarginal:
      return "marginal (linearisation inconclusive)";
  }
  return "?";
}

EquilibriumSet ZeroInputEquilibria(const model::ArmParameters& p) {
  constexpr double pi = std::numbers::pi;
  struct Candidate {
    double q1, q2;
    const char* description;
  };
  // q2 is relative to link 1, so link 2 points up when q1 + q2 is a multiple of 2 pi.
  const Candidate candidates[] = {
      {0.0, 0.0, "link 1 up, link 2 up (upright)"},
      {0.0, pi, "link 1 up, link 2 down"},
      {pi, 0.0, "link 1 down, link 2 down (hanging)"},
      {pi, pi, "link 1 down, link 2 up"},
  };

  EquilibriumSet set;
  for (const Candidate& c : candidates) {
    const ArmLinearization lin = LinearizeAtConfiguration(p, Eigen::Vector2d(c.q1, c.q2));
    Equilibrium e;
    e.x = lin.x0;
    e.description = c.description;
    e.eigenvalues = lin.sys.A.eigenvalues();
    // Classify by the largest real part, relative to the size of A.
    const double tol = 1e-9 * std::max(1.0, lin.sys.A.norm());
    const double max_re = e.eigenvalues.real().maxCoeff();
    e.stability = max_re > tol    ? Stability::kUnstable
                  : max_re < -tol ? Stability::kAsymptoticallyStable
                                  : Stability::kMarginal;
    set.points.push_back(std::move(e));
  }
  if (p.g == 0.0) {
    set.continuum = true;
    set.note = "g = 0: every configuration at rest is an equilibrium";
  } else if (p.m2 * p.lc2 == 0.0) {
    set.continuum = true;
    set.note = "lc2 = 0: link 2 exerts no gravity torque, so q2 is free when sin(q1) = 0";
  }
  return set;
}

}  // namespace armctl::linear
