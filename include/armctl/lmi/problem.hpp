#pragma once

// LMI problems and their solution by an SDP interior-point backend (CSDP or DSDP), with an
// independent certificate: every constraint is re-evaluated in double precision at the
// returned point and its extreme eigenvalue reported. A design is only ever called feasible
// when that check passes.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "armctl/lmi/expression.hpp"

namespace armctl::lmi {

class LmiProblem {
 public:
  SymmetricVariable NewSymmetric(int n, std::string name);
  MatrixVariable NewMatrix(int rows, int cols, std::string name);
  ScalarVariable NewScalar(std::string name);

  /// Adds F > 0 / F >= 0. @throws std::invalid_argument when F is not square and symmetric
  /// (checked on every coefficient) or refers to unknown variables.
  void Add(LmiConstraint constraint, std::string name = "");

  /// Minimise a 1 x 1 affine objective (e.g. Trace(X), a scalar). Without one, Solve() is a
  /// feasibility problem.
  void Minimize(const AffineExpr& objective);

  int num_scalars() const { return num_scalars_; }
  const std::vector<LmiConstraint>& constraints() const { return constraints_; }
  const std::optional<AffineExpr>& objective() const { return objective_; }

 private:
  int num_scalars_ = 0;
  std::vector<LmiConstraint> constraints_;
  std::optional<AffineExpr> objective_;
  std::vector<std::string> variable_names_;
};

enum class SdpBackend {
  kCsdp,  ///< CSDP 6.2 (primal-dual, predictor-corrector)
  kDsdp,  ///< DSDP 5.8 (dual scaling)
};
/// The measured faster one on the 32-rule PDC problem (BENCHMARKS.md).
constexpr SdpBackend kDefaultBackend = SdpBackend::kCsdp;

const char* ToString(SdpBackend backend);

enum class LmiStatus {
  kFeasible,          ///< a certified point (feasibility) or certified optimum (objective)
  kInfeasible,        ///< no strictly feasible point (within the variable bound)
  kNumericalTrouble,  ///< the solver failed, or claimed success without a certificate
  kIterationLimit,
};

const char* ToString(LmiStatus status);

struct LmiOptions {
  SdpBackend backend = kDefaultBackend;
  /// Strict constraints F > 0 are imposed and certified as F >= margin I.
  double strict_margin = 1e-7;
  /// Non-strict constraints are certified when lambda_min(F) >= -tolerance max(1, ||F||).
  double nonstrict_tolerance = 1e-7;
  /// |v_k| <= bound for every scalar variable, so the solver cannot run off (lmilab's R).
  double variable_bound = 1e6;
  int max_iterations = 100;
  /// Feasibility problems: shift the non-strict LMIs by t I as well, as lmilab's feasp does
  /// (it treats every LMI as strict), and only so. Without it, a problem that has no such
  /// point is solved a second time with the non-strict LMIs unshifted, whose solutions may all
  /// lie on their boundary (see Solve). Certification is the same either way.
  bool shift_nonstrict = false;
  bool verbose = false;  ///< let the solver print its iterations
};

/// The re-check of one constraint at the returned point.
struct ConstraintCheck {
  std::string name;
  bool strict = true;
  double min_eigenvalue = 0.0;
  double max_eigenvalue = 0.0;
  bool holds = false;
};

struct LmiResult {
  LmiStatus status = LmiStatus::kNumericalTrouble;
  std::string message;     ///< one line
  Eigen::VectorXd values;  ///< every scalar variable (empty unless feasible)
  double objective = 0.0;  ///< objective value, or t* in a feasibility problem
  bool certified = false;
  std::vector<ConstraintCheck> checks;
  double worst_margin = 0.0;  ///< min over constraints of lambda_min(F) (strict: - margin)
  int iterations = 0;
  double assembly_seconds = 0.0;
  double solve_seconds = 0.0;
  std::string solver;          ///< "csdp" / "dsdp"
  std::string solver_message;  ///< the solver's own return code and meaning
  bool ok() const { return status == LmiStatus::kFeasible; }

  Eigen::MatrixXd Value(const SymmetricVariable& X) const;
  Eigen::MatrixXd Value(const MatrixVariable& W) const;
  double Value(const ScalarVariable& s) const;
  Eigen::MatrixXd Value(const AffineExpr& e) const { return e.Evaluate(values); }
};

/// The progress of this process's LMI solves, for a caller's progress line (a robust PDC on a
/// light arm takes over a minute): called on the solving thread at every interior-point
/// iteration with the solve's scalar variables and its iterations so far. Empty by default.
/// Set it before any solve starts; it must be safe to call from several threads at once (DSDP
/// solves run in parallel).
using SolveProgressHook = std::function<void(int variables, int iteration)>;
void SetSolveProgressHook(SolveProgressHook hook);

/// Feasibility as lmilab's feasp: minimise t subject to F_j(v) + t I >= margin I for the
/// strict constraints and F_j(v) >= 0 for the others, |v| <= bound; feasible when
/// t* < -margin and the certificate holds, infeasible when t* >= -margin. Solved in up to two
/// passes: first with every LMI shifted by t, from a centred dual-feasible start (v = 0, t
/// just large enough) and stopping at the first certified iterate; a point found there
/// satisfies every constraint, so it is returned. Only when that pass finds none and the
/// formulations differ (non-strict LMIs present, shift_nonstrict off), or it fails
/// numerically, is the problem solved again as stated, from the solver's own start; the
/// result then reports both passes' iterations and time. With an objective in the problem:
/// minimise it subject to F_j >= margin I (strict), F_j >= 0, in one pass.
LmiResult Solve(const LmiProblem& problem, const LmiOptions& options = {});

/// The generalized eigenvalue problem of a decay rate: the largest alpha in [lo, hi] for which
/// make(alpha) is feasible, by bisection to `tolerance`. `best` is nullopt when even `lo` is
/// infeasible; `at_best` is the certified solution at `best`.
struct BisectionResult {
  std::optional<double> best;
  LmiResult at_best;
  int solves = 0;
};

BisectionResult MaximizeByBisection(const std::function<LmiProblem(double)>& make, double lo,
                                    double hi, double tolerance, const LmiOptions& options = {});

}  // namespace armctl::lmi
