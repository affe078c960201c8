#include "armctl/lmi/expression.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace armctl::lmi {

namespace {

void RequireSameShape(const AffineExpr& a, const AffineExpr& b, const char* op) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    throw std::invalid_argument(fmt::format("LMI expression {}: {}x{} and {}x{} do not fit", op,
                                            a.rows(), a.cols(), b.rows(), b.cols()));
  }
}

// Merges two sorted term lists, adding s * (coefficients of b) into a.
std::vector<AffineExpr::Term> Merge(const std::vector<AffineExpr::Term>& a,
                                    const std::vector<AffineExpr::Term>& b, double s) {
  std::vector<AffineExpr::Term> out;
  out.reserve(a.size() + b.size());
  size_t i = 0, j = 0;
  while (i < a.size() || j < b.size()) {
    if (j == b.size() || (i < a.size() && a[i].var < b[j].var)) {
      out.push_back(a[i++]);
    } else if (i == a.size() || b[j].var < a[i].var) {
      out.push_back({b[j].var, s * b[j].coeff});
      ++j;
    } else {
      out.push_back({a[i].var, a[i].coeff + s * b[j].coeff});
      ++i;
      ++j;
    }
  }
  return out;
}

}  // namespace

AffineExpr::AffineExpr(const Eigen::MatrixXd& constant) : constant_(constant) {}

AffineExpr::AffineExpr(const SymmetricVariable& X) : constant_(Eigen::MatrixXd::Zero(X.n, X.n)) {
  // Scalars in the order (0,0), (1,0), (1,1), (2,0), ...: E_ab + E_ba.
  int k = X.first;
  terms_.reserve(static_cast<size_t>(X.n * (X.n + 1) / 2));
  for (int a = 0; a < X.n; ++a) {
    for (int b = 0; b <= a; ++b) {
      Eigen::MatrixXd E = Eigen::MatrixXd::Zero(X.n, X.n);
      E(a, b) = E(b, a) = 1.0;
      terms_.push_back({k++, std::move(E)});
    }
  }
}

AffineExpr::AffineExpr(const MatrixVariable& W) : constant_(Eigen::MatrixXd::Zero(W.rows, W.cols)) {
  int k = W.first;
  terms_.reserve(static_cast<size_t>(W.rows) * static_cast<size_t>(W.cols));
  for (int c = 0; c < W.cols; ++c) {
    for (int r = 0; r < W.rows; ++r) {
      Eigen::MatrixXd E = Eigen::MatrixXd::Zero(W.rows, W.cols);
      E(r, c) = 1.0;
      terms_.push_back({k++, std::move(E)});
    }
  }
}

AffineExpr::AffineExpr(const ScalarVariable& s) : constant_(Eigen::MatrixXd::Zero(1, 1)) {
  terms_.push_back({s.index, Eigen::MatrixXd::Ones(1, 1)});
}

Eigen::MatrixXd AffineExpr::Evaluate(const Eigen::Ref<const Eigen::VectorXd>& v) const {
  Eigen::MatrixXd F = constant_;
  for (const Term& t : terms_) F += v(t.var) * t.coeff;
  return F;
}

AffineExpr& AffineExpr::operator+=(const AffineExpr& other) {
  RequireSameShape(*this, other, "+");
  constant_ += other.constant_;
  terms_ = Merge(terms_, other.terms_, 1.0);
  return *this;
}

AffineExpr& AffineExpr::operator-=(const AffineExpr& other) {
  RequireSameShape(*this, other, "-");
  constant_ -= other.constant_;
  terms_ = Merge(terms_, other.terms_, -1.0);
  return *this;
}

AffineExpr& AffineExpr::operator*=(double s) {
  constant_ *= s;
  for (Term& t : terms_) t.coeff *= s;
  return *this;
}

AffineExpr operator+(AffineExpr a, const AffineExpr& b) { return a += b; }
AffineExpr operator-(AffineExpr a, const AffineExpr& b) { return a -= b; }
AffineExpr operator-(AffineExpr a) { return a *= -1.0; }
AffineExpr operator*(double s, AffineExpr e) { return e *= s; }
AffineExpr operator*(AffineExpr e, double s) { return e *= s; }

AffineExpr operator*(const Eigen::MatrixXd& L, const AffineExpr& e) {
  if (L.cols() != e.rows()) {
    throw std::invalid_argument(fmt::format("LMI expression product: {}x{} times {}x{}", L.rows(),
                                            L.cols(), e.rows(), e.cols()));
  }
  AffineExpr out;
  out.constant_ = L * e.constant_;
  out.terms_.reserve(e.terms_.size());
  for (const auto& t : e.terms_) out.terms_.push_back({t.var, L * t.coeff});
  return out;
}

