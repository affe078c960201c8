// CSDP 6.2 backend. CSDP solves  max tr(C X) s.t. tr(A_i X) = a_i, X >= 0  and its dual
//   min a'y  s.t.  sum_i y_i A_i - C = Z >= 0,
// which is our LMI form with A_i = F_i, C = -F0, a = c. The variable bound is one diagonal
// block of size 2N, scaled to O(1) data: 1 - y_i / bound >= 0 and 1 + y_i / bound >= 0.
// (Written unscaled, bound - y_i >= 0, its 1e6 entries set the scale of CSDP's relative
// tolerances, and solutions then violated the other LMIs by 1e-3: measured.)
//
// With a start y0 (SdpData::start_y), Z = F(y0) and X = mu Z^-1: a point on the central path
// that is dual feasible, so CSDP spends no iterations reaching dual feasibility (on the 32-rule
// PDC problem: 4 iterations instead of 19). CSDP's perturbation of C is then off: it moves the
// dual off feasibility and CSDP refuses every step ("stuck at the edge of dual feasibility",
// measured).
//
// sdp() is called directly (not easy_sdp()) so the print level is ours (easy_sdp reads it from
// a param.csdp file in the working directory and prints to stdout), the parameters are fixed
// here rather than read from that file, and the constraint cross-links are built in linear
// time.

extern "C" {
#include <csdp/declarations.h>
}

#include <fmt/format.h>

#include <cstdlib>
#include <mutex>
#include <new>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/platform/blas_lock.hpp"
#include "armctl/platform/shared_library.hpp"
#include "sdp_data.hpp"

