#pragma once

// Conversions between Eigen objects and JSON, in the layout every armctl command uses:
// matrices as row-major nested arrays, complex numbers as [re, im].

#include <Eigen/Core>
#include <complex>
#include <nlohmann/json.hpp>
#include <optional>

namespace armctl::io {

/// Row-major nested array [[a11, a12, ...], ...].
/// @throws std::domain_error when an entry is not finite: a NaN is never printed as a result.
nlohmann::json MatrixToJson(const Eigen::Ref<const Eigen::MatrixXd>& M);

/// Flat array. @throws std::domain_error when an entry is not finite.
nlohmann::json VectorToJson(const Eigen::Ref<const Eigen::VectorXd>& v);

/// A per-joint limit: null for none, else an array with null for an unlimited (+inf) entry.
/// @throws std::domain_error when an entry is NaN or -inf.
nlohmann::json LimitToJson(const std::optional<Eigen::VectorXd>& limit);

/// Array of [re, im] pairs. @throws std::domain_error when an entry is not finite.
nlohmann::json ComplexVectorToJson(const Eigen::Ref<const Eigen::VectorXcd>& v);

/// Inverse of MatrixToJson. @throws std::invalid_argument on a ragged or non-numeric array.
Eigen::MatrixXd MatrixFromJson(const nlohmann::json& j);

}  // namespace armctl::io
