#include "armctl/fuzzy/sampled_pdc.hpp"

#include <cassert>
#include <cmath>

#include "armctl/linear/discretization.hpp"
#include "armctl/linear/limit_scan.hpp"

namespace armctl::fuzzy {

using Eigen::MatrixXd;

lmi::LmiResult CertifySampledPdc(const TsModel& model,
                                 const std::vector<Eigen::Matrix<double, 2, 4>>& F, double T,
                                 const lmi::LmiOptions& options) {
  assert(static_cast<int>(F.size()) == model.rules() && T > 0.0);
  const size_t r = F.size();
  // The discretised vertices, and the closed-loop ones G_ij = Phi_i - Gamma_i F_j.
  std::vector<linear::DiscreteModel> zoh;
  zoh.reserve(r);
  for (const Vertex& v : model.vertices()) zoh.push_back(linear::ZeroOrderHold(v.A, v.B, T));
  const auto G = [&](size_t i, size_t j) -> MatrixXd { return zoh[i].Ad - zoh[i].Bd * F[j]; };

  lmi::LmiProblem p;
  const auto P = p.NewSymmetric(4, "P");
  const lmi::AffineExpr Pe(P);
  p.Add(Pe > 0, "P > 0");
  for (size_t i = 0; i < r; ++i) {
    const MatrixXd Gii = G(i, i);
    p.Add(Gii.transpose() * Pe * Gii - Pe < 0, "G_ii' P G_ii - P < 0");
    for (size_t j = i + 1; j < r; ++j) {
      const MatrixXd S = 0.5 * (G(i, j) + G(j, i));
      p.Add(S.transpose() * Pe * S - Pe <= 0, "S_ij' P S_ij - P <= 0");
    }
  }
  return lmi::Solve(p, options);
}

SampledPdcLimit FindMaxCertifiedSampleTime(const TsModel& model,
                                           const std::vector<Eigen::Matrix<double, 2, 4>>& F,
                                           double lower, double upper, int points, double tolerance,
                                           const lmi::LmiOptions& options) {
  const auto scan = linear::FindLimit(
      lower, upper, points, tolerance,
      [&](double T) { return CertifySampledPdc(model, F, T, options).ok(); },
      [](bool certified) { return certified; });
  SampledPdcLimit out;
  out.max_certified_sample_time = scan.limit;
  out.certified_over_scan = scan.holds_over_scan;
  out.scan = scan.scan;
  out.solves = scan.evaluations;
  return out;
}

}  // namespace armctl::fuzzy
