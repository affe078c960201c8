#include "armctl/linear/sampled_loop.hpp"

#include <fmt/format.h>

#include <cassert>
#include <cmath>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/discretization.hpp"
#include "armctl/linear/limit_scan.hpp"

namespace armctl::linear {

namespace {

using Eigen::MatrixXd;

// exp([[F, G], [0, 0]] h) = [[E, H], [0, I]]: the continuous part over h with w held.
std::pair<MatrixXd, MatrixXd> Hold(const MatrixXd& F, const MatrixXd& G, double h) {
  if (h <= 0.0) {
    return {MatrixXd::Identity(F.rows(), F.cols()), MatrixXd::Zero(G.rows(), G.cols())};
  }
  DiscreteModel d = ZeroOrderHold(F, G, h);
  return {std::move(d.Ad), std::move(d.Bd)};
}

// The loop's continuous part, z = [x] or [x; xhat], driven by the held w = [u] or [u; y]:
// z' = F z + G w.
struct ContinuousPart {
  MatrixXd F, G;
};

ContinuousPart Continuous(const SampledLoop& loop) {
  const auto n = loop.A.rows(), m = loop.B.cols();
  if (!loop.C) return {loop.A, loop.B};
  const MatrixXd& C = *loop.C;
  const MatrixXd& L = *loop.L;
  const auto p = C.rows();
  ContinuousPart c{MatrixXd::Zero(2 * n, 2 * n), MatrixXd::Zero(2 * n, m + p)};
  c.F.topLeftCorner(n, n) = loop.A;
  c.F.bottomRightCorner(n, n) = loop.A - L * C;
  c.G.topLeftCorner(n, m) = loop.B;
  c.G.bottomLeftCorner(n, m) = loop.B;
  c.G.bottomRightCorner(n, p) = L;
  return c;
}

// A discrete observer's loop: the plant alone is continuous; s_k = [x_k; xhat_k; u_{k-1}]
// with xhat_k the estimate used at sample k.
MatrixXd DiscreteObserverLoopMap(const SampledLoop& loop, double T, double delay) {
  const auto n = loop.A.rows(), m = loop.B.cols();
  const MatrixXd& C = *loop.C;
  const MatrixXd& L = *loop.L;
  const auto ns = 2 * n + m;
  const auto [E1, H1] = Hold(loop.A, loop.B, delay);
  const auto [E2, H2] = Hold(loop.A, loop.B, T - delay);
  const DiscreteModel model = ZeroOrderHold(loop.A, loop.B, T);  // the observer's own model
  MatrixXd X = MatrixXd::Zero(n, ns), Xhat = MatrixXd::Zero(n, ns), Uprev = MatrixXd::Zero(m, ns);
  X.leftCols(n).setIdentity();
  Xhat.middleCols(n, n).setIdentity();
  Uprev.rightCols(m).setIdentity();
  const MatrixXd U = -loop.K * Xhat;
  const MatrixXd x_next = E2 * (E1 * X + H1 * Uprev) + H2 * U;
  const MatrixXd predicted = model.Ad * Xhat + model.Bd * U;
  MatrixXd M(ns, ns);
  M.topRows(n) = x_next;
  M.middleRows(n, n) = *loop.discrete_observer == DiscreteObserverForm::kCurrent
                           ? MatrixXd(predicted + L * C * (x_next - predicted))
                           : MatrixXd(predicted + L * C * (X - Xhat));
  M.bottomRows(m) = U;
  return M;
}

}  // namespace

MatrixXd SampledLoopMap(const SampledLoop& loop, double T, double delay) {
  assert(T > 0.0 && delay >= 0.0 && delay <= T);
  assert(loop.C.has_value() == loop.L.has_value());
  if (loop.C && loop.discrete_observer) return DiscreteObserverLoopMap(loop, T, delay);
  const auto n = loop.A.rows(), m = loop.B.cols();
  const bool observer = loop.C.has_value();
  const auto p = observer ? loop.C->rows() : 0;
  const ContinuousPart c = Continuous(loop);
  const auto nz = c.F.rows(), nw = m + p, ns = nz + m;

  // Read off s_k = [z_k; u_{k-1}]: the torque computed now, and the held inputs before and
  // after it arrives.
  MatrixXd U = MatrixXd::Zero(m, ns);  // u_k = -K (xhat_k or x_k)
  U.middleCols(observer ? n : 0, n) = -loop.K;
  MatrixXd w_before = MatrixXd::Zero(nw, ns);  // [u_{k-1}; y_k]
  MatrixXd w_after = MatrixXd::Zero(nw, ns);   // [u_k; y_k]
  w_before.topRightCorner(m, m).setIdentity();
  w_after.topRows(m) = U;
  if (observer) {
    w_before.bottomLeftCorner(p, n) = *loop.C;
    w_after.bottomLeftCorner(p, n) = *loop.C;
  }
  MatrixXd z_of_s = MatrixXd::Zero(nz, ns);
  z_of_s.leftCols(nz).setIdentity();

  // [t_k, t_k + delay) with the previous torque, then the rest of the period with the new one.
  const auto [E1, H1] = Hold(c.F, c.G, delay);
  const auto [E2, H2] = Hold(c.F, c.G, T - delay);
  const MatrixXd z_mid = E1 * z_of_s + H1 * w_before;
  MatrixXd M(ns, ns);
  M.topRows(nz) = E2 * z_mid + H2 * w_after;
  M.bottomRows(m) = U;
  return M;
}

double SampledSpectralRadius(const SampledLoop& loop, double T, double delay) {
  const Eigen::VectorXcd ev =
      Eigen::EigenSolver<MatrixXd>(SampledLoopMap(loop, T, delay), false).eigenvalues();
  return ev.cwiseAbs().maxCoeff();
}

MaxSampleTime FindMaxStableSampleTime(const SampledLoop& loop, double lower, double upper,
                                      int points, std::optional<double> delay, double tolerance) {
  assert(lower > 0.0 && upper > lower && points >= 2 && tolerance > 0.0);
  if (delay) lower = std::max(lower, *delay);
  const auto radius = [&](double T) { return SampledSpectralRadius(loop, T, delay.value_or(0.0)); };
  MaxSampleTime r;
  r.method = fmt::format(
      "spectral radius of the exact sampled loop (matrix exponentials, {}); {} periods "
      "log-spaced in [{:g}, {:g}] s, then bisection on the first crossing of 1 to {:g} relative; "
      "stability between stable scan points is assumed",
      !loop.C                  ? "state feedback"
      : loop.discrete_observer ? "controller on the discrete observer's estimate"
                               : "controller on the Luenberger estimate",
      points, lower, upper, tolerance);
  const auto scan =
      FindLimit(lower, upper, points, tolerance, radius, [](double rho) { return rho < 1.0; });
  r.max_stable_sample_time = scan.limit;
  r.stable_over_scan = scan.holds_over_scan;
  r.scan = scan.scan;
  return r;
}

}  // namespace armctl::linear
