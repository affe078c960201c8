#include "armctl/control/pole_placement.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/analysis.hpp"

namespace armctl::control {

namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXcd;
using cplx = std::complex<double>;

bool SamePole(const cplx& a, const cplx& b) {
  return std::abs(a - b) <= 1e-10 * std::max(1.0, std::abs(a));
}

PlacementResult Refuse(PlacementStatus status, std::string message, const VectorXcd& poles) {
  PlacementResult r;
  r.status = status;
  r.message = std::move(message);
  r.requested = poles;
  return r;
}

void CheckShapes(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const MatrixXd>& B,
                 const Eigen::Ref<const VectorXcd>& poles) {
  if (A.rows() == 0 || A.rows() != A.cols()) {
    throw std::invalid_argument(fmt::format("A must be square (got {}x{})", A.rows(), A.cols()));
  }
  if (B.rows() != A.rows() || B.cols() == 0) {
    throw std::invalid_argument(
        fmt::format("B must be {}xm (got {}x{})", A.rows(), B.rows(), B.cols()));
  }
  if (!A.allFinite() || !B.allFinite() || !poles.allFinite()) {
    throw std::invalid_argument("A, B and the poles must be finite");
  }
}

// Checks that do not depend on the method: count, conjugate pairs, multiplicity,
// controllability. nullopt when the request is admissible.
std::optional<PlacementResult> CheckRequest(const MatrixXd& A, const MatrixXd& B,
                                            const VectorXcd& poles, int rank_b) {
  const auto n = A.rows();
  if (poles.size() != n) {
    return Refuse(PlacementStatus::kWrongPoleCount,
                  fmt::format("expected {} poles, got {}", n, poles.size()), poles);
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    int multiplicity = 0, conjugates = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      multiplicity += SamePole(poles(i), poles(j));
      conjugates += SamePole(std::conj(poles(i)), poles(j));
    }
    if (poles(i).imag() != 0.0 && conjugates != multiplicity) {
      return Refuse(
          PlacementStatus::kUnpairedComplexPole,
          fmt::format("complex pole {} has no conjugate partner", linear::FormatComplex(poles(i))),
          poles);
    }
    if (multiplicity > rank_b) {
      return Refuse(PlacementStatus::kMultiplicityTooHigh,
                    fmt::format("pole {} is repeated {} times, more than rank(B) = {}",
                                linear::FormatComplex(poles(i)), multiplicity, rank_b),
                    poles);
    }
  }
  for (const linear::PbhEigenvalueTest& t : linear::PbhControllabilityTests(A, B)) {
    if (!t.passes) {
      return Refuse(PlacementStatus::kNotControllable,
                    fmt::format("(A, B) is not controllable: the mode at {} is uncontrollable "
                                "(PBH sigma_min/||[A B]||_F = {:.2g})",
                                linear::FormatComplex(t.eigenvalue), t.relative_min_singular_value),
                    poles);
    }
  }
  return std::nullopt;
}

// For each achieved pole (an eigenvalue of A - B K, matched to its request), the size below
// which its relative error is not checked: rounding moves a computed simple eigenvalue by about
// eps (||A|| + ||B|| ||K||) kappa_i, kappa_i = ||w_i|| ||v_i|| its condition (v_i its right, w_i
// its left eigenvector, w_i' v_i = 1), so a pole smaller than 16 n times that over the bar is
// judged against that floor instead of its own size. At most 1 (the floor before, in the poles' own
// unit): the check is never laxer than that, and an eigenvalue whose condition is not finite
// gets it.
Eigen::VectorXd CheckFloors(const MatrixXd& A, const MatrixXd& B, const MatrixXd& K,
                            const Eigen::EigenSolver<MatrixXd>& eig, const VectorXcd& achieved,
                            double bar) {
  const Eigen::Index n = A.rows();
  // The scale of A - B K as it was formed: a large gain cancelling a large A rounds at the
  // size of its terms, not of the difference.
  const auto norm2 = [](const MatrixXd& M) {
    return M.size() > 0 ? Eigen::JacobiSVD<MatrixXd>(M).singularValues()(0) : 0.0;
  };
  const double norm = norm2(A) + norm2(B) * norm2(K);
  const MatrixXcd V = eig.eigenvectors();
  const Eigen::PartialPivLU<MatrixXcd> lu(V);
  const MatrixXcd W = lu.solve(MatrixXcd::Identity(n, n));  // rows: the left eigenvectors
  const VectorXcd& values = eig.eigenvalues();
  Eigen::VectorXd floors = Eigen::VectorXd::Ones(achieved.size());
  for (Eigen::Index i = 0; i < achieved.size(); ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      if (values(j) != achieved(i)) continue;
      const double kappa = W.row(j).norm() * V.col(j).norm();
      const double floor = 16.0 * static_cast<double>(n) * std::numeric_limits<double>::epsilon() *
                           norm * kappa / bar;
      if (std::isfinite(floor)) floors(i) = std::min(floor, 1.0);
      break;
    }
  }
  return floors;
}

