// The "lqr" kind's keys: Q and R (and N for controllers), for lqr(A, B, Q, R, N) or the dual
// observer design with C.

#include "strategies/scenario.hpp"

#include <algorithm>

#include "armctl/linalg/decompositions.hpp"
#include "scenario/toml_text.hpp"

namespace armctl::scenario::kinds {

// Symmetric positive (semi)definite, checked at load time so a bad weight is a bad input.
void RequireSymmetricDefinite(TableReader& reader, std::string_view key, const Eigen::MatrixXd& M,
                              bool strictly) {
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff());
  if ((M - M.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
    reader.Fail(key, "must be symmetric");
  }
  const double lo =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M, Eigen::EigenvaluesOnly).eigenvalues()(0);
  if (strictly ? !(lo > 0.0) : lo < -1e-12 * scale) {
    reader.Fail(key, fmt::format("must be positive {}definite (smallest eigenvalue {:.3g})",
                                 strictly ? "" : "semi", lo));
  }
}

KindRules Rules(Tag<LqrSpec>, Role role) {
  if (role == Role::kController) return {"lqr", {"at", "Q", "R", "N"}, false, true};
  return {"lqr", {"at", "Q", "R"}, false, true};
}

LqrSpec Read(TableReader& reader, Tag<LqrSpec>, const ReadContext& context) {
  const int weight_size = context.role == Role::kController ? context.inputs() : context.outputs();
  LqrSpec spec;
  auto Q = reader.SquareOrDiagonal("Q", context.states());
  if (!Q) reader.Fail("Q", "required for type \"lqr\"");
  RequireSymmetricDefinite(reader, "Q", *Q, false);
  auto R = reader.SquareOrDiagonal("R", weight_size);
  if (!R) reader.Fail("R", "required for type \"lqr\"");
  RequireSymmetricDefinite(reader, "R", *R, true);
  spec.Q = *Q;
  spec.R = *R;
  if (context.role == Role::kController)
    spec.N = reader.Matrix("N", context.states(), context.inputs());
  return spec;
}

std::string ToToml(const LqrSpec& spec) {
  using internal::MatrixToToml;
  std::string out = fmt::format("Q = {}\nR = {}\n", MatrixToToml(spec.Q), MatrixToToml(spec.R));
  if (spec.N) out += fmt::format("N = {}\n", MatrixToToml(*spec.N));
  return out;
}

}  // namespace armctl::scenario::kinds
