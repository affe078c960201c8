#pragma once

// Luenberger observer gains (thesis section 3.4): xhat' = A xhat + B u + L (y - C xhat), whose
// estimation error obeys e' = (A - L C) e. Both designs work on the dual pair (A', C').

#include <Eigen/Core>
#include <string>
#include <variant>
#include <vector>

#include "armctl/control/lqr.hpp"
#include "armctl/control/pole_placement.hpp"
#include "armctl/linear/discretization.hpp"

namespace armctl::control {

struct ObserverDesign {
  /// The dual design's own status: LqrStatus (LqrObserver) or PlacementStatus (PlaceObserver).
  std::variant<LqrStatus, PlacementStatus> status = LqrStatus::kNoStabilizingSolution;
  std::string message;                 ///< empty on success, else why not (one line)
  Eigen::MatrixXd L;                   ///< n x p observer gain
  Eigen::VectorXcd poles;              ///< eig(A - L C)
  Eigen::MatrixXd P;                   ///< lqr: the dual Riccati solution (empty for place)
  double relative_residual = 0.0;      ///< lqr: of the dual Riccati equation
  double eigenvector_condition = 0.0;  ///< place: of the dual placement
  std::vector<std::string> warnings;
  bool ok() const {
    return std::visit([](auto s) { return s == decltype(s)::kSuccess; }, status);
  }
};

/// L = K' with K = lqr(A', C', Q, R) (the thesis's duality design; Q n x n, R p x p).
/// @throws std::invalid_argument on shapes; refusals (not detectable, ...) are in `message`.
ObserverDesign LqrObserver(const Eigen::Ref<const Eigen::MatrixXd>& A,
                           const Eigen::Ref<const Eigen::MatrixXd>& C,
                           const Eigen::Ref<const Eigen::MatrixXd>& Q,
                           const Eigen::Ref<const Eigen::MatrixXd>& R);

/// L = K' with K placing the poles of A' - C' K (so eig(A - LC) = poles).
/// @throws std::invalid_argument on shapes; refusals (not observable, ...) are in `message`.
ObserverDesign PlaceObserver(const Eigen::Ref<const Eigen::MatrixXd>& A,
                             const Eigen::Ref<const Eigen::MatrixXd>& C,
                             const Eigen::Ref<const Eigen::VectorXcd>& poles);

using linear::DiscreteObserverForm;

/// The discrete observers: L_p = K' with K = dlqr(Ad', C', Q, R) or K placing eig(Ad' - C' K)
/// at `poles_z`; then L = L_p (predictor) or Ad^-1 L_p (current). `poles` is eig of the error
/// map. Ad must be invertible for the current form (a ZOH discretisation always is).
/// @throws std::invalid_argument on shapes.
ObserverDesign DiscreteLqrObserver(const Eigen::Ref<const Eigen::MatrixXd>& Ad,
                                   const Eigen::Ref<const Eigen::MatrixXd>& C,
                                   const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                   const Eigen::Ref<const Eigen::MatrixXd>& R,
                                   DiscreteObserverForm form);
ObserverDesign DiscretePlaceObserver(const Eigen::Ref<const Eigen::MatrixXd>& Ad,
                                     const Eigen::Ref<const Eigen::MatrixXd>& C,
                                     const Eigen::Ref<const Eigen::VectorXcd>& poles_z,
                                     DiscreteObserverForm form);

}  // namespace armctl::control
