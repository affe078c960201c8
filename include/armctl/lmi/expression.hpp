#pragma once

// Affine matrix expressions in decision variables, written the way LMIs are on paper:
//
//   lmi::LmiProblem p;
//   auto X = p.NewSymmetric(4, "X");
//   auto W = p.NewMatrix(2, 4, "W");
//   p.Add(X * A.transpose() + A * X - B * W - Transpose(B * W) + 2 * alpha * X < 0);
//   p.Add(Block({{X, Transpose(W)}, {W, Constant(mu * mu * I2)}}) > 0);
//
// An expression is F0 + sum_k v_k F_k over the scalar decision variables v_k; only the
// variables that appear are stored (sparse in the variables, dense in the small matrix).

#include <Eigen/Core>
#include <string>
#include <vector>

namespace armctl::lmi {

/// A symmetric n x n matrix variable: n (n + 1) / 2 scalars from index `first`.
struct SymmetricVariable {
  int first = 0;
  int n = 0;
};

/// A full rows x cols matrix variable: rows * cols scalars from index `first` (column-major).
struct MatrixVariable {
  int first = 0;
  int rows = 0;
  int cols = 0;
};

/// One scalar variable.
struct ScalarVariable {
  int index = 0;
};

class AffineExpr {
 public:
  /// One coefficient: the matrix multiplying scalar variable `var`.
  struct Term {
    int var;
    Eigen::MatrixXd coeff;
  };

  AffineExpr() = default;
  /// A constant (explicit: a plain matrix product must stay a matrix product).
  explicit AffineExpr(const Eigen::MatrixXd& constant);
  AffineExpr(const SymmetricVariable& X);  // NOLINT
  AffineExpr(const MatrixVariable& W);     // NOLINT
  AffineExpr(const ScalarVariable& s);     // NOLINT: a 1 x 1 expression

  Eigen::Index rows() const { return constant_.rows(); }
  Eigen::Index cols() const { return constant_.cols(); }
  const Eigen::MatrixXd& constant() const { return constant_; }
  const std::vector<Term>& terms() const { return terms_; }  ///< sorted by var

  /// The value at the decision vector v.
  Eigen::MatrixXd Evaluate(const Eigen::Ref<const Eigen::VectorXd>& v) const;

  AffineExpr& operator+=(const AffineExpr& other);
  AffineExpr& operator-=(const AffineExpr& other);
  AffineExpr& operator*=(double s);

  friend AffineExpr operator*(const Eigen::MatrixXd& L, const AffineExpr& e);
  friend AffineExpr operator*(const AffineExpr& e, const Eigen::MatrixXd& R);
  friend AffineExpr Transpose(const AffineExpr& e);
  friend AffineExpr Block(const std::vector<std::vector<AffineExpr>>& blocks);
  friend AffineExpr operator*(const ScalarVariable& s, const Eigen::MatrixXd& M);

 private:
  Eigen::MatrixXd constant_;
  std::vector<Term> terms_;
};

/// A constant expression.
inline AffineExpr Constant(const Eigen::MatrixXd& M) { return AffineExpr(M); }

AffineExpr operator+(AffineExpr a, const AffineExpr& b);
AffineExpr operator-(AffineExpr a, const AffineExpr& b);
AffineExpr operator-(AffineExpr a);
AffineExpr operator*(double s, AffineExpr e);
AffineExpr operator*(AffineExpr e, double s);
/// L e: L constant (rows(L) x rows(e)).
AffineExpr operator*(const Eigen::MatrixXd& L, const AffineExpr& e);
/// e R: R constant.
AffineExpr operator*(const AffineExpr& e, const Eigen::MatrixXd& R);
/// s M: a scalar variable times a constant matrix (e.g. t I).
AffineExpr operator*(const ScalarVariable& s, const Eigen::MatrixXd& M);
AffineExpr Transpose(const AffineExpr& e);
/// A block matrix; blocks in a row share their row count, blocks in a column their columns.
/// @throws std::invalid_argument when they do not fit.
AffineExpr Block(const std::vector<std::vector<AffineExpr>>& blocks);
/// tr(e), a 1 x 1 expression (for objectives).
AffineExpr Trace(const AffineExpr& e);

/// A linear matrix inequality F(v) > 0 (strict) or F(v) >= 0, with F symmetric.
struct LmiConstraint {
  AffineExpr F;
  bool strict = true;
  std::string name;
};

/// a > 0, a >= 0, a < 0, a <= 0 (the right-hand side must be the literal 0), and a > b etc.
LmiConstraint operator>(const AffineExpr& a, int zero);
LmiConstraint operator>=(const AffineExpr& a, int zero);
LmiConstraint operator<(const AffineExpr& a, int zero);
LmiConstraint operator<=(const AffineExpr& a, int zero);
LmiConstraint operator>(const AffineExpr& a, const AffineExpr& b);
LmiConstraint operator>=(const AffineExpr& a, const AffineExpr& b);
LmiConstraint operator<(const AffineExpr& a, const AffineExpr& b);
LmiConstraint operator<=(const AffineExpr& a, const AffineExpr& b);

}  // namespace armctl::lmi
