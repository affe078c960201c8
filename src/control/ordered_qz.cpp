#include "ordered_qz.hpp"

#include <lapacke.h>

#include <limits>
#include <mutex>

#include "armctl/platform/blas_lock.hpp"
#include "armctl/platform/shared_library.hpp"

namespace armctl::control::internal {

namespace {

// The LAPACKE routines armctl uses, from LAPACKE opened on first use.
struct Lapacke {
  decltype(&LAPACKE_dgees) dgees;
  decltype(&LAPACKE_dggev) dggev;
  decltype(&LAPACKE_dgges) dgges;
  decltype(&LAPACKE_dgebal) dgebal;
  decltype(&LAPACKE_dtrsyl) dtrsyl;
};

const Lapacke& LoadLapacke() {
  static const Lapacke api = [] {
    const platform::SharedLibrary lib(ARMCTL_LAPACKE_SONAME);
    return Lapacke{
        ARMCTL_LIBRARY_SYMBOL(lib, LAPACKE_dgees), ARMCTL_LIBRARY_SYMBOL(lib, LAPACKE_dggev),
        ARMCTL_LIBRARY_SYMBOL(lib, LAPACKE_dgges), ARMCTL_LIBRARY_SYMBOL(lib, LAPACKE_dgebal),
        ARMCTL_LIBRARY_SYMBOL(lib, LAPACKE_dtrsyl)};
  }();
  return api;
}

// A LAPACKE routine called under the process's BLAS lock (platform/blas_lock.hpp: the serial
// OpenBLAS below it is not safe for two threads at once).
template <typename Routine, typename... Args>
lapack_int Locked(Routine routine, Args... args) {
  const std::lock_guard lock(platform::BlasMutex());
  return routine(args...);
}

lapack_logical InLeftHalfPlane(const double* alphar, const double* /*alphai*/, const double* beta) {
  // beta >= 0 in dgges, so Re(alpha / beta) < 0 <=> alphar < 0 for finite eigenvalues.
  return *beta > 0.0 && *alphar < 0.0;
}

lapack_logical InUnitDisk(const double* alphar, const double* alphai, const double* beta) {
  return (*alphar) * (*alphar) + (*alphai) * (*alphai) < (*beta) * (*beta);
}

lapack_logical LeftHalfPlane2(const double* wr, const double* /*wi*/) { return *wr < 0.0; }

lapack_logical UnitDisk2(const double* wr, const double* wi) {
  return (*wr) * (*wr) + (*wi) * (*wi) < 1.0;
}

}  // namespace

OrderedQzResult OrderedSchur(Eigen::MatrixXd H, EigenvalueRegion region) {
  const lapack_int n = static_cast<lapack_int>(H.rows());
  OrderedQzResult r;
  r.Z.resize(n, n);
  Eigen::VectorXd wr(n), wi(n);
  lapack_int sdim = 0;
  r.info = Locked(LoadLapacke().dgees, LAPACK_COL_MAJOR, 'V', 'S',
                  region == EigenvalueRegion::kOpenLeftHalfPlane ? LeftHalfPlane2 : UnitDisk2, n,
                  H.data(), n, &sdim, wr.data(), wi.data(), r.Z.data(), n);
  r.selected = static_cast<int>(sdim);
  r.eigenvalues.resize(n);
  for (lapack_int i = 0; i < n; ++i) r.eigenvalues(i) = {wr(i), wi(i)};
  return r;
}

OrderedQzResult OrderedQz(Eigen::MatrixXd H, Eigen::MatrixXd J, EigenvalueRegion region) {
  const lapack_int n = static_cast<lapack_int>(H.rows());
  OrderedQzResult r;
  r.Z.resize(n, n);
  Eigen::MatrixXd Q(n, n);
  Eigen::VectorXd alphar(n), alphai(n), beta(n);
  lapack_int sdim = 0;
  r.info = Locked(LoadLapacke().dgges, LAPACK_COL_MAJOR, 'N', 'V', 'S',
                  region == EigenvalueRegion::kOpenLeftHalfPlane ? InLeftHalfPlane : InUnitDisk, n,
                  H.data(), n, J.data(), n, &sdim, alphar.data(), alphai.data(), beta.data(),
                  Q.data(), n, r.Z.data(), n);
  r.selected = static_cast<int>(sdim);
  r.eigenvalues.resize(n);
  for (lapack_int i = 0; i < n; ++i) {
    r.eigenvalues(i) = beta(i) != 0.0
                           ? std::complex<double>(alphar(i), alphai(i)) / beta(i)
                           : std::complex<double>(std::numeric_limits<double>::infinity(), 0.0);
  }
  return r;
}

namespace {

// Column j of a dggev eigenvector matrix as a complex vector: real (imag == 0), or the pair
// stored as (re, im) in columns (j, j + 1) for the eigenvalue with positive imaginary part and
// its conjugate for the next.
Eigen::VectorXcd EigenvectorOf(const Eigen::MatrixXd& V, const Eigen::VectorXd& alphai,
                               Eigen::Index j) {
  if (alphai(j) == 0.0) return V.col(j).cast<std::complex<double>>();
  const bool first = alphai(j) > 0.0;
  const Eigen::Index re = first ? j : j - 1;
  Eigen::VectorXcd v(V.rows());
  v.real() = V.col(re);
  v.imag() = first ? Eigen::VectorXd(V.col(re + 1)) : Eigen::VectorXd(-V.col(re + 1));
  return v;
}

}  // namespace

EigenvalueBounds PencilEigenvalueBounds(Eigen::MatrixXd H, Eigen::MatrixXd J) {
  const lapack_int n = static_cast<lapack_int>(H.rows());
  if (J.size() == 0) J = Eigen::MatrixXd::Identity(n, n);
  const double h_norm = H.norm(), j_norm = J.norm();
  const Eigen::MatrixXd J0 = J;
  Eigen::VectorXd alphar(n), alphai(n), beta(n);
  Eigen::MatrixXd VL(n, n), VR(n, n);
  EigenvalueBounds b;
  if (Locked(LoadLapacke().dggev, LAPACK_COL_MAJOR, 'V', 'V', n, H.data(), n, J.data(), n,
             alphar.data(), alphai.data(), beta.data(), VL.data(), n, VR.data(), n) != 0) {
    return b;
  }
  b.eigenvalues.resize(n);
  b.error_bounds.resize(n);
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  for (lapack_int i = 0; i < n; ++i) {
    const std::complex<double> lambda =
        beta(i) != 0.0 ? std::complex<double>(alphar(i), alphai(i)) / beta(i)
                       : std::complex<double>(std::numeric_limits<double>::infinity(), 0.0);
    const Eigen::VectorXcd x = EigenvectorOf(VR, alphai, i), y = EigenvectorOf(VL, alphai, i);
    const double denominator = std::abs(y.dot(J0.cast<std::complex<double>>() * x));
    b.eigenvalues(i) = lambda;
    b.error_bounds(i) = denominator > 0.0 ? kEps * (h_norm + std::abs(lambda) * j_norm) * x.norm() *
                                                y.norm() / denominator
                                          : std::numeric_limits<double>::infinity();
  }
  return b;
}

Eigen::VectorXcd Eigenvalues(Eigen::MatrixXd M) {
  const lapack_int n = static_cast<lapack_int>(M.rows());
  Eigen::VectorXd wr(n), wi(n);
  lapack_int sdim = 0;
  double unused = 0.0;
  Eigen::VectorXcd eig(n);
  if (Locked(LoadLapacke().dgees, LAPACK_COL_MAJOR, 'N', 'N', nullptr, n, M.data(), n, &sdim,
             wr.data(), wi.data(), &unused, 1) != 0) {
    eig.setConstant(std::numeric_limits<double>::quiet_NaN());
    return eig;
  }
  for (lapack_int i = 0; i < n; ++i) eig(i) = {wr(i), wi(i)};
  return eig;
}

bool SolveLyapunov(const Eigen::MatrixXd& F, const Eigen::MatrixXd& C, Eigen::MatrixXd* X) {
  // F = U T U' (unordered real Schur form), then T'Y + YT = U'CU, X = U Y U'.
  const lapack_int n = static_cast<lapack_int>(F.rows());
  Eigen::MatrixXd T = F, U(n, n);
  Eigen::VectorXd wr(n), wi(n);
  lapack_int sdim = 0;
  if (Locked(LoadLapacke().dgees, LAPACK_COL_MAJOR, 'V', 'N', nullptr, n, T.data(), n, &sdim,
             wr.data(), wi.data(), U.data(), n) != 0) {
    return false;
  }
  Eigen::MatrixXd Y = U.transpose() * C * U;
  double scale = 1.0;
  if (Locked(LoadLapacke().dtrsyl, LAPACK_COL_MAJOR, 'T', 'N', 1, n, n, T.data(), n, T.data(), n,
             Y.data(), n, &scale) != 0 ||
      !(scale > 0.0)) {
    return false;
  }
  *X = U * (Y / scale) * U.transpose();
  return X->allFinite();
}

Eigen::VectorXd BalancingScales(Eigen::MatrixXd M) {
  const lapack_int n = static_cast<lapack_int>(M.rows());
  Eigen::VectorXd scale(n);
  lapack_int ilo = 0, ihi = 0;
  if (Locked(LoadLapacke().dgebal, LAPACK_COL_MAJOR, 'S', n, M.data(), n, &ilo, &ihi,
             scale.data()) != 0) {
    return Eigen::VectorXd::Ones(n);
  }
  return scale;
}

}  // namespace armctl::control::internal
