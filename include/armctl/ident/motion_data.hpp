#pragma once

// Measured motion of an arm, as armctl identify reads it: a CSV with the header
// t,q1,q2,u1,u2 (s, rad, N m; columns in any order, dq1,dq2 in rad/s optional, other columns
// ignored, as those of the files armctl excite and armctl simulate write), one row per sample
// at a fixed rate. An arm of n joints: t, q1..qn, u1..un, and dq1..dqn or none of them.

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "armctl/io/csv.hpp"

namespace armctl::ident {

/// A motion file that cannot be used: what() is one line naming the file, and the line and
/// column where there is one ("run.csv:12: column u2: not a number").
using DataError = io::CsvError;

struct MotionData {
  std::string source;                        ///< the file, for messages
  Eigen::VectorXd t;                         ///< s, strictly increasing at a fixed rate
  Eigen::MatrixXd q;                         ///< rad, samples x n (the 2-link arm's from upright)
  Eigen::MatrixXd u;                         ///< N m, the joint torques, samples x n
  std::optional<Eigen::MatrixXd> qd;         ///< rad/s, when the file has dq1..dqn
  std::vector<std::string> ignored_columns;  ///< the header's other columns, not read
  double sample_time() const {
    return (t(t.size() - 1) - t(0)) / static_cast<double>(t.size() - 1);
  }
};

/// Bounds on a motion file: a file armctl reads whole.
inline constexpr std::size_t kMaxMotionBytes = std::size_t{512} << 20;  ///< 512 MiB
inline constexpr long kMinMotionSamples = 50;  ///< fewer cannot fit 7 parameters through a filter
/// The spacing of the times may vary by this much (relative) about its mean: a fixed rate.
inline constexpr double kRateTolerance = 0.01;

/// The most joints a motion file has (model::kMaxChainJoints).
inline constexpr int kMaxMotionJoints = 64;

/// Parses CSV text of an arm of `joints` joints. @throws DataError for a missing or repeated
/// column, a column without a name, a field that is not a finite number, a row of the wrong width,
/// times that do not increase or are not at a fixed rate, or fewer than kMinMotionSamples rows.
MotionData ParseMotionCsv(std::string_view text, const std::string& source, int joints = 2);

/// Reads and parses a regular file of at most kMaxMotionBytes. @throws DataError.
MotionData ReadMotionCsv(const std::filesystem::path& path, int joints = 2);

}  // namespace armctl::ident