namespace armctl::lmi::internal {

namespace {

// The CSDP functions this backend calls, from CSDP opened on first use.
struct CsdpApi {
  decltype(&::alloc_mat) alloc_mat;
  decltype(&::alloc_mat_packed) alloc_mat_packed;
  decltype(&::free_mat) free_mat;
  decltype(&::free_mat_packed) free_mat_packed;
  decltype(&::free_prob) free_prob;
  decltype(&::initsoln) initsoln;
  decltype(&::makefill) makefill;
  decltype(&::sdp) sdp;
  decltype(&::sort_entries) sort_entries;
};

const CsdpApi& Csdp() {
  static const CsdpApi api = [] {
    // CSDP calls user_exit by name (below): ours must be what its lookup finds.
    platform::RequireGlobalDefinition("user_exit", reinterpret_cast<void*>(&::user_exit));
    const platform::SharedLibrary lib(ARMCTL_CSDP_SONAME);
    return CsdpApi{
        ARMCTL_LIBRARY_SYMBOL(lib, alloc_mat),   ARMCTL_LIBRARY_SYMBOL(lib, alloc_mat_packed),
        ARMCTL_LIBRARY_SYMBOL(lib, free_mat),    ARMCTL_LIBRARY_SYMBOL(lib, free_mat_packed),
        ARMCTL_LIBRARY_SYMBOL(lib, free_prob),   ARMCTL_LIBRARY_SYMBOL(lib, initsoln),
        ARMCTL_LIBRARY_SYMBOL(lib, makefill),    ARMCTL_LIBRARY_SYMBOL(lib, sdp),
        ARMCTL_LIBRARY_SYMBOL(lib, sort_entries)};
  }();
  return api;
}

// The early-exit test of the solve running on this thread (CSDP calls user_exit below).
struct CsdpEarlyExit {
  const AcceptIterate* accept = nullptr;
  int k = 0;
  int iterations = 0;
  bool stopped = false;
};
thread_local CsdpEarlyExit t_early_exit;

template <typename T>
T* Allocate(size_t count) {
  // T is also a pointer type (CSDP's arrays of sparse blocks): its size is the one meant.
  void* p =
      std::malloc(sizeof(T) * (count == 0 ? 1 : count));  // NOLINT(bugprone-sizeof-expression)
  if (p == nullptr) throw std::bad_alloc();
  return static_cast<T*>(p);
}

const char* CsdpMeaning(int code) {
  switch (code) {
    case 0:
      return "solved";
    case 1:
      return "primal infeasible (the LMI problem is unbounded)";
    case 2:
      return "dual infeasible (the LMIs are infeasible)";
    case 3:
      return "solved to reduced accuracy";
    case 4:
      return "maximum iterations reached";
    case 5:
      return "stuck at the edge of primal feasibility";
    case 6:
      return "stuck at the edge of dual feasibility";
    case 7:
      return "lack of progress";
    case 8:
      return "X, Z or O singular";
    case 9:
      return "NaN or Inf detected";
    default:
      return "unknown return code";
  }
}

// CSDP's default parameters (its User's Guide), set explicitly; see above for perturbobj.
paramstruc Parameters(int max_iterations, bool warm_start) {
  paramstruc p;
  p.axtol = 1e-8;
  p.atytol = 1e-8;
  p.objtol = 1e-8;
  p.pinftol = 1e8;
  p.dinftol = 1e8;
  p.maxiter = max_iterations;
  p.minstepfrac = 0.90;
  p.maxstepfrac = 0.97;
  p.minstepp = 1e-8;
  p.minstepd = 1e-8;
  p.usexzgap = 1;
  p.tweakgap = 0;
  p.affine = 0;
  p.perturbobj = warm_start ? 0 : 1;
  p.fastmode = 1;  // 7% faster on the PDC problem; every answer is re-checked anyway
  return p;
}

// Overwrites initsoln's point: y = y0, Z = F(y0) per block (1 -+ y0_i / bound on the bound
// block), X = mu Z^-1.
void SetCentredStart(const SdpData& data, double* y, blockmatrix* X, blockmatrix* Z) {
  const int k = data.num_vars;
  for (int i = 1; i <= k; ++i) y[i] = data.start_y(i - 1);
  const int num_sdp = static_cast<int>(data.blocks.size());
  for (int j = 1; j <= num_sdp; ++j) {
    const SdpBlock& b = data.blocks[static_cast<size_t>(j - 1)];
    const Eigen::MatrixXd F = b.Evaluate(data.start_y);
    const Eigen::MatrixXd Xj =
        data.start_mu * F.llt().solve(Eigen::MatrixXd::Identity(b.size, b.size));
    for (int c = 0; c < b.size; ++c) {
      for (int r = 0; r < b.size; ++r) {
        Z->blocks[j].data.mat[c * b.size + r] = F(r, c);
        X->blocks[j].data.mat[c * b.size + r] = 0.5 * (Xj(r, c) + Xj(c, r));
      }
    }
  }
  const int bound_block = num_sdp + 1;
  for (int i = 1; i <= k; ++i) {
    const double lower = 1.0 - data.start_y(i - 1) / data.bound;
    const double upper = 1.0 + data.start_y(i - 1) / data.bound;
    Z->blocks[bound_block].data.vec[i] = lower;
    Z->blocks[bound_block].data.vec[k + i] = upper;
    X->blocks[bound_block].data.vec[i] = data.start_mu / lower;
    X->blocks[bound_block].data.vec[k + i] = data.start_mu / upper;
  }
}

// C: -F0 per SDP block, then -1 on the diagonal bound block (1-based blocks, Fortran storage).
blockmatrix ObjectiveMatrix(const SdpData& data) {
  const int k = data.num_vars;
  const int num_sdp = static_cast<int>(data.blocks.size());
  const int nblocks = num_sdp + 1;
  blockmatrix C;
  C.nblocks = nblocks;
  C.blocks = Allocate<blockrec>(static_cast<size_t>(nblocks) + 1);
  for (int j = 1; j <= num_sdp; ++j) {
    const SdpBlock& b = data.blocks[static_cast<size_t>(j - 1)];
    C.blocks[j].blockcategory = MATRIX;
    C.blocks[j].blocksize = b.size;
    C.blocks[j].data.mat =
        Allocate<double>(static_cast<size_t>(b.size) * static_cast<size_t>(b.size));
    for (int c = 0; c < b.size; ++c) {
      for (int r = 0; r < b.size; ++r) C.blocks[j].data.mat[c * b.size + r] = -b.F0(r, c);
    }
  }
  C.blocks[nblocks].blockcategory = DIAG;
  C.blocks[nblocks].blocksize = 2 * k;
  C.blocks[nblocks].data.vec = Allocate<double>(static_cast<size_t>(2 * k) + 1);
  for (int i = 1; i <= 2 * k; ++i) C.blocks[nblocks].data.vec[i] = -1.0;
  return C;
}

// The constraint matrices A_i: one sparse block per (variable, block) with a nonzero
// coefficient (upper triangle, 1-based), listed by variable and cross-linked by block in
// increasing variable order (in linear time: easy_sdp's loop is quadratic). *byblocks receives
// the heads of the by-block lists.
constraintmatrix* ConstraintMatrices(const SdpData& data, sparseblock*** byblocks_out) {
  const int k = data.num_vars;
  const int num_sdp = static_cast<int>(data.blocks.size());
  const int nblocks = num_sdp + 1;
  constraintmatrix* constraints = Allocate<constraintmatrix>(static_cast<size_t>(k) + 1);
  std::vector<sparseblock*> tail(static_cast<size_t>(k) + 1, nullptr);
  std::vector<sparseblock*> last_in_block(static_cast<size_t>(nblocks) + 1, nullptr);
  sparseblock** byblocks = Allocate<sparseblock*>(static_cast<size_t>(nblocks) + 1);
  for (int j = 0; j <= nblocks; ++j) byblocks[j] = nullptr;
  for (int i = 0; i <= k; ++i) constraints[i].blocks = nullptr;
  const auto append = [&](int var, int block, int size,
                          std::vector<std::tuple<int, int, double>>&& entries) {
    auto* sb = Allocate<sparseblock>(1);
    const int nnz = static_cast<int>(entries.size());
    sb->next = nullptr;
    sb->nextbyblock = nullptr;
    sb->entries = Allocate<double>(static_cast<size_t>(nnz) + 1);
    sb->iindices = Allocate<int>(static_cast<size_t>(nnz) + 1);
    sb->jindices = Allocate<int>(static_cast<size_t>(nnz) + 1);
    for (int e = 0; e < nnz; ++e) {
      sb->iindices[e + 1] = std::get<0>(entries[static_cast<size_t>(e)]);
      sb->jindices[e + 1] = std::get<1>(entries[static_cast<size_t>(e)]);
      sb->entries[e + 1] = std::get<2>(entries[static_cast<size_t>(e)]);
    }
    sb->numentries = nnz;
    sb->blocknum = block;
    sb->blocksize = size;
    sb->constraintnum = var;
    // CSDP's own rule, in short: with many constraints, blocks of more than 5 entries are
    // faster in dense form (diagonal blocks are always sparse).
    sb->issparse = block == nblocks || nnz <= 5 ? 1 : 0;
    if (tail[static_cast<size_t>(var)] == nullptr) {
      constraints[var].blocks = sb;
    } else {
      tail[static_cast<size_t>(var)]->next = sb;
    }
    tail[static_cast<size_t>(var)] = sb;
    if (last_in_block[static_cast<size_t>(block)] == nullptr) {
      byblocks[block] = sb;
    } else {
      last_in_block[static_cast<size_t>(block)]->nextbyblock = sb;
    }
    last_in_block[static_cast<size_t>(block)] = sb;
  };
  // Per variable, its coefficient blocks in increasing block order: gather by variable first.
  std::vector<std::vector<std::pair<int, const Eigen::MatrixXd*>>> by_var(static_cast<size_t>(k));
  for (int j = 0; j < num_sdp; ++j) {
    for (const auto& [var, coeff] : data.blocks[static_cast<size_t>(j)].F) {
      by_var[static_cast<size_t>(var)].push_back({j + 1, &coeff});
    }
  }
  for (int i = 0; i < k; ++i) {
    for (const auto& [block, coeff] : by_var[static_cast<size_t>(i)]) {
      const int size = data.blocks[static_cast<size_t>(block - 1)].size;
      std::vector<std::tuple<int, int, double>> entries;
      for (int c = 0; c < size; ++c) {
        for (int r = 0; r <= c; ++r) {
          if ((*coeff)(r, c) != 0.0) entries.emplace_back(r + 1, c + 1, (*coeff)(r, c));
        }
      }
      if (!entries.empty()) append(i + 1, block, size, std::move(entries));
    }
    const double inv = 1.0 / data.bound;
    append(i + 1, nblocks, 2 * k, {{i + 1, i + 1, -inv}, {k + i + 1, k + i + 1, inv}});
  }
  *byblocks_out = byblocks;
  return constraints;
}

// The working storage sdp() expects, allocated as easy_sdp does and freed with it.
struct Workspace {
  blockmatrix work1, work2, work3, bestx, bestz, cholxinv, cholzinv, Zi, dZ, dX;
  std::vector<double*> workvecs;  // 8 + diagO
  double *besty, *rhs, *dy, *dy1, *Fp, *O;
  constraintmatrix fill;

