#include "armctl/lmi/problem.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "armctl/linalg/decompositions.hpp"
#include "sdp_data.hpp"

namespace armctl::lmi {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// How a problem is handed to the backend.
struct Formulation {
  bool feasibility = false;  ///< minimise t (feasp) instead of the objective
  bool shift_all = false;    ///< feasibility: shift the non-strict LMIs by t as well
  bool centred_start = false;
};

// feasp's centred start: v = 0 and t0 = deficit + kStartOffset, where the deficit is the most
// negative eigenvalue of the constant parts, so every block F_j(0) + t0 I is positive definite;
// the other iterate is kStartMu F_j^-1. Measured on the 32-rule PDC problem: offset 0.1 takes
// 3-6 iterations for mu from 0.03 to 100, offset 10 takes 10-18, mu = 1e-3 takes 39; on the
// fuzzy designs (0.1, 1) was the fastest pair tried (BENCHMARKS.md).
constexpr double kStartOffset = 0.1;
constexpr double kStartMu = 1.0;

// The standard form: each constraint one block, strict ones shifted by their margin (and, in a
// feasibility problem, by the feasibility variable t, index num_scalars).
internal::SdpData Assemble(const LmiProblem& problem, const LmiOptions& options,
                           const Formulation& form, double strict_margin) {
  internal::SdpData data;
  const int n_vars = problem.num_scalars() + (form.feasibility ? 1 : 0);
  data.num_vars = n_vars;
  data.bound = options.variable_bound;
  data.c = Eigen::VectorXd::Zero(n_vars);
  if (form.feasibility) {
    data.c(n_vars - 1) = 1.0;
  } else {
    for (const auto& t : problem.objective()->terms()) data.c(t.var) += t.coeff(0, 0);
  }
  data.blocks.reserve(problem.constraints().size());
  double deficit = 0.0;
  for (const LmiConstraint& c : problem.constraints()) {
    internal::SdpBlock b;
    b.size = static_cast<int>(c.F.rows());
    b.F0 = c.F.constant();
    if (c.strict) b.F0.diagonal().array() -= strict_margin;
    b.F.reserve(c.F.terms().size() + 1);
    for (const auto& t : c.F.terms()) {
      if (t.coeff.cwiseAbs().maxCoeff() > 0.0)
        b.F.emplace_back(t.var, 0.5 * (t.coeff + t.coeff.transpose()));
    }
    if (form.feasibility && (c.strict || form.shift_all)) {
      b.F.emplace_back(n_vars - 1, Eigen::MatrixXd::Identity(b.size, b.size));
    }
    if (form.centred_start) {
      deficit = std::max(
          deficit, -Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(b.F0, Eigen::EigenvaluesOnly)
                        .eigenvalues()(0));
    }
    data.blocks.push_back(std::move(b));
  }
  if (form.centred_start) {
    data.start_y = Eigen::VectorXd::Zero(n_vars);
    data.start_y(n_vars - 1) = deficit + kStartOffset;
    data.start_mu = kStartMu;  // a start the backend finds unusable (t0 >= bound) is ignored
  }
  return data;
}

// Re-evaluates every constraint at v and decides whether the point is certified.
void Certify(const LmiProblem& problem, const LmiOptions& options, LmiResult* r) {
  r->certified = true;
  r->worst_margin = std::numeric_limits<double>::infinity();
  r->checks.clear();
  r->checks.reserve(problem.constraints().size());
  for (const LmiConstraint& c : problem.constraints()) {
    const Eigen::MatrixXd F = c.F.Evaluate(r->values);
    const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(
                                    0.5 * (F + F.transpose()), Eigen::EigenvaluesOnly)
                                    .eigenvalues();
    ConstraintCheck check;
    check.name = c.name;
    check.strict = c.strict;
    check.min_eigenvalue = eig(0);
    check.max_eigenvalue = eig(eig.size() - 1);
    const double required =
        c.strict ? options.strict_margin
                 : -options.nonstrict_tolerance * std::max(1.0, std::abs(check.max_eigenvalue));
    check.holds = std::isfinite(check.min_eigenvalue) && check.min_eigenvalue >= required;
    r->certified = r->certified && check.holds;
    r->worst_margin =
        std::min(r->worst_margin, check.min_eigenvalue - (c.strict ? options.strict_margin : 0.0));
    r->checks.push_back(std::move(check));
  }
}

const ConstraintCheck* WorstCheck(const LmiResult& r) {
  const ConstraintCheck* worst = nullptr;
  for (const auto& c : r.checks) {
    if (!c.holds && (worst == nullptr || c.min_eigenvalue < worst->min_eigenvalue)) worst = &c;
  }
  return worst;
}

}  // namespace

SymmetricVariable LmiProblem::NewSymmetric(int n, std::string name) {
  if (n <= 0) throw std::invalid_argument(fmt::format("{}: size must be > 0", name));
  SymmetricVariable X{num_scalars_, n};
  num_scalars_ += n * (n + 1) / 2;
  variable_names_.push_back(std::move(name));
  return X;
}

