#include "armctl/control/pole_placement.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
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

// Fills in achieved poles, errors and warnings; the status becomes success.
void Finish(const MatrixXd& A, const MatrixXd& B, const PlacementOptions& options,
            PlacementResult* r) {
  r->achieved = MatchPoles(r->requested, (A - B * r->K).eigenvalues());
  r->max_relative_error = 0.0;
  for (Eigen::Index i = 0; i < r->requested.size(); ++i) {
    const double err =
        std::abs(r->achieved(i) - r->requested(i)) / std::max(1.0, std::abs(r->requested(i)));
    r->max_relative_error = std::max(r->max_relative_error, err);
    if (err > options.warn_relative_error) {
      r->warnings.push_back(fmt::format(
          "pole {} placed at {}, more than {:.0f}% away", linear::FormatComplex(r->requested(i)),
          linear::FormatComplex(r->achieved(i)), 100.0 * options.warn_relative_error));
    }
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
  const VectorXcd poles = poles_in;
  const auto n = A.rows();
  const int m = static_cast<int>(B.cols());

  // B = U [Z; 0]: U0 spans range(B), U1 its orthogonal complement.
  const Eigen::HouseholderQR<MatrixXd> qr_b(B);
  const MatrixXd U = qr_b.householderQ();
  const MatrixXd Z = qr_b.matrixQR().topRows(m).triangularView<Eigen::Upper>();
  const int rank_b = linear::NumericalRank(B).rank;
  if (rank_b < m) {
    return Refuse(PlacementStatus::kRankDeficientB,
                  fmt::format("B must have full column rank (rank {} of {})", rank_b, m), poles);
  }
  if (auto refusal = CheckRequest(A, B, poles, rank_b)) return *refusal;
  const MatrixXd U0 = U.leftCols(m);
  const MatrixXd U1 = U.rightCols(n - m);

  // Pole j's partner: its conjugate (the next unused one), or itself when real. Each complex
  // pair is handled through its first member; the second stays the conjugate.
  std::vector<Eigen::Index> partner(static_cast<size_t>(n), -1);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (partner[static_cast<size_t>(j)] >= 0) continue;
    partner[static_cast<size_t>(j)] = j;
    if (poles(j).imag() == 0.0) continue;
    for (Eigen::Index k = j + 1; k < n; ++k) {
      if (partner[static_cast<size_t>(k)] < 0 && SamePole(std::conj(poles(j)), poles(k))) {
        partner[static_cast<size_t>(j)] = k;
        partner[static_cast<size_t>(k)] = j;
        break;
      }
    }
  }
  auto leads = [&](Eigen::Index j) { return partner[static_cast<size_t>(j)] >= j; };

  // Admissible subspaces, and a first eigenvector per pole: repeated poles start from
  // different basis vectors of their (common) subspace.
  std::vector<MatrixXcd> S(static_cast<size_t>(n));
  MatrixXcd X(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (!leads(j)) continue;
    S[static_cast<size_t>(j)] = AdmissibleSubspace(A, U1, poles(j), m);
    int earlier = 0;
    for (Eigen::Index k = 0; k < j; ++k) earlier += SamePole(poles(k), poles(j));
    X.col(j) = S[static_cast<size_t>(j)].col(earlier % m);
    if (partner[static_cast<size_t>(j)] != j)
      X.col(partner[static_cast<size_t>(j)]) = X.col(j).conjugate();
  }

  // KNV method 0: replace each eigenvector by the projection onto S_j of the direction
  // orthogonal to all the others, until |det X| stops growing.
  PlacementResult r;
  r.requested = poles;
  double det = std::abs(X.determinant());
  for (r.iterations = 0; r.iterations < options.max_iterations;) {
    ++r.iterations;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (!leads(j) || m == 0) continue;
      MatrixXcd others(n, n - 1);
      others << X.leftCols(j), X.rightCols(n - j - 1);
      const Eigen::HouseholderQR<MatrixXcd> qr(others);
      const Eigen::VectorXcd y = MatrixXcd(qr.householderQ()).col(n - 1);
      const MatrixXcd& Sj = S[static_cast<size_t>(j)];
      Eigen::VectorXcd coeff = Sj.adjoint() * y;
      if (poles(j).imag() == 0.0) coeff = coeff.real().cast<cplx>();  // keep x_j real
      const Eigen::VectorXcd x = Sj * coeff;
      if (x.norm() < 1e-12) continue;
      X.col(j) = x / x.norm();
      if (partner[static_cast<size_t>(j)] != j)
        X.col(partner[static_cast<size_t>(j)]) = X.col(j).conjugate();
    }
    const double new_det = std::abs(X.determinant());
    const bool converged = new_det - det <= options.tolerance * std::max(new_det, 1e-300);
    det = new_det;
    if (converged) break;
  }

  // Real form: a pair lambda = a + ib with x = u + iv gives columns (u, v) and the block
  // [[a, b], [-b, a]]; then the closed loop M = X Lambda X^-1 and K = Z^-1 U0' (A - M).
  MatrixXd Xr(n, n), Lr = MatrixXd::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index k = partner[static_cast<size_t>(j)];
    if (k == j) {
      Xr.col(j) = X.col(j).real();
      Lr(j, j) = poles(j).real();
    } else if (k > j) {
      const double a = poles(j).real(), b = poles(j).imag();
      Xr.col(j) = X.col(j).real();
      Xr.col(k) = X.col(j).imag();
      Lr(j, j) = a;
      Lr(j, k) = b;
      Lr(k, j) = -b;
      Lr(k, k) = a;
    }
  }
  const Eigen::PartialPivLU<MatrixXd> lu(Xr.transpose());
  if (!(lu.rcond() > 1e3 * std::numeric_limits<double>::epsilon())) {
    return Refuse(
        PlacementStatus::kFailed,
        fmt::format("closed-loop eigenvectors are linearly dependent (rcond {:.2g})", lu.rcond()),
        poles);
  }
  const MatrixXd M = lu.solve((Xr * Lr).transpose()).transpose();  // M Xr = Xr Lr
  r.K = Z.triangularView<Eigen::Upper>().solve(U0.transpose() * (A - M));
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