  Workspace(const blockmatrix& C, constraintmatrix* constraints, int n, int k) {
    Csdp().alloc_mat(C, &work1);
    Csdp().alloc_mat(C, &work2);
    Csdp().alloc_mat(C, &work3);
    Csdp().alloc_mat_packed(C, &bestx);
    Csdp().alloc_mat_packed(C, &bestz);
    Csdp().alloc_mat_packed(C, &cholxinv);
    Csdp().alloc_mat_packed(C, &cholzinv);
    Csdp().alloc_mat(C, &Zi);
    Csdp().alloc_mat(C, &dZ);
    Csdp().alloc_mat(C, &dX);
    const size_t nk = static_cast<size_t>(std::max(n, k)) + 1;
    for (int w = 0; w < 9; ++w) workvecs.push_back(Allocate<double>(nk));
    besty = Allocate<double>(static_cast<size_t>(k) + 1);
    rhs = Allocate<double>(static_cast<size_t>(k) + 1);
    dy = Allocate<double>(static_cast<size_t>(k) + 1);
    dy1 = Allocate<double>(static_cast<size_t>(k) + 1);
    Fp = Allocate<double>(static_cast<size_t>(k) + 1);
    const int ldam = k % 2 == 0 ? k + 1 : k;
    O = Allocate<double>(static_cast<size_t>(ldam) * static_cast<size_t>(ldam));
    Csdp().makefill(k, C, constraints, &fill, work1, 0);
    Csdp().sort_entries(k, C, constraints);
  }
  ~Workspace() {
    Csdp().free_mat(work1);
    Csdp().free_mat(work2);
    Csdp().free_mat(work3);
    Csdp().free_mat_packed(bestx);
    Csdp().free_mat_packed(bestz);
    Csdp().free_mat_packed(cholxinv);
    Csdp().free_mat_packed(cholzinv);
    Csdp().free_mat(Zi);
    Csdp().free_mat(dZ);
    Csdp().free_mat(dX);
    for (double* w : workvecs) std::free(w);
    for (double* v : {besty, rhs, dy, dy1, Fp, O}) std::free(v);
    for (sparseblock* p = fill.blocks; p != nullptr;) {
      sparseblock* next = p->next;
      std::free(p->entries);
      std::free(p->iindices);
      std::free(p->jindices);
      std::free(p);
      p = next;
    }
  }
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;
};

SdpOutcome OutcomeOf(int code) {
  switch (code) {
    case 0:
      return SdpOutcome::kSolved;
    case 3:
      return SdpOutcome::kReducedAccuracy;
    case 2:
      return SdpOutcome::kInfeasible;
    case 1:
      return SdpOutcome::kUnbounded;
    case 4:
      return SdpOutcome::kIterationLimit;
    default:
      return SdpOutcome::kFailed;
  }
}

}  // namespace

SdpSolution SolveWithCsdp(const SdpData& data, int max_iterations, bool verbose,
                          const AcceptIterate& accept) {
  // CSDP's BLAS is the serial OpenBLAS, not safe for two threads at once (concurrent solves
  // crashed inside op_o in a parallel sweep): every solve holds the process's BLAS lock.
  const std::lock_guard lock(platform::BlasMutex());
  const int k = data.num_vars;
  int n = 2 * k;  // the bound block
  for (const SdpBlock& b : data.blocks) n += b.size;

  // The problem in CSDP's form, a start (CSDP's, or the centred one), the working storage.
  blockmatrix C = ObjectiveMatrix(data);
  double* a = Allocate<double>(static_cast<size_t>(k) + 1);
  for (int i = 1; i <= k; ++i) a[i] = data.c(i - 1);
  sparseblock** byblocks = nullptr;
  constraintmatrix* constraints = ConstraintMatrices(data, &byblocks);
  const bool warm_start = data.HasUsableStart();
  blockmatrix X, Z;
  double* y = nullptr;
  Csdp().initsoln(n, k, C, a, constraints, &X, &y, &Z);
  if (warm_start) SetCentredStart(data, y, &X, &Z);
  int ret = 0;
  double pobj = 0.0, dobj = 0.0;
  {
    Workspace w(C, constraints, n, k);
    // The solve, with feasp's early exit through user_exit (below).
    t_early_exit = CsdpEarlyExit{accept ? &accept : nullptr, k, 0, false};
    ret = Csdp().sdp(n, k, C, a, 0.0, constraints, byblocks, w.fill, X, y, Z, w.cholxinv,
                     w.cholzinv, &pobj, &dobj, w.work1, w.work2, w.work3, w.workvecs[0],
                     w.workvecs[1], w.workvecs[2], w.workvecs[3], w.workvecs[4], w.workvecs[5],
                     w.workvecs[6], w.workvecs[7], w.workvecs[8], w.bestx, w.besty, w.bestz, w.Zi,
                     w.O, w.rhs, w.dZ, w.dX, w.dy, w.dy1, w.Fp, verbose ? 1 : 0,
                     Parameters(max_iterations, warm_start));
  }

  // The answer and what CSDP said of it.
  SdpSolution sol;
  sol.y.resize(k);
  for (int i = 0; i < k; ++i) sol.y(i) = y[i + 1];
  sol.outcome = OutcomeOf(ret);
  sol.message = fmt::format("CSDP return code {}: {}", ret, CsdpMeaning(ret));
  if (warm_start) sol.message += " (centred start)";
  sol.iterations = t_early_exit.iterations;
  sol.stopped_early = t_early_exit.stopped;
  if (sol.stopped_early) sol.message += " (stopped early: the iterate is certified)";
  t_early_exit = CsdpEarlyExit{};

  // The problem and its start go back to CSDP's allocator.
  std::free(byblocks);
  Csdp().free_prob(n, k, C, a, constraints, X, y, Z);
  return sol;
}

}  // namespace armctl::lmi::internal

// CSDP's documented hook, called at the top of every iteration; the library's default returns 0.
// This definition takes its place (the library calls it through its PLT). Returning 2 ends the
// solve with success and the current iterate.
extern "C" int user_exit(int /*n*/, int k, blockmatrix /*C*/, double* /*a*/, double /*dobj*/,
                         double /*pobj*/, double /*constant_offset*/,
                         constraintmatrix* /*constraints*/, blockmatrix /*X*/, double* y,
                         blockmatrix /*Z*/, paramstruc /*params*/) {
  using armctl::lmi::internal::t_early_exit;
  ++t_early_exit.iterations;
  armctl::lmi::internal::ReportSolveProgress(k, t_early_exit.iterations);
  if (t_early_exit.accept == nullptr || k != t_early_exit.k) return 0;
  const Eigen::VectorXd current = Eigen::Map<const Eigen::VectorXd>(y + 1, k);
  if (!(*t_early_exit.accept)(current)) return 0;
  t_early_exit.stopped = true;
  return 2;
}
