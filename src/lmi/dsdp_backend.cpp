// DSDP 5.8 backend. DSDP solves  max b'y  s.t.  C - sum_i y_i A_i >= 0 (dual scaling), which
// is our LMI form with C = F0, A_i = -F_i, b = -c. The variable bound is DSDP's own box on y.
// DSDP keeps pointers to the index and value arrays until DSDPDestroy: they live in `storage`.

extern "C" {
#include <dsdp/dsdp5.h>
}

#include <fmt/format.h>

#include <algorithm>
#include <deque>
#include <mutex>
#include <vector>

#include "armctl/platform/blas_lock.hpp"
#include "armctl/platform/shared_library.hpp"
#include "sdp_data.hpp"

namespace armctl::lmi::internal {

namespace {

// The DSDP functions this backend calls, from DSDP opened on first use.
struct DsdpApi {
  decltype(&::DSDPCreate) DSDPCreate;
  decltype(&::DSDPCreateSDPCone) DSDPCreateSDPCone;
  decltype(&::DSDPDestroy) DSDPDestroy;
  decltype(&::DSDPGetIts) DSDPGetIts;
  decltype(&::DSDPGetR) DSDPGetR;
  decltype(&::DSDPGetSolutionType) DSDPGetSolutionType;
  decltype(&::DSDPGetY) DSDPGetY;
  decltype(&::DSDPSetConvergenceFlag) DSDPSetConvergenceFlag;
  decltype(&::DSDPSetDualObjective) DSDPSetDualObjective;
  decltype(&::DSDPSetGapTolerance) DSDPSetGapTolerance;
  decltype(&::DSDPSetMaxIts) DSDPSetMaxIts;
  decltype(&::DSDPSetMonitor) DSDPSetMonitor;
  decltype(&::DSDPSetR0) DSDPSetR0;
  decltype(&::DSDPSetStandardMonitor) DSDPSetStandardMonitor;
  decltype(&::DSDPSetY0) DSDPSetY0;
  decltype(&::DSDPSetYBounds) DSDPSetYBounds;
  decltype(&::DSDPSetup) DSDPSetup;
  decltype(&::DSDPSolve) DSDPSolve;
  decltype(&::DSDPStopReason) DSDPStopReason;
  decltype(&::SDPConeSetASparseVecMat) SDPConeSetASparseVecMat;
  decltype(&::SDPConeSetBlockSize) SDPConeSetBlockSize;
  decltype(&::SDPConeSetSparsity) SDPConeSetSparsity;
};

const DsdpApi& Dsdp() {
  static const DsdpApi api = [] {
    const platform::SharedLibrary lib(ARMCTL_DSDP_SONAME);
    return DsdpApi{ARMCTL_LIBRARY_SYMBOL(lib, DSDPCreate),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPCreateSDPCone),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPDestroy),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPGetIts),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPGetR),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPGetSolutionType),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPGetY),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPSetConvergenceFlag),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPSetDualObjective),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPSetGapTolerance),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPSetMaxIts),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPSetMonitor),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPSetR0),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPSetStandardMonitor),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPSetY0),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPSetYBounds),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPSetup),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPSolve),
                   ARMCTL_LIBRARY_SYMBOL(lib, DSDPStopReason),
                   ARMCTL_LIBRARY_SYMBOL(lib, SDPConeSetASparseVecMat),
                   ARMCTL_LIBRARY_SYMBOL(lib, SDPConeSetBlockSize),
                   ARMCTL_LIBRARY_SYMBOL(lib, SDPConeSetSparsity)};
  }();
  return api;
}

// A symmetric matrix in DSDP's packed lower-triangular form: (r, c), r >= c, at r (r+1)/2 + c.
struct PackedMatrix {
  std::vector<int> index;
  std::vector<double> value;
};

