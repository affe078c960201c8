#pragma once

#include <Eigen/Core>

namespace armctl::linear {

/// A continuous-time linear time-invariant model xdot = A x + B u, y = C x + D u.
/// Shapes: A n x n, B n x m, C p x n, D p x m.
struct StateSpace {
  Eigen::MatrixXd A;
  Eigen::MatrixXd B;
  Eigen::MatrixXd C;
  Eigen::MatrixXd D;

  int states() const { return static_cast<int>(A.rows()); }
  int inputs() const { return static_cast<int>(B.cols()); }
  int outputs() const { return static_cast<int>(C.rows()); }
};

}  // namespace armctl::linear