MatrixVariable LmiProblem::NewMatrix(int rows, int cols, std::string name) {
  if (rows <= 0 || cols <= 0)
    throw std::invalid_argument(fmt::format("{}: size must be > 0", name));
  MatrixVariable W{num_scalars_, rows, cols};
  num_scalars_ += rows * cols;
  variable_names_.push_back(std::move(name));
  return W;
}

ScalarVariable LmiProblem::NewScalar(std::string name) {
  variable_names_.push_back(std::move(name));
  return ScalarVariable{num_scalars_++};
}

void LmiProblem::Add(LmiConstraint constraint, std::string name) {
  if (!name.empty()) constraint.name = std::move(name);
  if (constraint.name.empty()) constraint.name = fmt::format("lmi {}", constraints_.size() + 1);
  const AffineExpr& F = constraint.F;
  if (F.rows() != F.cols() || F.rows() == 0) {
    throw std::invalid_argument(
        fmt::format("{}: an LMI must be square (got {}x{})", constraint.name, F.rows(), F.cols()));
  }
  const auto asymmetric = [](const Eigen::MatrixXd& M) {
    return (M - M.transpose()).cwiseAbs().maxCoeff() >
           1e-12 * std::max(1.0, M.cwiseAbs().maxCoeff());
  };
  if (asymmetric(F.constant())) {
    throw std::invalid_argument(
        fmt::format("{}: the constant part is not symmetric", constraint.name));
  }
  for (const auto& t : F.terms()) {
    if (t.var < 0 || t.var >= num_scalars_) {
      throw std::invalid_argument(fmt::format("{}: unknown variable", constraint.name));
    }
    if (asymmetric(t.coeff)) {
      throw std::invalid_argument(
          fmt::format("{}: not symmetric in variable {}", constraint.name, t.var));
    }
  }
  constraints_.push_back(std::move(constraint));
}

void LmiProblem::Minimize(const AffineExpr& objective) {
  if (objective.rows() != 1 || objective.cols() != 1) {
    throw std::invalid_argument("the objective must be a scalar (1x1) expression");
  }
  objective_ = objective;
}

const char* ToString(SdpBackend backend) { return backend == SdpBackend::kCsdp ? "csdp" : "dsdp"; }

const char* ToString(LmiStatus status) {
  switch (status) {
    case LmiStatus::kFeasible:
      return "feasible";
    case LmiStatus::kInfeasible:
      return "infeasible";
    case LmiStatus::kNumericalTrouble:
      return "numerical trouble";
    case LmiStatus::kIterationLimit:
      return "iteration limit";
  }
  return "?";
}

Eigen::MatrixXd LmiResult::Value(const SymmetricVariable& X) const {
  return AffineExpr(X).Evaluate(values);
}
Eigen::MatrixXd LmiResult::Value(const MatrixVariable& W) const {
  return AffineExpr(W).Evaluate(values);
}
double LmiResult::Value(const ScalarVariable& s) const { return values(s.index); }

namespace {

// One solve in one formulation, with its verdict and certificate.
LmiResult SolveAs(const LmiProblem& problem, const LmiOptions& options, const Formulation& form) {
  const bool feasibility = form.feasibility;
  LmiResult r;
  r.solver = ToString(options.backend);

  // Assemble. With an objective, strict LMIs are imposed with twice the margin they are
  // certified with, so the solver's last digits cannot cost the certificate.
  const auto t0 = Clock::now();
  const internal::SdpData data = Assemble(
      problem, options, form, feasibility ? options.strict_margin : 2.0 * options.strict_margin);
  r.assembly_seconds = Seconds(t0);

  // Solve.
  const auto t1 = Clock::now();
  // feasp's early exit: in a feasibility problem any certified point will do, so the solve
  // stops at the first iterate with t < -margin whose LMIs all pass the re-check.
  internal::AcceptIterate accept;
  if (feasibility) {
    accept = [&](const Eigen::VectorXd& y) {
      if (!(y(problem.num_scalars()) < -options.strict_margin)) return false;
      LmiResult trial;
      trial.values = y.head(problem.num_scalars());
      Certify(problem, options, &trial);
      return trial.certified;
    };
  }
  const internal::SdpSolution sol =
      options.backend == SdpBackend::kCsdp
          ? internal::SolveWithCsdp(data, options.max_iterations, options.verbose, accept)
          : internal::SolveWithDsdp(data, options.max_iterations, options.verbose, accept);
  r.solve_seconds = Seconds(t1);
  r.iterations = sol.iterations;
  r.solver_message = sol.message;

  switch (sol.outcome) {
    case internal::SdpOutcome::kInfeasible:
      r.status = LmiStatus::kInfeasible;
      r.message = fmt::format("the LMIs are infeasible ({})", sol.message);
      return r;
    case internal::SdpOutcome::kIterationLimit:
      r.status = LmiStatus::kIterationLimit;
      r.message =
          fmt::format("no convergence in {} iterations ({})", options.max_iterations, sol.message);
      return r;
    case internal::SdpOutcome::kFailed:
    case internal::SdpOutcome::kUnbounded:
      r.status = LmiStatus::kNumericalTrouble;
      r.message = fmt::format("the solver failed ({})", sol.message);
      return r;
    case internal::SdpOutcome::kSolved:
    case internal::SdpOutcome::kReducedAccuracy:
      break;
  }
  r.values = sol.y.head(problem.num_scalars());
  r.objective =
      feasibility ? sol.y(problem.num_scalars()) : problem.objective()->Evaluate(r.values)(0, 0);
  if (!r.values.allFinite()) {
    r.status = LmiStatus::kNumericalTrouble;
    r.message = "the solver returned non-finite values";
    r.values.resize(0);
    return r;
  }

  // feasp's verdict: t* >= 0 means no strictly feasible point within the bound. A t* within
  // the margin of 0 (the solver's last digits) establishes nothing either.
  if (feasibility && r.objective >= -options.strict_margin) {
    r.status = LmiStatus::kInfeasible;
    r.message = fmt::format(
        "infeasible: no strictly feasible point with |v| <= {:g} (min t = {:.3g} >= -{:g})",
        options.variable_bound, r.objective, options.strict_margin);
    Certify(problem, options, &r);
    r.certified = false;
    r.values.resize(0);
    return r;
  }

  // The certificate decides, not the solver's claim.
  Certify(problem, options, &r);
  if (!r.certified) {
    const ConstraintCheck* worst = WorstCheck(r);
    r.status = LmiStatus::kNumericalTrouble;
    r.message = fmt::format(
        "the solver reported success ({}) but '{}' fails its re-check: "
        "lambda_min = {:.3g}",
        sol.message, worst ? worst->name : "?", worst ? worst->min_eigenvalue : 0.0);
    r.values.resize(0);
    return r;
  }
  r.status = LmiStatus::kFeasible;
  return r;
}

}  // namespace

