#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "armctl/model/arm_dynamics.hpp"

namespace armctl::linear {

/// Local stability of an equilibrium, judged from the eigenvalues of its linearisation.
enum class Stability {
  kAsymptoticallyStable,  ///< every eigenvalue has Re < 0
  kUnstable,              ///< some eigenvalue has Re > 0
  kMarginal,              ///< none with Re > 0, some on the imaginary axis: linearisation
                          ///< is inconclusive (e.g. an undamped arm)
};

const char* ToString(Stability s);

/// One zero-input equilibrium of (2.12).
struct Equilibrium {
  model::Vector4d x;             ///< [q1, q2, 0, 0]
  std::string description;       ///< e.g. "link 1 up, link 2 up"
  Eigen::VectorXcd eigenvalues;  ///< of the linearisation A
  Stability stability = Stability::kUnstable;
};

/// The equilibria of the arm with u = 0 and qd = 0, i.e. the solutions of G(q) = 0 with q1, q2
/// in [0, 2 pi): sin(q1) = 0 and sin(q1 + q2) = 0, so q1, q2 in {0, pi}. Each is classified
/// from its linearisation. When g = 0 or m2 lc2 = 0 every point of a curve is an equilibrium;
/// the four points are still returned and `continuum` says so.
struct EquilibriumSet {
  std::vector<Equilibrium> points;
  bool continuum = false;
  std::string note;
};

EquilibriumSet ZeroInputEquilibria(const model::ArmParameters& p);

}  // namespace armctl::linear
