#include "armctl/linear/analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "armctl/linalg/decompositions.hpp"

namespace armctl::linear {

namespace {

void CheckPair(const Eigen::Ref<const Eigen::MatrixXd>& A,
               const Eigen::Ref<const Eigen::MatrixXd>& B, const char* name) {
  if (A.rows() != A.cols() || A.rows() == 0) {
    throw std::invalid_argument(
        fmt::format("A must be square and non-empty (got {}x{})", A.rows(), A.cols()));
  }
  if (B.rows() != A.rows() || B.cols() == 0) {
    throw std::invalid_argument(
        fmt::format("{} must have {} rows and at least one column (got "
                    "{}x{})",
                    name, A.rows(), B.rows(), B.cols()));
  }
}

// PBH rank test of [A - lambda I, B] at each eigenvalue of A.
std::vector<PbhEigenvalueTest> PbhTests(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                        double relative_tolerance) {
  const Eigen::VectorXcd eig = A.eigenvalues();
  std::vector<PbhEigenvalueTest> tests;
  tests.reserve(static_cast<size_t>(A.rows()));
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    tests.push_back(PbhTestAt(A, B, eig(i), relative_tolerance));
  }
  return tests;
}

StructuralTest Analyze(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::MatrixXd kalman,
                       const StructuralOptions& options, const char* property) {
  StructuralTest result;
  result.matrix = std::move(kalman);
  result.rank = NumericalRank(result.matrix);
  const int n = static_cast<int>(A.rows());
  result.full_rank = result.rank.rank == n;
  result.pbh = PbhTests(A, B, options.pbh_relative_tolerance);
  result.pbh_passes = true;
  for (const PbhEigenvalueTest& t : result.pbh) result.pbh_passes = result.pbh_passes && t.passes;

  const Eigen::VectorXd& sv = result.rank.singular_values;
  const double ratio = sv(sv.size() - 1) / sv(0);
  if (result.full_rank && ratio < options.weak_rank_warning_ratio) {
    result.warnings.push_back(fmt::format(
        "{} matrix has full rank but sigma_min/sigma_max = {:.3g}: nearly rank deficient", property,
        ratio));
  }
  if (result.full_rank != result.pbh_passes) {
    result.warnings.push_back(fmt::format(
        "Kalman rank test ({}) and PBH test ({}) disagree on {}: the model is close to losing it",
        result.full_rank ? "full" : "deficient", result.pbh_passes ? "passes" : "fails", property));
  }
  return result;
}

}  // namespace

PbhEigenvalueTest PbhTestAt(const Eigen::Ref<const Eigen::MatrixXd>& A,
                            const Eigen::Ref<const Eigen::MatrixXd>& B,
                            const std::complex<double>& lambda, double relative_tolerance) {
  // Real eigenvalues are tested in real arithmetic (several times cheaper than the complex SVD).
  const Eigen::Index n = A.rows();
  Eigen::MatrixXd AB(n, n + B.cols());
  AB << A, B;
  const double scale = std::max(AB.norm(), std::numeric_limits<double>::min());
  PbhEigenvalueTest t;
  t.eigenvalue = lambda;
  if (lambda.imag() == 0.0) {
    Eigen::MatrixXd pencil = AB;
    pencil.leftCols(n).diagonal().array() -= lambda.real();
    t.min_singular_value = pencil.jacobiSvd().singularValues()(n - 1);
  } else {
    Eigen::MatrixXcd pencil = AB.cast<std::complex<double>>();
    pencil.leftCols(n).diagonal().array() -= lambda;
    t.min_singular_value = pencil.jacobiSvd().singularValues()(n - 1);
  }
  t.relative_min_singular_value = t.min_singular_value / scale;
  t.passes = t.relative_min_singular_value > relative_tolerance;
  return t;
}

std::vector<PbhEigenvalueTest> PbhControllabilityTests(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                                       const Eigen::Ref<const Eigen::MatrixXd>& B,
                                                       double relative_tolerance) {
  CheckPair(A, B, "B");
  return PbhTests(A, B, relative_tolerance);
}

RankInfo NumericalRank(const Eigen::Ref<const Eigen::MatrixXd>& M,
                       std::optional<double> tolerance) {
  RankInfo info;
  info.singular_values = M.jacobiSvd().singularValues();
  const double sigma_max = info.singular_values.size() > 0 ? info.singular_values(0) : 0.0;
  info.tolerance = tolerance.value_or(static_cast<double>(std::max(M.rows(), M.cols())) *
                                      std::numeric_limits<double>::epsilon() * sigma_max);
  info.rank = 0;
  for (Eigen::Index i = 0; i < info.singular_values.size(); ++i) {
    if (info.singular_values(i) > info.tolerance) ++info.rank;
  }
  return info;
}

Eigen::MatrixXd ControllabilityMatrix(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                      const Eigen::Ref<const Eigen::MatrixXd>& B) {
  CheckPair(A, B, "B");
  const Eigen::Index n = A.rows();
  const Eigen::Index m = B.cols();
  Eigen::MatrixXd P(n, n * m);
  Eigen::MatrixXd block = B;
  for (Eigen::Index k = 0; k < n; ++k) {
    P.middleCols(k * m, m) = block;
    block = A * block;
  }
  return P;
}

Eigen::MatrixXd ObservabilityMatrix(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                    const Eigen::Ref<const Eigen::MatrixXd>& C) {
  if (C.cols() != A.cols()) {
    throw std::invalid_argument(
        fmt::format("C must have {} columns (got {}x{})", A.cols(), C.rows(), C.cols()));
  }
  return ControllabilityMatrix(A.transpose(), C.transpose()).transpose();
}

StructuralTest AnalyzeControllability(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                      const Eigen::Ref<const Eigen::MatrixXd>& B,
                                      const StructuralOptions& options) {
  return Analyze(A, B, ControllabilityMatrix(A, B), options, "controllability");
}

StructuralTest AnalyzeObservability(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                    const Eigen::Ref<const Eigen::MatrixXd>& C,
                                    const StructuralOptions& options) {
  Eigen::MatrixXd kalman = ObservabilityMatrix(A, C);
  return Analyze(A.transpose(), C.transpose(), std::move(kalman), options, "observability");
}

std::string FormatComplex(const std::complex<double>& z) {
  if (z.imag() == 0.0) return fmt::format("{:.6g}", z.real());
  return fmt::format("{:.6g}{:+.6g}j", z.real(), z.imag());
}

std::string FormatComplexList(const Eigen::Ref<const Eigen::VectorXcd>& v) {
  std::string out;
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i > 0 ? ", " : "") + FormatComplex(v(i));
  return out;
}

std::string FormatMatrix(const std::string& label, const Eigen::Ref<const Eigen::MatrixXd>& M,
                         int precision) {
  std::vector<std::string> cells(static_cast<size_t>(M.size()));
  size_t width = 1;
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      std::string& c = cells[static_cast<size_t>(i * M.cols() + j)];
      const double v = M(i, j);
      c = std::abs(v) >= 1e7 || (v != 0.0 && std::abs(v) < std::pow(10.0, -precision))
              ? fmt::format("{:.{}e}", v, std::max(precision, 3))
              : fmt::format("{:.{}f}", v, precision);
      width = std::max(width, c.size());
    }
  }
  std::string out = fmt::format("{} ({}x{}):\n", label, M.rows(), M.cols());
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    out += " ";
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      out += fmt::format(" {:>{}}", cells[static_cast<size_t>(i * M.cols() + j)], width);
    }
    out += "\n";
  }
  return out;
}

}  // namespace armctl::linear