// Fills in achieved poles, errors and warnings; the status becomes success when every pole is
// within the acceptance bar, else kInaccurate naming the worst one.
void Finish(const MatrixXd& A, const MatrixXd& B, const PlacementOptions& options,
            PlacementResult* r) {
  const MatrixXd closed = A - B * r->K;
  const Eigen::EigenSolver<MatrixXd> eig(closed);
  r->achieved = MatchPoles(r->requested, eig.eigenvalues());
  r->check_floor = CheckFloors(A, B, r->K, eig, r->achieved, options.max_relative_error);
  r->max_relative_error = 0.0;
  Eigen::Index worst = 0;
  for (Eigen::Index i = 0; i < r->requested.size(); ++i) {
    const double err = std::abs(r->achieved(i) - r->requested(i)) /
                       std::max(r->check_floor(i), std::abs(r->requested(i)));
    // A NaN error is the worst there is.
    if (!(err <= r->max_relative_error)) {
      r->max_relative_error = std::isnan(err) ? std::numeric_limits<double>::infinity() : err;
      worst = i;
    }
    if (err > options.warn_relative_error) {
      r->warnings.push_back(fmt::format(
          "pole {} placed at {}, more than {:.0f}% away", linear::FormatComplex(r->requested(i)),
          linear::FormatComplex(r->achieved(i)), 100.0 * options.warn_relative_error));
    }
  }
  if (!(r->max_relative_error <= options.max_relative_error)) {
    r->status = PlacementStatus::kInaccurate;
    r->message = fmt::format(
        "pole {} is placed at {}: relative error {:.2g}, above the bar {:.2g} (eigenvector "
        "condition {:.2g})",
        linear::FormatComplex(r->requested(worst)), linear::FormatComplex(r->achieved(worst)),
        r->max_relative_error, options.max_relative_error, r->eigenvector_condition);
    return;
  }
  r->status = PlacementStatus::kSuccess;
}

// Orthonormal basis of ker U1^H (A - lambda I): the vectors that can be closed-loop eigenvectors
// for lambda. Dimension m when (A, B) is controllable.
MatrixXcd AdmissibleSubspace(const MatrixXd& A, const MatrixXd& U1, const cplx& lambda, int m) {
  const auto n = A.rows();
  if (U1.cols() == 0) return MatrixXcd::Identity(n, n);
  if (lambda.imag() == 0.0) {  // a real pole has a real subspace
    const MatrixXd M = (A - lambda.real() * MatrixXd::Identity(n, n)).transpose() * U1;
    const Eigen::HouseholderQR<MatrixXd> qr(M);
    return MatrixXd(qr.householderQ()).rightCols(m).cast<cplx>();
  }
  const MatrixXcd M =
      (A.cast<cplx>() - lambda * MatrixXcd::Identity(n, n)).adjoint() * U1.cast<cplx>();
  const Eigen::HouseholderQR<MatrixXcd> qr(M);  // M is n x (n - m): range(M)^perp is the kernel
  return MatrixXcd(qr.householderQ()).rightCols(m);
}

// The poles in a canonical order, and each one's conjugate partner (itself when real): complex
// pairs first, each as (a + ib, a - ib) with b > 0, by real part then imaginary part; then the
// real poles in increasing order. The placement sees only this order, so any permutation of
// the same poles gives the same gain, to the bit.
struct CanonicalPoles {
  VectorXcd poles;
  std::vector<Eigen::Index> pair_of;
};

