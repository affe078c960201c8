#include "armctl/control/mpc_terminal_set.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "armctl/demand.hpp"
#include "armctl/linalg/decompositions.hpp"

namespace armctl::control {

namespace {

// A row |c' dx| <= margin of the DARE's law on X_f: the level at which the ellipsoid touches it,
// margin^2 / (c' P^-1 c) (the largest |c' dx| over dx' P dx <= level is sqrt(level c' P^-1 c)).
struct Touch {
  double level = std::numeric_limits<double>::infinity();
  std::string name;

  void Row(const Eigen::LLT<Eigen::MatrixXd>& P, const Eigen::RowVectorXd& c, double margin,
           std::string what) {
    const double spread = c.dot(P.solve(c.transpose()).col(0));
    if (!(spread > 0.0)) return;  // the row does not move on X_f
    const double touch = margin * margin / spread;
    if (touch < level) {
      level = touch;
      name = std::move(what);
    }
  }
};

// The state box's penalty at x = x0 + dx: soft_penalty times the squared violations.
double BoxPenalty(const MpcResult& d, const Eigen::VectorXd& dx) {
  if (!d.state_box) return 0.0;
  const Eigen::ArrayXd over = ((d.x0 + dx).array().abs() - d.state_box->array()).cwiseMax(0.0);
  return 0.5 * d.w * over.square().sum();
}

}  // namespace

MpcTerminalSet TerminalSetOf(const MpcResult& design) {
  ARMCTL_DEMAND(design.ok(), "TerminalSetOf: the design is not a success: " + design.message);
  MpcTerminalSet t;
  const Eigen::LLT<Eigen::MatrixXd> P(design.P);
  if (P.info() != Eigen::Success) {  // a semidefinite Q's P: no ellipsoid, nothing certified
    t.limited_by = "the terminal cost P is not positive definite";
    return t;
  }
  const Eigen::Index n = design.inputs();
  Touch touch;
  for (int j = 0; design.torque_limit && j < n; ++j) {
    const double limit = (*design.torque_limit)(j);
    touch.Row(P, design.K.row(j), limit - std::abs(design.u0(j)),
              fmt::format("|u{}| <= {:g}", j + 1, limit));
  }
  for (Eigen::Index i = 0; design.state_box && i < design.state_box->size(); ++i) {
    const double bound = (*design.state_box)(i);
    const bool angle = i < n;
    touch.Row(P, Eigen::RowVectorXd::Unit(design.state_box->size(), i),
              bound - std::abs(design.x0(i)),
              fmt::format("|{}{}| <= {:g} (state_box)", angle ? "q" : "dq", (angle ? i : i - n) + 1,
                          bound));
  }
  t.level = touch.level;
  t.limited_by = touch.name;
  // The least of dx' Q dx / dx' P dx: with P = L L', the least eigenvalue of L^-1 Q L^-T.
  const Eigen::MatrixXd L = P.matrixL();
  const auto lower = L.triangularView<Eigen::Lower>();
  const Eigen::MatrixXd scaled = lower.solve(Eigen::MatrixXd(lower.solve(design.Q).transpose()));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> mu(
      Eigen::MatrixXd(0.5 * (scaled + scaled.transpose())), Eigen::EigenvaluesOnly);
  const double least = std::max(0.0, mu.eigenvalues().minCoeff());
  t.stage_bound = std::isinf(t.level) ? 0.0 : least * t.level;
  t.certified_cost = design.horizon * t.stage_bound + t.level;
  return t;
}

double PlanCost(const MpcResult& design, const Eigen::Ref<const Eigen::VectorXd>& dx0,
                const Eigen::Ref<const Eigen::VectorXd>& U) {
  const Eigen::Index n = design.inputs();
  ARMCTL_DEMAND(dx0.size() == design.A.rows() && U.size() == design.variables(),
                fmt::format("PlanCost: dx0 has {} entries (needs {}), U {} ({})", dx0.size(),
                            design.A.rows(), U.size(), design.variables()));
  double cost = 0.0;
  Eigen::VectorXd dx = dx0;
  for (int k = 0; k < design.horizon; ++k) {
    const auto du = U.segment(k * n, n);
    cost += dx.dot(design.Q * dx) + du.dot(design.R * du);
    dx = design.A * dx + design.B * du;
    cost += BoxPenalty(design, dx);  // on x_1..x_N
  }
  return cost + dx.dot(design.P * dx);
}

bool TerminalSetCertifies(const MpcResult& design, const MpcTerminalSet& t,
                          const Eigen::Ref<const Eigen::VectorXd>& x) {
  MpcController mpc(design);
  Eigen::VectorXd u(design.inputs());
  mpc.Step(x, u);
  return PlanCost(design, x - design.x0, mpc.plan()) <= t.certified_cost;
}

}  // namespace armctl::control