PackedMatrix Pack(const Eigen::MatrixXd& M, double sign) {
  PackedMatrix p;
  for (int r = 0; r < M.rows(); ++r) {
    for (int c = 0; c <= r; ++c) {
      if (M(r, c) != 0.0) {
        p.index.push_back(r * (r + 1) / 2 + c);
        p.value.push_back(sign * M(r, c));
      }
    }
  }
  return p;
}

const char* StopMeaning(DSDPTerminationReason reason) {
  switch (reason) {
    case DSDP_CONVERGED:
      return "converged";
    case DSDP_INFEASIBLE_START:
      return "infeasible start";
    case DSDP_SMALL_STEPS:
      return "short steps (numerical difficulties)";
    case DSDP_INDEFINITE_SCHUR_MATRIX:
      return "indefinite Schur matrix";
    case DSDP_MAX_IT:
      return "maximum iterations reached";
    case DSDP_NUMERICAL_ERROR:
      return "numerical error";
    case DSDP_UPPERBOUND:
      return "objective bound reached";
    case DSDP_USER_TERMINATION:
      return "terminated by the user";
    case CONTINUE_ITERATING:
      return "still iterating";
  }
  return "unknown";
}

// feasp's early exit, as a DSDP monitor (called once per iteration): the first y that
// `accept` takes ends the solve as a user termination. It reports each iteration's progress.
struct DsdpEarlyExit {
  const AcceptIterate* accept = nullptr;
  Eigen::VectorXd y;
  bool stopped = false;
  int iterations = 0;
};

int DsdpEarlyExitMonitor(DSDP dsdp, void* context) {
  auto* exit = static_cast<DsdpEarlyExit*>(context);
  ReportSolveProgress(static_cast<int>(exit->y.size()), ++exit->iterations);
  if (exit->accept == nullptr || exit->stopped ||
      Dsdp().DSDPGetY(dsdp, exit->y.data(), static_cast<int>(exit->y.size())) != 0) {
    return 0;
  }
  if ((*exit->accept)(exit->y)) {
    exit->stopped = true;
    Dsdp().DSDPSetConvergenceFlag(dsdp, DSDP_USER_TERMINATION);
  }
  return 0;
}

}  // namespace