// nullopt when a pole with a positive imaginary part has no partner among the ones with a
// negative imaginary part (SamePole of its conjugate), or the other way round: a pole with a
// tiny imaginary part is its own conjugate to CheckRequest's tolerance, but not a pair.
std::optional<CanonicalPoles> Canonicalize(const VectorXcd& given) {
  std::vector<cplx> upper, lower, real;
  for (Eigen::Index i = 0; i < given.size(); ++i) {
    const cplx p = given(i);
    (p.imag() > 0.0 ? upper : p.imag() < 0.0 ? lower : real).push_back(p);
  }
  const auto by_parts = [](const cplx& a, const cplx& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  };
  std::sort(upper.begin(), upper.end(), by_parts);
  std::sort(real.begin(), real.end(), by_parts);
  CanonicalPoles c;
  c.poles.resize(given.size());
  std::vector<bool> used(lower.size(), false);
  Eigen::Index k = 0;
  for (const cplx& p : upper) {
    size_t partner = lower.size();
    for (size_t j = 0; j < lower.size() && partner == lower.size(); ++j) {
      if (!used[j] && SamePole(std::conj(p), lower[j])) partner = j;
    }
    if (partner == lower.size()) return std::nullopt;
    used[partner] = true;
    c.pair_of.push_back(k + 1);
    c.pair_of.push_back(k);
    c.poles(k++) = p;
    c.poles(k++) = std::conj(p);
  }
  if (upper.size() != lower.size()) return std::nullopt;
  for (const cplx& p : real) {
    c.pair_of.push_back(k);
    c.poles(k++) = p;
  }
  if (k != given.size()) return std::nullopt;
  return c;
}

// Eigenvectors in real form: a pair lambda = a + ib with x = u + iv gives the columns (u, v).
MatrixXd RealForm(const MatrixXcd& X, const std::vector<Eigen::Index>& pair_of) {
  MatrixXd Xr = X.real();
  for (Eigen::Index j = 0; j < X.cols(); ++j) {
    const Eigen::Index k = pair_of[static_cast<size_t>(j)];
    if (k > j) Xr.col(k) = X.col(j).imag();
  }
  return Xr;
}

// The real block diagonal with the poles as eigenvalues: a, or [[a, b], [-b, a]] for a pair
// a +- ib, matching RealForm's columns.
MatrixXd RealBlockDiagonal(const VectorXcd& poles, const std::vector<Eigen::Index>& pair_of) {
  const auto n = poles.size();
  MatrixXd L = MatrixXd::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index k = pair_of[static_cast<size_t>(j)];
    L(j, j) = poles(j).real();
    if (k > j) {
      L(j, k) = poles(j).imag();
      L(k, j) = -poles(j).imag();
    }
  }
  return L;
}

// The real unit vector of span(S) (S real, orthonormal columns) most aligned with a complex
// y = yr + i yi, whose phase is arbitrary: x = S c maximising (yr'x)^2 + (yi'x)^2, i.e. c the
// top eigenvector of cr cr' + ci ci' (cr = S'yr, ci = S'yi), which is [cr ci] w for w the top
// eigenvector of the 2 x 2 Gram matrix of cr and ci, w = (cos t, sin t) in closed form. Taking
// Re(S'y) alone vanishes when y is nearly imaginary.
Eigen::VectorXcd BestRealVector(const MatrixXd& S, const Eigen::VectorXcd& y) {
  const Eigen::VectorXd cr = S.transpose() * y.real();
  const Eigen::VectorXd ci = S.transpose() * y.imag();
  const double t = 0.5 * std::atan2(2.0 * cr.dot(ci), cr.squaredNorm() - ci.squaredNorm());
  return (S * (std::cos(t) * cr + std::sin(t) * ci)).cast<cplx>();
}

