#include "armctl/io/json.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace armctl::io {

namespace {

double Finite(double x) {
  if (!std::isfinite(x)) throw std::domain_error("refusing to write a non-finite number");
  return x;
}

}  // namespace

nlohmann::json MatrixToJson(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(Finite(M(i, j)));
    rows.push_back(std::move(row));
  }
  return rows;
}

nlohmann::json VectorToJson(const Eigen::Ref<const Eigen::VectorXd>& v) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(Finite(v(i)));
  return out;
}

nlohmann::json LimitToJson(const std::optional<Eigen::VectorXd>& limit) {
  if (!limit) return nullptr;
  nlohmann::json out = nlohmann::json::array();
  for (const double v : *limit) {
    out.push_back(v == std::numeric_limits<double>::infinity() ? nlohmann::json(nullptr)
                                                               : nlohmann::json(Finite(v)));
  }
  return out;
}

nlohmann::json ComplexVectorToJson(const Eigen::Ref<const Eigen::VectorXcd>& v) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    out.push_back({Finite(v(i).real()), Finite(v(i).imag())});
  }
  return out;
}

Eigen::MatrixXd MatrixFromJson(const nlohmann::json& j) {
  if (!j.is_array()) throw std::invalid_argument("matrix: expected an array of rows");
  const size_t rows = j.size();
  const size_t cols = rows > 0 && j[0].is_array() ? j[0].size() : 0;
  Eigen::MatrixXd M(rows, cols);
  for (size_t r = 0; r < rows; ++r) {
    if (!j[r].is_array() || j[r].size() != cols) {
      throw std::invalid_argument("matrix: rows of unequal length");
    }
    for (size_t c = 0; c < cols; ++c) {
      if (!j[r][c].is_number()) throw std::invalid_argument("matrix: non-numeric entry");
      M(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = j[r][c].get<double>();
    }
  }
  return M;
}

}  // namespace armctl::io