SdpSolution SolveWithDsdp(const SdpData& data, int max_iterations, bool verbose,
                          const AcceptIterate& accept) {
  // DSDP's BLAS is the serial OpenBLAS: one solve at a time (platform/blas_lock.hpp).
  const std::lock_guard lock(platform::BlasMutex());
  SdpSolution sol;
  const int m = data.num_vars;
  const int nblocks = static_cast<int>(data.blocks.size());
  DSDP dsdp = nullptr;
  SDPCone cone = nullptr;
  std::deque<PackedMatrix> storage;  // stable addresses
  int info = Dsdp().DSDPCreate(m, &dsdp);
  if (info == 0) info = Dsdp().DSDPCreateSDPCone(dsdp, nblocks, &cone);
  for (int j = 0; j < nblocks && info == 0; ++j) {
    const SdpBlock& b = data.blocks[static_cast<size_t>(j)];
    info = Dsdp().SDPConeSetBlockSize(cone, j, b.size);
    if (info == 0) info = Dsdp().SDPConeSetSparsity(cone, j, static_cast<int>(b.F.size()) + 1);
    if (info == 0 && b.F0.cwiseAbs().maxCoeff() > 0.0) {
      PackedMatrix& p = storage.emplace_back(Pack(b.F0, 1.0));
      info = Dsdp().SDPConeSetASparseVecMat(cone, j, 0, b.size, 1.0, 0, p.index.data(),
                                            p.value.data(), static_cast<int>(p.index.size()));
    }
    for (const auto& [var, coeff] : b.F) {
      if (info != 0) break;
      PackedMatrix& p = storage.emplace_back(Pack(coeff, -1.0));
      if (p.index.empty()) continue;
      info = Dsdp().SDPConeSetASparseVecMat(cone, j, var + 1, b.size, 1.0, 0, p.index.data(),
                                            p.value.data(), static_cast<int>(p.index.size()));
    }
  }
  for (int i = 0; i < m && info == 0; ++i)
    info = Dsdp().DSDPSetDualObjective(dsdp, i + 1, -data.c(i));
  if (info == 0) info = Dsdp().DSDPSetYBounds(dsdp, -data.bound, data.bound);
  if (info == 0) info = Dsdp().DSDPSetMaxIts(dsdp, max_iterations);
  if (info == 0) info = Dsdp().DSDPSetGapTolerance(dsdp, 1e-8);
  if (info == 0 && verbose) info = Dsdp().DSDPSetStandardMonitor(dsdp, 1);
  // The centred start is dual feasible, so no infeasibility penalty (r0 = 0). On the 32-rule
  // PDC problem: 46 iterations with it, 72 with DSDP's default r0, 100+ from DSDP's own start.
  const bool warm_start = data.HasUsableStart();
  for (int i = 0; i < m && info == 0 && warm_start; ++i) {
    info = Dsdp().DSDPSetY0(dsdp, i + 1, data.start_y(i));
  }
  if (info == 0 && warm_start) info = Dsdp().DSDPSetR0(dsdp, 0.0);
  // The monitor: feasp's early exit, and the progress of the solve.
  DsdpEarlyExit early_exit{accept ? &accept : nullptr, Eigen::VectorXd::Zero(m), false, 0};
  if (info == 0) info = Dsdp().DSDPSetMonitor(dsdp, DsdpEarlyExitMonitor, &early_exit);
  if (info == 0) info = Dsdp().DSDPSetup(dsdp);
  if (info == 0) info = Dsdp().DSDPSolve(dsdp);
  if (info != 0) {
    sol.outcome = SdpOutcome::kFailed;
    sol.message = fmt::format("DSDP error code {}", info);
    if (dsdp != nullptr) Dsdp().DSDPDestroy(dsdp);
    return sol;
  }
  DSDPTerminationReason reason = CONTINUE_ITERATING;
  DSDPSolutionType type = DSDP_PDUNKNOWN;
  Dsdp().DSDPStopReason(dsdp, &reason);
  Dsdp().DSDPGetSolutionType(dsdp, &type);
  sol.y.resize(m);
  Dsdp().DSDPGetY(dsdp, sol.y.data(), m);
  Dsdp().DSDPGetIts(dsdp, &sol.iterations);
  // DSDP starts infeasible and carries a penalty variable r (C - A'y + r I >= 0); the LMIs
  // hold only when r has been driven to 0.
  double r = 0.0;
  Dsdp().DSDPGetR(dsdp, &r);
  Dsdp().DSDPDestroy(dsdp);

  sol.message =
      fmt::format("DSDP stop reason {} ({}), solution type {}, r = {:.3g}",
                  static_cast<int>(reason), StopMeaning(reason), static_cast<int>(type), r);
  if (warm_start) sol.message += " (centred start)";
  sol.stopped_early = early_exit.stopped;
  if (sol.stopped_early) {
    sol.y = early_exit.y;
    sol.outcome = SdpOutcome::kSolved;
    sol.message += " (stopped early: the iterate is certified)";
  } else if (type == DSDP_INFEASIBLE || r > 1e-8) {
    sol.outcome = SdpOutcome::kInfeasible;
  } else if (type == DSDP_UNBOUNDED) {
    sol.outcome = SdpOutcome::kUnbounded;
  } else if (reason == DSDP_CONVERGED) {
    sol.outcome = SdpOutcome::kSolved;
  } else if (reason == DSDP_MAX_IT) {
    sol.outcome = SdpOutcome::kIterationLimit;
  } else if (reason == DSDP_SMALL_STEPS || reason == DSDP_UPPERBOUND) {
    sol.outcome = SdpOutcome::kReducedAccuracy;
  } else {
    sol.outcome = SdpOutcome::kFailed;
  }
  return sol;
}

}  // namespace armctl::lmi::internal