// KNV method 0: the eigenvector of each (leading) pole in its admissible subspace, replaced in
// turn by the projection onto that subspace of the direction orthogonal to all the others,
// until |det X| (unit columns) stops growing. Repeated poles start from different basis
// vectors of their common subspace.
MatrixXcd SweepEigenvectors(const MatrixXd& A, const MatrixXd& U1, const VectorXcd& poles,
                            const std::vector<Eigen::Index>& pair_of, int m,
                            const PlacementOptions& options, int* iterations) {
  const auto n = A.rows();
  const auto leads = [&](Eigen::Index j) { return pair_of[static_cast<size_t>(j)] >= j; };
  const auto set = [&](MatrixXcd* X, Eigen::Index j, const Eigen::VectorXcd& x) {
    X->col(j) = x / x.norm();
    if (pair_of[static_cast<size_t>(j)] != j) {
      X->col(pair_of[static_cast<size_t>(j)]) = X->col(j).conjugate();
    }
  };
  std::vector<MatrixXcd> S(static_cast<size_t>(n));
  MatrixXcd X(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (!leads(j)) continue;
    S[static_cast<size_t>(j)] = AdmissibleSubspace(A, U1, poles(j), m);
    int earlier = 0;
    for (Eigen::Index k = 0; k < j; ++k) earlier += SamePole(poles(k), poles(j));
    set(&X, j, S[static_cast<size_t>(j)].col(earlier % m));
  }
  double det = std::abs(X.determinant());
  for (*iterations = 0; *iterations < options.max_iterations;) {
    ++*iterations;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (!leads(j)) continue;
      MatrixXcd others(n, n - 1);
      others << X.leftCols(j), X.rightCols(n - j - 1);
      const Eigen::HouseholderQR<MatrixXcd> qr(others);
      const Eigen::VectorXcd y = MatrixXcd(qr.householderQ()).col(n - 1);
      const MatrixXcd& Sj = S[static_cast<size_t>(j)];
      const Eigen::VectorXcd x = poles(j).imag() == 0.0 ? BestRealVector(Sj.real(), y)
                                                        : Eigen::VectorXcd(Sj * (Sj.adjoint() * y));
      if (x.norm() > 1e-12) set(&X, j, x);
    }
    // Converged once |det X| is positive and grows by less than the tolerance.
    const double new_det = std::abs(X.determinant());
    const bool converged = new_det > 0.0 && new_det - det <= options.tolerance * new_det;
    det = new_det;
    if (converged) break;
  }
  return X;
}

}  // namespace

const char* ToString(PlacementStatus status) {
  switch (status) {
    case PlacementStatus::kSuccess:
      return "success";
    case PlacementStatus::kWrongPoleCount:
      return "wrong number of poles";
    case PlacementStatus::kUnpairedComplexPole:
      return "complex pole without its conjugate";
    case PlacementStatus::kMultiplicityTooHigh:
      return "pole multiplicity above rank(B)";
    case PlacementStatus::kRankDeficientB:
      return "B rank deficient";
    case PlacementStatus::kNotControllable:
      return "not controllable";
    case PlacementStatus::kFailed:
      return "placement failed";
    case PlacementStatus::kInaccurate:
      return "poles not placed accurately";
  }
  return "?";
}

VectorXcd MatchPoles(const Eigen::Ref<const VectorXcd>& requested,
                     const Eigen::Ref<const VectorXcd>& achieved) {
  VectorXcd out(requested.size());
  std::vector<bool> used(static_cast<size_t>(achieved.size()), false);
  for (Eigen::Index i = 0; i < requested.size(); ++i) {
    Eigen::Index best = -1;
    for (Eigen::Index j = 0; j < achieved.size(); ++j) {
      if (used[static_cast<size_t>(j)]) continue;
      if (best < 0 ||
          std::abs(achieved(j) - requested(i)) < std::abs(achieved(best) - requested(i))) {
        best = j;
      }
    }
    used[static_cast<size_t>(best)] = true;
    out(i) = achieved(best);
  }
  return out;
}

