#include "armctl/lmi/problem.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sdp_data.hpp"

namespace armctl::lmi {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// The standard form: each constraint one block, strict ones shifted by their margin (and by
// the feasibility variable t, index num_scalars, in a feasibility problem).
internal::SdpData Assemble(const LmiProblem& problem, const LmiOptions& options, bool feasibility,
                           double strict_margin) {
  internal::SdpData data;
  const int n_vars = problem.num_scalars() + (feasibility ? 1 : 0);
  data.num_vars = n_vars;
  data.bound = options.variable_bound;
  data.c = Eigen::VectorXd::Zero(n_vars);
  if (feasibility) {
    data.c(n_vars - 1) = 1.0;
  } else {
    for (const auto& t : problem.objective()->terms()) data.c(t.var) += t.coeff(0, 0);
  }
  data.blocks.reserve(problem.constraints().size());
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
    if (feasibility && (c.strict || options.shift_nonstrict)) {
      b.F.emplace_back(n_vars - 1, Eigen::MatrixXd::Identity(b.size, b.size));
    }
    data.blocks.push_back(std::move(b));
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

LmiResult Solve(const LmiProblem& problem, const LmiOptions& options) {
  if (problem.constraints().empty())
    throw std::invalid_argument("the LMI problem has no constraints");
  if (!(options.strict_margin > 0.0) || !(options.variable_bound > 0.0)) {
    throw std::invalid_argument("strict_margin and variable_bound must be > 0");
  }
  const bool feasibility = !problem.objective().has_value();
  LmiResult r;
  r.solver = ToString(options.backend);

  // Assemble. With an objective, strict LMIs are imposed with twice the margin they are
  // certified with, so the solver's last digits cannot cost the certificate.
  const auto t0 = Clock::now();
  const internal::SdpData data =
      Assemble(problem, options, feasibility,
               feasibility ? options.strict_margin : 2.0 * options.strict_margin);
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
          : internal::SolveWithDsdp(data, options.max_iterations, options.verbose);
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
    r.message = fmt::format("no strictly feasible point with |v| <= {:g}: min t = {:.3g} >= -{:g}",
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
