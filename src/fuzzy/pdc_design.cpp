#include "armctl/fuzzy/pdc_design.hpp"

#include <fmt/format.h>

#include <cmath>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/discretization.hpp"

namespace armctl::fuzzy {

namespace {

using Eigen::MatrixXd;
using lmi::AffineExpr;

MatrixXd Unit(int k) { return MatrixXd::Identity(4, 4).row(k); }

double SpectralNorm(const MatrixXd& M) { return Eigen::JacobiSVD<MatrixXd>(M).singularValues()(0); }

double Condition(const Eigen::Matrix4d& M) {
  const Eigen::Vector4d sv = Eigen::JacobiSVD<Eigen::Matrix4d>(M).singularValues();
  return sv(0) / sv(3);
}

// Fills the fields common to both designs from a solve.
void Summarise(const lmi::LmiResult& r, FuzzyDesign* d) {
  // Solve() reports kFeasible only for a certified point.
  d->status = r.ok() && r.certified ? lmi::LmiStatus::kFeasible
                                    : (r.ok() ? lmi::LmiStatus::kNumericalTrouble : r.status);
  d->solver = r.solver;
  d->solve_time_s = r.solve_seconds;
  d->message = r.message;
  d->lmi_max_eigenvalue = -std::numeric_limits<double>::infinity();
  for (const auto& c : r.checks)
    d->lmi_max_eigenvalue = std::max(d->lmi_max_eigenvalue, -c.min_eigenvalue);
}

// The vertices a design works on: the model's own, or their ZOH discretisations at T.
std::vector<Vertex> DesignVertices(const TsModel& model, std::optional<double> T) {
  if (!T) return model.vertices();
  std::vector<Vertex> out;
  out.reserve(model.vertices().size());
  for (const Vertex& v : model.vertices()) {
    const linear::DiscreteModel d = linear::ZeroOrderHold(v.A, v.B, *T);
    out.push_back({d.Ad, d.Bd});
  }
  return out;
}

// The decay radius of a discrete design: exp(-alpha T), the rate alpha per second.
double Radius(double alpha, double T) { return std::exp(-alpha * T); }

// The thesis's continuous conditions (4.26)-(4.27), or Tuan et al.'s relaxation, in X and W_j
// with G_ij = X A_i' + A_i X - B_i W_j - W_j' B_i' + 2 alpha X.
void AddContinuousPdcStability(const std::vector<Vertex>& v, const PdcOptions& o,
                               const AffineExpr& Xe, const std::vector<lmi::MatrixVariable>& W,
                               lmi::LmiProblem* p) {
  const size_t r = v.size();
  const auto G = [&](size_t i, size_t j) {
    const AffineExpr BW = v[i].B * AffineExpr(W[j]);
    return Xe * MatrixXd(v[i].A.transpose()) + MatrixXd(v[i].A) * Xe - BW - Transpose(BW) +
           2.0 * o.decay * Xe;
  };
  std::vector<AffineExpr> Gii;
  for (size_t i = 0; i < r; ++i) {
    Gii.push_back(G(i, i));
    p->Add(Gii.back() < 0, fmt::format("(4.26) rule {}", i + 1));
  }
  for (size_t i = 0; i < r; ++i) {
    for (size_t j = 0; j < r; ++j) {
      if (i == j) continue;
      if (o.conditions == PdcConditions::kThesis) {
        if (j < i) p->Add(G(i, j) + G(j, i) <= 0, fmt::format("(4.27) rules {},{}", i + 1, j + 1));
      } else if (r > 1) {
        p->Add((2.0 / static_cast<double>(r - 1)) * Gii[i] + G(i, j) + G(j, i) < 0,
               fmt::format("Tuan rules {},{}", i + 1, j + 1));
      }
    }
  }
}

// The constraints that do not involve the dynamics: the state box, the initial state, the
// input and gain bounds.
void AddBounds(const TsModel& model, const PdcOptions& o, const AffineExpr& Xe,
               const std::vector<lmi::MatrixVariable>& W, lmi::LmiProblem* p) {
  if (o.state_bounds) {
    for (int k = 0; k < 4; ++k) {
      const double b = model.box()(k);
      p->Add(lmi::Block({{Xe, Xe * Unit(k).transpose()},
                         {Unit(k) * Xe, lmi::Constant(MatrixXd::Constant(1, 1, b * b))}}) >= 0,
             fmt::format("state bound x{}", k + 1));
    }
  }
  if (o.x0) {
    p->Add(lmi::Block(
               {{lmi::Constant(MatrixXd::Ones(1, 1)), lmi::Constant(MatrixXd(o.x0->transpose()))},
                {lmi::Constant(MatrixXd(*o.x0)), Xe}}) >= 0,
           "initial state (4.29)-(4.30)");
  }
  if (o.input_bound) {
    const double mu2 = *o.input_bound * *o.input_bound;
    for (size_t i = 0; i < W.size(); ++i) {
      const AffineExpr We(W[i]);
      p->Add(lmi::Block(
                 {{Xe, Transpose(We)}, {We, lmi::Constant(mu2 * MatrixXd::Identity(2, 2))}}) >= 0,
             fmt::format("input bound (4.31) rule {}", i + 1));
    }
  }
  if (o.gain_bound) {
    const lmi::ScalarVariable phi = p->NewScalar("phi");
    const double kappa = *o.gain_bound;
    p->Add(AffineExpr(phi) > 0, "gain bound: phi > 0");
    p->Add(Xe - phi * MatrixXd::Identity(4, 4) >= 0, "gain bound: X >= phi I");
    for (size_t i = 0; i < W.size(); ++i) {
      const AffineExpr We(W[i]);
      p->Add(lmi::Block({{phi * (kappa * MatrixXd::Identity(4, 4)), Transpose(We)},
                         {We, phi * (kappa * MatrixXd::Identity(2, 2))}}) >= 0,
             fmt::format("gain bound rule {}", i + 1));
    }
  }
}

// The discrete conditions in X and W_j (Tanaka & Wang, with a decay radius rho): with
// H_ij = Ad_i X - Bd_i W_j,  [rho^2 X, H_ii'; H_ii, X] > 0  and, for i < j,
// [rho^2 X, S_ij'; S_ij, X] >= 0 with S_ij = (H_ij + H_ji) / 2.
void AddDiscretePdcStability(const std::vector<Vertex>& v, double rho, const AffineExpr& Xe,
                             const std::vector<lmi::MatrixVariable>& W, lmi::LmiProblem* p) {
  const size_t r = v.size();
  const auto H = [&](size_t i, size_t j) {
    return MatrixXd(v[i].A) * Xe - v[i].B * AffineExpr(W[j]);
  };
  const auto lyapunov = [&](const AffineExpr& S) {
    return lmi::Block({{rho * rho * Xe, Transpose(S)}, {S, Xe}});
  };
  for (size_t i = 0; i < r; ++i) {
    p->Add(lyapunov(H(i, i)) > 0, fmt::format("discrete rule {}", i + 1));
    for (size_t j = i + 1; j < r; ++j) {
      p->Add(lyapunov(0.5 * (H(i, j) + H(j, i))) >= 0,
             fmt::format("discrete rules {},{}", i + 1, j + 1));
    }
  }
}

// The robust conditions (see the header) over an uncertain polytope, rules 4 a + s.
void AddRobustPdcStability(const UncertainArmModel& arm, const PdcOptions& o, const AffineExpr& Xe,
                           const std::vector<lmi::MatrixVariable>& W, lmi::LmiProblem* p) {
  constexpr int kShared = UncertainArmModel::kSharedCorners;
  const int rule_groups = static_cast<int>(W.size()) / kShared;
  for (int u = 0; u < arm.unshared_corners(); ++u) {
    for (int a = 0; a < rule_groups; ++a) {
      const auto G = [&](int s, int s2) {
        const Vertex& v = arm.vertex(s, u);
        const int rule = a * kShared + s2;
        const AffineExpr BW = v.B * AffineExpr(W[static_cast<size_t>(rule)]);
        return Xe * MatrixXd(v.A.transpose()) + MatrixXd(v.A) * Xe - BW - Transpose(BW) +
               2.0 * o.decay * Xe;
      };
      for (int s = 0; s < kShared; ++s) {
        p->Add(G(s, s) < 0, fmt::format("robust corner {} rule {}", u + 1, a * kShared + s + 1));
        for (int s2 = s + 1; s2 < kShared; ++s2) {
          p->Add(G(s, s2) + G(s2, s) <= 0, fmt::format("robust corner {} rules {},{}", u + 1,
                                                       a * kShared + s + 1, a * kShared + s2 + 1));
        }
      }
    }
  }
}

lmi::LmiProblem PdcProblem(const TsModel& model, const PdcOptions& o, lmi::SymmetricVariable* X_out,
                           std::vector<lmi::MatrixVariable>* W_out) {
  const std::vector<Vertex> v = DesignVertices(model, o.sample_time);
  const int r = model.rules();
  const double alpha = o.decay;
  lmi::LmiProblem p;
  const auto X = p.NewSymmetric(4, "X");
  std::vector<lmi::MatrixVariable> W;
  W.reserve(static_cast<size_t>(r));
  for (int i = 0; i < r; ++i) W.push_back(p.NewMatrix(2, 4, fmt::format("W{}", i + 1)));
  const AffineExpr Xe(X);
  p.Add(X > 0, "X > 0");
  if (o.robust) {
    AddRobustPdcStability(*o.robust, o, Xe, W, &p);
  } else if (o.sample_time) {
    AddDiscretePdcStability(v, Radius(alpha, *o.sample_time), Xe, W, &p);
  } else {
    AddContinuousPdcStability(v, o, Xe, W, &p);
  }
  AddBounds(model, o, Xe, W, &p);
  *X_out = X;
  *W_out = W;
  return p;
}

void RequireSampleTime(std::optional<double> T) {
  if (T && !(std::isfinite(*T) && *T > 0.0)) {
    throw std::invalid_argument("sample_time: must be > 0 and finite");
  }
}

}  // namespace

FuzzyDesign DesignPdc(const TsModel& model, const PdcOptions& options) {
  if (!(options.decay >= 0.0)) throw std::invalid_argument("decay: must be >= 0");
  if (options.input_bound && !(*options.input_bound > 0.0)) {
    throw std::invalid_argument("input_bound: must be > 0");
  }
  if (options.gain_bound && !(*options.gain_bound > 0.0 && std::isfinite(*options.gain_bound))) {
    throw std::invalid_argument("gain_bound: must be > 0 and finite");
  }
  RequireSampleTime(options.sample_time);
  if (options.sample_time && options.conditions != PdcConditions::kThesis) {
    throw std::invalid_argument("conditions: a discrete design uses Tanaka & Wang's conditions");
  }
  if (const auto& r = options.robust) {
    if (model.kind() != TsModelKind::kExact) {
      throw std::invalid_argument("robust: needs model = \"exact\" (its rules share p and r)");
    }
    if (r->box() != model.box() || r->gravity() != GravityCompensation::kNominal) {
      throw std::invalid_argument(
          "robust: the uncertain polytope must be over the model's box, gravity compensated");
    }
    if (options.sample_time || options.conditions != PdcConditions::kThesis) {
      throw std::invalid_argument(
          "robust: a continuous design with the thesis's conditions (no sample_time, tuan2001)");
    }
  }
  lmi::SymmetricVariable X;
  std::vector<lmi::MatrixVariable> W;
  const lmi::LmiProblem problem = PdcProblem(model, options, &X, &W);
  const lmi::LmiResult r = lmi::Solve(problem, options.lmi);
  FuzzyDesign d;
  d.decay = options.decay;
  d.sample_time = options.sample_time;
  Summarise(r, &d);
  if (!d.ok()) {
    d.message = fmt::format("no PDC design at decay rate {}: {}", options.decay, r.message);
    return d;
  }
  d.gain_bound = options.gain_bound;
  if (options.robust) {
    d.robust_vertices = UncertainArmModel::kSharedCorners * options.robust->unshared_corners();
  }
  const Eigen::Matrix4d Xv = r.Value(X);
  d.P = Xv.inverse();
  d.cond_X = Condition(Xv);
  for (const auto& w : W) {
    const Eigen::Matrix<double, 2, 4> F = r.Value(w) * d.P;
    d.F.push_back(F);
    d.max_gain_norm = std::max(d.max_gain_norm, SpectralNorm(F));
  }
  return d;
}

FuzzyDesign MaximizePdcDecay(const TsModel& model, PdcOptions options, double upper,
                             double tolerance) {
  // Bisection on feasibility; the design is recomputed at the best rate for its gains.
  const lmi::BisectionResult b = lmi::MaximizeByBisection(
      [&](double alpha) {
        PdcOptions o = options;
        o.decay = alpha;
        lmi::SymmetricVariable X;
        std::vector<lmi::MatrixVariable> W;
        return PdcProblem(model, o, &X, &W);
      },
      0.0, upper, tolerance, options.lmi);
  if (!b.best) {
    FuzzyDesign d;
    Summarise(b.at_best, &d);
    if (d.ok()) d.status = lmi::LmiStatus::kInfeasible;
    d.message = fmt::format("no PDC design even at decay rate 0: {}", b.at_best.message);
    d.solves = b.solves;
    return d;
  }
  options.decay = *b.best;
  FuzzyDesign d = DesignPdc(model, options);
  d.solves = b.solves + 1;
  return d;
}

FuzzyDesign MinimizePdcGain(const TsModel& model, PdcOptions options, double tolerance) {
  if (!(tolerance > 0.0 && tolerance < 1.0)) {
    throw std::invalid_argument("gain tolerance: must be in (0, 1)");
  }
  options.gain_bound.reset();
  FuzzyDesign best = DesignPdc(model, options);
  if (!best.ok()) return best;
  int solves = 1;
  // A bound the free design already meets: phi = lambda_min(X), kappa = max ||W_i|| / phi
  // (W_i = F_i X), widened until the solver certifies it.
  const Eigen::Matrix4d X = best.P.inverse();
  const double phi = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(X).eigenvalues()(0);
  double w_max = 0.0;
  for (const auto& F : best.F) {
    w_max = std::max(w_max, SpectralNorm(F * X));
  }
  // (Zero gains already meet the decay rate when the open loop does: any kappa > 0 is then
  // certifiable, and the bisection below stops at a bound 1e9 times below this start.)
  double hi = std::max(1.01 * w_max / phi, 1e-6);
  const double floor = 1e-9 * hi;
  FuzzyDesign at_hi;
  for (int widen = 0; widen < 10; ++widen, hi *= 2.0) {
    options.gain_bound = hi;
    at_hi = DesignPdc(model, options);
    ++solves;
    if (at_hi.ok()) break;
  }
  if (!at_hi.ok()) {
    best.solves = solves;
    best.F.clear();
    best.status = at_hi.status;
    best.message = fmt::format("no certified gain bound up to {:.4g}: {}", hi / 2.0, at_hi.message);
    return best;
  }
  // Bisection on kappa in (lo, hi]: geometric while the bracket spans decades (lo = 0 is
  // known infeasible only in the limit), then arithmetic to the relative tolerance.
  double lo = 0.0;
  while (hi - lo > tolerance * hi && hi > floor && solves < 60) {
    const double mid =
        lo > 0.0 && hi / lo < 4.0 ? 0.5 * (lo + hi) : (lo > 0.0 ? std::sqrt(lo * hi) : hi / 8.0);
    options.gain_bound = mid;
    FuzzyDesign trial = DesignPdc(model, options);
    ++solves;
    if (trial.ok()) {
      hi = mid;
      at_hi = std::move(trial);
    } else if (trial.status == lmi::LmiStatus::kInfeasible) {
      lo = mid;
    } else {
      break;  // numerical trouble: keep the certified bracket end
    }
  }
  at_hi.solves = solves;
  return at_hi;
}

FuzzyDesign DesignFuzzyObserver(const TsModel& model, const ObserverOptions& options) {
  if (!(options.decay >= 0.0)) throw std::invalid_argument("decay: must be >= 0");
  RequireSampleTime(options.sample_time);
  const std::vector<Vertex> v = DesignVertices(model, options.sample_time);
  const int r = model.rules();
  MatrixXd C = MatrixXd::Zero(2, 4);
  C(0, 0) = C(1, 1) = 1.0;
  lmi::LmiProblem p;
  const auto Q = p.NewSymmetric(4, "Q");
  std::vector<lmi::MatrixVariable> N;
  N.reserve(static_cast<size_t>(r));
  for (int i = 0; i < r; ++i) N.push_back(p.NewMatrix(4, 2, fmt::format("N{}", i + 1)));
  const AffineExpr Qe(Q);
  p.Add(Q > 0, "Q > 0");
  const auto H = [&](int i) {  // A_i' Q + Q A_i - C' N_i' - N_i C (without decay)
    const AffineExpr NC = AffineExpr(N[static_cast<size_t>(i)]) * C;
    return MatrixXd(v[static_cast<size_t>(i)].A.transpose()) * Qe +
           Qe * MatrixXd(v[static_cast<size_t>(i)].A) - NC - Transpose(NC);
  };
  if (options.sample_time) {
    // Discrete: [rho^2 Q, S_i'; S_i, Q] > 0 with S_i = Q Ad_i - N_i C. The error map is the
    // single sum sum h_i (Ad_i - K_i C) (premises shared with the plant), so no pair terms.
    const double rho = Radius(options.decay, *options.sample_time);
    for (int i = 0; i < r; ++i) {
      const AffineExpr S =
          Qe * MatrixXd(v[static_cast<size_t>(i)].A) - AffineExpr(N[static_cast<size_t>(i)]) * C;
      p.Add(lmi::Block({{rho * rho * Qe, Transpose(S)}, {S, Qe}}) > 0,
            fmt::format("discrete observer rule {}", i + 1));
    }
  } else {
    for (int i = 0; i < r; ++i) {
      p.Add(H(i) + 2.0 * options.decay * Qe < 0, fmt::format("observer rule {}", i + 1));
    }
    for (int i = 0; i < r; ++i) {
      for (int j = 0; j < i; ++j) {
        p.Add(H(i) + H(j) + 4.0 * options.decay * Qe <= 0,
              fmt::format("observer rules {},{}", i + 1, j + 1));
      }
    }
  }
  const lmi::LmiResult res = lmi::Solve(p, options.lmi);
  FuzzyDesign d;
  d.decay = options.decay;
  d.sample_time = options.sample_time;
  Summarise(res, &d);
  if (!d.ok()) {
    d.message = fmt::format("no fuzzy observer at decay rate {}: {}", options.decay, res.message);
    return d;
  }
  const Eigen::Matrix4d Qv = res.Value(Q);
  d.P = Qv;
  d.cond_X = Condition(Qv);
  const Eigen::Matrix4d Qinv = Qv.inverse();
  for (const auto& n : N) {
    const Eigen::Matrix<double, 4, 2> K = Qinv * res.Value(n);
    d.K.push_back(K);
    d.max_gain_norm = std::max(d.max_gain_norm, SpectralNorm(K));
  }
  return d;
}

}  // namespace armctl::fuzzy
