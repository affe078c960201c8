#include "ordered_qz.hpp"

#include <lapacke.h>

#include <limits>

#include "armctl/platform/shared_library.hpp"

namespace armctl::control::internal {

namespace {

// The three LAPACKE routines armctl uses, from LAPACKE opened on first use.
struct Lapacke {
  decltype(&LAPACKE_dgees) dgees;
  decltype(&LAPACKE_dgges) dgges;
  decltype(&LAPACKE_dgebal) dgebal;
};

const Lapacke& LoadLapacke() {
  static const Lapacke api = [] {
    const platform::SharedLibrary lib(ARMCTL_LAPACKE_SONAME);
    return Lapacke{ARMCTL_LIBRARY_SYMBOL(lib, LAPACKE_dgees),
                   ARMCTL_LIBRARY_SYMBOL(lib, LAPACKE_dgges),
                   ARMCTL_LIBRARY_SYMBOL(lib, LAPACKE_dgebal)};
  }();
  return api;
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
  r.info = LoadLapacke().dgees(
      LAPACK_COL_MAJOR, 'V', 'S',
      region == EigenvalueRegion::kOpenLeftHalfPlane ? LeftHalfPlane2 : UnitDisk2, n, H.data(), n,
      &sdim, wr.data(), wi.data(), r.Z.data(), n);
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
  r.info = LoadLapacke().dgges(
      LAPACK_COL_MAJOR, 'N', 'V', 'S',
      region == EigenvalueRegion::kOpenLeftHalfPlane ? InLeftHalfPlane : InUnitDisk, n, H.data(), n,
      J.data(), n, &sdim, alphar.data(), alphai.data(), beta.data(), Q.data(), n, r.Z.data(), n);
  r.selected = static_cast<int>(sdim);
  r.eigenvalues.resize(n);
  for (lapack_int i = 0; i < n; ++i) {
    r.eigenvalues(i) = beta(i) != 0.0
                           ? std::complex<double>(alphar(i), alphai(i)) / beta(i)
                           : std::complex<double>(std::numeric_limits<double>::infinity(), 0.0);
  }
  return r;
}

Eigen::VectorXd BalancingScales(Eigen::MatrixXd M) {
  const lapack_int n = static_cast<lapack_int>(M.rows());
  Eigen::VectorXd scale(n);
  lapack_int ilo = 0, ihi = 0;
  if (LoadLapacke().dgebal(LAPACK_COL_MAJOR, 'S', n, M.data(), n, &ilo, &ihi, scale.data()) != 0) {
    return Eigen::VectorXd::Ones(n);
  }
  return scale;
}

}  // namespace armctl::control::internal
