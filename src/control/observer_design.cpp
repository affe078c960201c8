#include "armctl/control/observer_design.hpp"

#include "armctl/linalg/decompositions.hpp"

namespace armctl::control {

namespace {

// Dual wording: "(A, B) is not stabilisable" becomes a statement about (A, C).
std::string Dualise(const std::string& message) {
  std::string out = message;
  const auto replace = [&out](const std::string& from, const std::string& to) {
    for (size_t pos = out.find(from); pos != std::string::npos; pos = out.find(from, pos)) {
      out.replace(pos, from.size(), to);
      pos += to.size();
    }
  };
  replace("(A, B) is not stabilisable", "(A, C) is not detectable");
  replace("(A, B) is not controllable", "(A, C) is not observable");
  replace("uncontrollable", "unobservable");
  replace("||[A B]||_F", "||[A' C']||_F");
  return out;
}

// The observer of an LQR design on the dual pair (A', C'): L = K', error poles eig(A - L C).
ObserverDesign FromDualLqr(const LqrResult& dual, const Eigen::Ref<const Eigen::MatrixXd>& A,
                           const Eigen::Ref<const Eigen::MatrixXd>& C) {
  ObserverDesign d;
  d.status = dual.status;
  d.message = Dualise(dual.message);
  if (!d.ok()) return d;
  d.L = dual.K.transpose();
  d.P = dual.P;
  d.relative_residual = dual.relative_residual;
  d.poles = (A - d.L * C).eigenvalues();
  return d;
}

// The discrete forms from a predictor design: the current form's gain is Ad^-1 L_p, and the
// error map is Ad - L_p C in both (similar matrices), recomputed here from the final gain.
void ToForm(const Eigen::Ref<const Eigen::MatrixXd>& Ad, const Eigen::Ref<const Eigen::MatrixXd>& C,
            DiscreteObserverForm form, ObserverDesign* d) {
  if (!d->ok()) return;
  if (form == DiscreteObserverForm::kCurrent) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(Ad);
    d->L = lu.solve(d->L);
    d->poles = MatchPoles(d->poles, (Ad - Ad * d->L * C).eigenvalues());
  }
}

}  // namespace

ObserverDesign DiscreteLqrObserver(const Eigen::Ref<const Eigen::MatrixXd>& Ad,
                                   const Eigen::Ref<const Eigen::MatrixXd>& C,
                                   const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                   const Eigen::Ref<const Eigen::MatrixXd>& R,
                                   DiscreteObserverForm form) {
  ObserverDesign d =
      FromDualLqr(DiscreteLqr(Ad.transpose(), C.transpose(), Q.transpose(), R.transpose()), Ad, C);
  ToForm(Ad, C, form, &d);
  return d;
}

ObserverDesign DiscretePlaceObserver(const Eigen::Ref<const Eigen::MatrixXd>& Ad,
                                     const Eigen::Ref<const Eigen::MatrixXd>& C,
                                     const Eigen::Ref<const Eigen::VectorXcd>& poles_z,
                                     DiscreteObserverForm form) {
  ObserverDesign d = PlaceObserver(Ad, C, poles_z);
  ToForm(Ad, C, form, &d);
  return d;
}

ObserverDesign LqrObserver(const Eigen::Ref<const Eigen::MatrixXd>& A,
                           const Eigen::Ref<const Eigen::MatrixXd>& C,
                           const Eigen::Ref<const Eigen::MatrixXd>& Q,
                           const Eigen::Ref<const Eigen::MatrixXd>& R) {
  return FromDualLqr(Lqr(A.transpose(), C.transpose(), Q.transpose(), R.transpose()), A, C);
}

ObserverDesign PlaceObserver(const Eigen::Ref<const Eigen::MatrixXd>& A,
                             const Eigen::Ref<const Eigen::MatrixXd>& C,
                             const Eigen::Ref<const Eigen::VectorXcd>& poles) {
  const PlacementResult dual = PlacePoles(A.transpose(), C.transpose(), poles);
  ObserverDesign d;
  d.status = dual.status;
  d.message = Dualise(dual.message);
  d.warnings = dual.warnings;
  if (!d.ok()) return d;
  d.L = dual.K.transpose();
  d.eigenvector_condition = dual.eigenvector_condition;
  d.poles = MatchPoles(poles, (A - d.L * C).eigenvalues());
  return d;
}

}  // namespace armctl::control