namespace {

SolveProgressHook& ProgressHook() {
  static SolveProgressHook hook;
  return hook;
}

}  // namespace

void SetSolveProgressHook(SolveProgressHook hook) { ProgressHook() = std::move(hook); }

namespace internal {

void ReportSolveProgress(int variables, int iteration) noexcept {
  // Called from the solvers' C code: nothing may unwind through it (a progress line that
  // cannot be written is not the solve's failure).
  try {
    if (const SolveProgressHook& hook = ProgressHook()) hook(variables, iteration);
  } catch (...) {  // NOLINT(bugprone-empty-catch)
  }
}

}  // namespace internal

LmiResult Solve(const LmiProblem& problem, const LmiOptions& options) {
  if (problem.constraints().empty())
    throw std::invalid_argument("the LMI problem has no constraints");
  if (!(options.strict_margin > 0.0) || !(options.variable_bound > 0.0)) {
    throw std::invalid_argument("strict_margin and variable_bound must be > 0");
  }
  if (problem.objective().has_value()) return SolveAs(problem, options, Formulation{});

  // Feasibility. First every LMI shifted by t, from the centred start: a point found there
  // satisfies the strict LMIs with their margin and the non-strict ones strictly, so it is a
  // certificate for either formulation.
  LmiResult first = SolveAs(problem, options, Formulation{true, true, true});
  if (first.ok()) return first;
  // Then, as asked and from the solver's own start, when that can decide differently: the
  // non-strict LMIs unshifted (their solutions may all lie on the boundary), or the first
  // solve failed numerically.
  const bool has_nonstrict = std::any_of(problem.constraints().begin(), problem.constraints().end(),
                                         [](const LmiConstraint& c) { return !c.strict; });
  const bool same_formulation = options.shift_nonstrict || !has_nonstrict;
  if (same_formulation && first.status == LmiStatus::kInfeasible) return first;
  LmiResult second = SolveAs(problem, options, Formulation{true, options.shift_nonstrict, false});
  second.iterations += first.iterations;
  second.assembly_seconds += first.assembly_seconds;
  second.solve_seconds += first.solve_seconds;
  second.solver_message =
      fmt::format("{}; first, every LMI shifted: {}", second.solver_message, first.solver_message);
  return second;
}

BisectionResult MaximizeByBisection(const std::function<LmiProblem(double)>& make, double lo,
                                    double hi, double tolerance, const LmiOptions& options) {
  if (!(hi >= lo) || !(tolerance > 0.0)) {
    throw std::invalid_argument("bisection: needs lo <= hi and tolerance > 0");
  }
  BisectionResult b;
  const auto feasible = [&](double alpha, LmiResult* out) {
    ++b.solves;
    *out = Solve(make(alpha), options);
    return out->ok();
  };
  LmiResult r;
  if (!feasible(lo, &r)) {
    b.at_best = std::move(r);
    return b;
  }
  b.best = lo;
  b.at_best = std::move(r);
  if (feasible(hi, &r)) {
    b.best = hi;
    b.at_best = std::move(r);
    return b;
  }
  while (hi - lo > tolerance) {
    const double mid = 0.5 * (lo + hi);
    if (feasible(mid, &r)) {
      lo = mid;
      b.best = mid;
      b.at_best = std::move(r);
    } else {
      hi = mid;
    }
  }
  return b;
}

}  // namespace armctl::lmi
