#pragma once

// Numbers printed in the thesis, for the report's side-by-side tables (section 3.5; the pole
// pairing of Kpp1 and Kpp2 corrected as in docs/thesis-notes.md item 1).

#include <Eigen/Core>
#include <string>
#include <vector>

namespace armctl::report::internal {

struct PrintedMatrix {
  std::string name;       ///< controller or observer name in the thesis scenario
  std::string label;      ///< as printed
  Eigen::MatrixXd value;  ///< 2 decimals as printed (some truncated)
};

inline std::vector<PrintedMatrix> PrintedGains() {
  Eigen::MatrixXd K1(2, 4), K2(2, 4), P1(2, 4), P2(2, 4), L(4, 2);
  K1 << 31663.09, 2.56, 394.95, 24.35, 1.08, 31624.6, 24.34, 77.94;
  K2 << 80.6, 3.78, 15.76, 1.16, 0.64, 3.51, 0.2, 0.07;
  P1 << 670.08, 48.26, 133.55, 10.21, 48.26, 27.31, 10.21, 0.6067;
  P2 << 10117.04, 744.81, 549.22, 40.86, 744.81, 409.58, 40.86, 17.42;
  L << 1000.25, 0.01, 0.01, 1000.02, 253.99, 16.86, 5.27, 27.78;
  return {{"lqr1", "Klqr1", K1},
          {"lqr2", "Klqr2", K2},
          {"pp1", "Kpp1", P1},
          {"pp2", "Kpp2", P2},
          {"obs", "L", L}};
}

/// Section 4.6: the best (alpha_cl, alpha_obs) of the thesis's sweep.
inline constexpr double kThesisBestPair[2] = {0.51, 0.23};
/// Chapter 5: the only pair the thesis found stable on its multibody model.
inline constexpr double kThesisMultibodyPair[2] = {0.71, 0.83};

/// (3.5), (3.6) as printed (2 decimals).
inline Eigen::MatrixXd PrintedA() {
  Eigen::MatrixXd A(4, 4);
  A << 0, 0, 1, 0, 0, 0, 0, 1, 16.95, -0.69, -2.29, 4.18, -12.96, 19.178, 4.18, -56.66;
  return A;
}

inline Eigen::MatrixXd PrintedB() {
  Eigen::MatrixXd B(4, 2);
  B << 0, 0, 0, 0, 0.46, -0.84, -0.84, 11.33;
  return B;
}

}  // namespace armctl::report::internal