AffineExpr operator*(const AffineExpr& e, const Eigen::MatrixXd& R) {
  if (e.cols() != R.rows()) {
    throw std::invalid_argument(fmt::format("LMI expression product: {}x{} times {}x{}", e.rows(),
                                            e.cols(), R.rows(), R.cols()));
  }
  AffineExpr out;
  out.constant_ = e.constant_ * R;
  out.terms_.reserve(e.terms_.size());
  for (const auto& t : e.terms_) out.terms_.push_back({t.var, t.coeff * R});
  return out;
}

AffineExpr operator*(const ScalarVariable& s, const Eigen::MatrixXd& M) {
  AffineExpr out;
  out.constant_ = Eigen::MatrixXd::Zero(M.rows(), M.cols());
  out.terms_.push_back({s.index, M});
  return out;
}

AffineExpr Transpose(const AffineExpr& e) {
  AffineExpr out;
  out.constant_ = e.constant_.transpose();
  out.terms_.reserve(e.terms_.size());
  for (const auto& t : e.terms_) out.terms_.push_back({t.var, t.coeff.transpose()});
  return out;
}

AffineExpr Block(const std::vector<std::vector<AffineExpr>>& blocks) {
  if (blocks.empty() || blocks[0].empty()) throw std::invalid_argument("Block: no blocks");
  const size_t nr = blocks.size(), nc = blocks[0].size();
  std::vector<Eigen::Index> row_size(nr), col_size(nc), row_at(nr + 1, 0), col_at(nc + 1, 0);
  for (size_t i = 0; i < nr; ++i) {
    if (blocks[i].size() != nc) throw std::invalid_argument("Block: rows of unequal length");
    row_size[i] = blocks[i][0].rows();
    row_at[i + 1] = row_at[i] + row_size[i];
  }
  for (size_t j = 0; j < nc; ++j) {
    col_size[j] = blocks[0][j].cols();
    col_at[j + 1] = col_at[j] + col_size[j];
  }
  AffineExpr out;
  out.constant_ = Eigen::MatrixXd::Zero(row_at[nr], col_at[nc]);
  for (size_t i = 0; i < nr; ++i) {
    for (size_t j = 0; j < nc; ++j) {
      const AffineExpr& b = blocks[i][j];
      if (b.rows() != row_size[i] || b.cols() != col_size[j]) {
        throw std::invalid_argument(fmt::format("Block ({}, {}) is {}x{}, expected {}x{}", i, j,
                                                b.rows(), b.cols(), row_size[i], col_size[j]));
      }
      // Place the block into a zero expression of the full size, then add.
      AffineExpr placed;
      placed.constant_ = Eigen::MatrixXd::Zero(row_at[nr], col_at[nc]);
      placed.constant_.block(row_at[i], col_at[j], row_size[i], col_size[j]) = b.constant_;
      placed.terms_.reserve(b.terms_.size());
      for (const auto& t : b.terms_) {
        Eigen::MatrixXd c = Eigen::MatrixXd::Zero(row_at[nr], col_at[nc]);
        c.block(row_at[i], col_at[j], row_size[i], col_size[j]) = t.coeff;
        placed.terms_.push_back({t.var, std::move(c)});
      }
      out += placed;
    }
  }
  return out;
}

AffineExpr Trace(const AffineExpr& e) {
  if (e.rows() != e.cols()) throw std::invalid_argument("Trace: expression is not square");
  // tr(F0 + sum v_k F_k) = tr(F0) + sum v_k tr(F_k).
  AffineExpr result(Eigen::MatrixXd::Constant(1, 1, e.constant().trace()));
  for (const auto& t : e.terms()) {
    result +=
        ScalarVariable{t.var} * Eigen::MatrixXd(Eigen::MatrixXd::Constant(1, 1, t.coeff.trace()));
  }
  return result;
}

namespace {

void RequireZero(int zero) {
  if (zero != 0) throw std::invalid_argument("an LMI compares an expression with 0");
}

}  // namespace

LmiConstraint operator>(const AffineExpr& a, int zero) {
  RequireZero(zero);
  return {a, true, ""};
}
LmiConstraint operator>=(const AffineExpr& a, int zero) {
  RequireZero(zero);
  return {a, false, ""};
}
LmiConstraint operator<(const AffineExpr& a, int zero) {
  RequireZero(zero);
  return {-a, true, ""};
}
LmiConstraint operator<=(const AffineExpr& a, int zero) {
  RequireZero(zero);
  return {-a, false, ""};
}
LmiConstraint operator>(const AffineExpr& a, const AffineExpr& b) { return {a - b, true, ""}; }
LmiConstraint operator>=(const AffineExpr& a, const AffineExpr& b) { return {a - b, false, ""}; }
LmiConstraint operator<(const AffineExpr& a, const AffineExpr& b) { return {b - a, true, ""}; }
LmiConstraint operator<=(const AffineExpr& a, const AffineExpr& b) { return {b - a, false, ""}; }

}  // namespace armctl::lmi