PlacementResult PlacePoles(const Eigen::Ref<const MatrixXd>& A_in,
                           const Eigen::Ref<const MatrixXd>& B_in,
                           const Eigen::Ref<const VectorXcd>& poles_in,
                           const PlacementOptions& options) {
  CheckShapes(A_in, B_in, poles_in);
  const MatrixXd A = A_in, B = B_in;
  const auto n = A.rows();
  const int m = static_cast<int>(B.cols());

  // B = U [Z; 0]: U0 spans range(B), U1 its orthogonal complement.
  const Eigen::HouseholderQR<MatrixXd> qr_b(B);
  const MatrixXd U = qr_b.householderQ();
  const MatrixXd Z = qr_b.matrixQR().topRows(m).triangularView<Eigen::Upper>();
  const int rank_b = linear::NumericalRank(B).rank;
  if (rank_b < m) {
    return Refuse(PlacementStatus::kRankDeficientB,
                  fmt::format("B must have full column rank (rank {} of {})", rank_b, m), poles_in);
  }
  if (auto refusal = CheckRequest(A, B, poles_in, rank_b)) return *refusal;
  const MatrixXd U0 = U.leftCols(m);
  const MatrixXd U1 = U.rightCols(n - m);

  // The poles in one canonical order, so that the gain does not depend on the order given.
  const std::optional<CanonicalPoles> sorted = Canonicalize(poles_in);
  if (!sorted) {
    return Refuse(PlacementStatus::kUnpairedComplexPole,
                  "a complex pole has no exact conjugate partner (poles with an imaginary part "
                  "below 1e-10 relative must be given as real)",
                  poles_in);
  }
  const CanonicalPoles& canonical = *sorted;
  const VectorXcd& poles = canonical.poles;

  // Closed-loop eigenvectors in real form: any basis when B is square (one solution:
  // K = B^-1 (A - M)), else KNV's sweeps in the admissible subspaces.
  PlacementResult r;
  r.requested = poles_in;
  const MatrixXd Xr =
      m == n
          ? MatrixXd::Identity(n, n)
          : RealForm(SweepEigenvectors(A, U1, poles, canonical.pair_of, m, options, &r.iterations),
                     canonical.pair_of);
  const MatrixXd Lr = RealBlockDiagonal(poles, canonical.pair_of);

  // The closed loop M = Xr Lr Xr^-1, then K = Z^-1 U0' (A - M).
  const Eigen::PartialPivLU<MatrixXd> lu(Xr.transpose());
  if (!Xr.allFinite() || !(lu.rcond() > 1e3 * std::numeric_limits<double>::epsilon())) {
    return Refuse(
        PlacementStatus::kFailed,
        fmt::format("closed-loop eigenvectors are linearly dependent (rcond {:.2g})", lu.rcond()),
        poles_in);
  }
  const MatrixXd M = lu.solve((Xr * Lr).transpose()).transpose();  // M Xr = Xr Lr
  r.K = Z.triangularView<Eigen::Upper>().solve(U0.transpose() * (A - M));
  if (!r.K.allFinite()) {
    return Refuse(PlacementStatus::kFailed, "the gain has non-finite entries", poles_in);
  }
  const Eigen::JacobiSVD<MatrixXd> svd(Xr);
  r.eigenvector_condition =
      svd.singularValues()(0) / svd.singularValues()(svd.singularValues().size() - 1);
  Finish(A, B, options, &r);
  return r;
}

PlacementResult Ackermann(const Eigen::Ref<const MatrixXd>& A_in,
                          const Eigen::Ref<const MatrixXd>& B_in,
                          const Eigen::Ref<const VectorXcd>& poles) {
  CheckShapes(A_in, B_in, poles);
  if (B_in.cols() != 1) {
    throw std::invalid_argument(
        fmt::format("Ackermann's formula needs a single input (B has {} columns)", B_in.cols()));
  }
  const MatrixXd A = A_in, B = B_in;
  if (auto refusal = CheckRequest(A, B, poles, 1)) return *refusal;
  const auto n = A.rows();
  // phi(A) = prod (A - p_i I); real because the poles come in conjugate pairs.
  MatrixXcd phi = MatrixXcd::Identity(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    phi = phi * (A.cast<cplx>() - poles(i) * MatrixXcd::Identity(n, n));
  }
  const MatrixXd Pc = linear::ControllabilityMatrix(A, B);
  const Eigen::VectorXd w = Pc.transpose().partialPivLu().solve(Eigen::VectorXd::Unit(n, n - 1));
  PlacementResult r;
  r.requested = poles;
  r.K = w.transpose() * phi.real();
  Finish(A, B, PlacementOptions{}, &r);
  return r;
}

}  // namespace armctl::control
