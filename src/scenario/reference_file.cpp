#include "scenario/reference_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "armctl/io/csv.hpp"

namespace armctl::scenario::internal {

namespace {

// How many of the n columns from `first` the header has: all, none, or a CsvError.
bool AllOrNone(const std::vector<int>& where, int first, int joints, const std::string& source,
               const char* prefix) {
  const long present = std::count_if(where.begin() + first, where.begin() + first + joints,
                                     [](int w) { return w >= 0; });
  if (present != 0 && present != joints) {
    throw io::CsvError(
        fmt::format("{}:1: give every {}1..{}{}, or none", source, prefix, prefix, joints));
  }
  return present == joints;
}

// The times increase strictly (a spline has one value at each).
void RequireIncreasing(const Eigen::VectorXd& t, const std::string& source) {
  for (Eigen::Index k = 1; k < t.size(); ++k) {
    if (!(t(k) > t(k - 1))) {
      throw io::CsvError(fmt::format("{}:{}: column t: {} does not increase (after {})", source,
                                     k + 2, t(k), t(k - 1)));
    }
  }
}

// Every value within +-kMaxReferenceValue: the spline's sums stay finite in doubles.
void RequireBounded(const Eigen::MatrixXd& values, const std::string& source,
                    const std::vector<std::string>& columns) {
  for (Eigen::Index k = 0; k < values.rows(); ++k) {
    for (Eigen::Index c = 0; c < values.cols(); ++c) {
      if (!(std::abs(values(k, c)) <= kMaxReferenceValue)) {
        throw io::CsvError(fmt::format("{}:{}: column {}: {} is beyond +-{:g}", source, k + 2,
                                       columns[static_cast<size_t>(c)], values(k, c),
                                       kMaxReferenceValue));
      }
    }
  }
}

}  // namespace

control::SplineReference ParseReferenceCsv(std::string_view text, const std::string& source,
                                           int joints) {
  // t, q1..qn, dq1..dqn, ddq1..ddqn: the columns in the order the reader holds them.
  const std::vector<std::string> columns = io::JointColumns({"q", "dq", "ddq"}, joints);
  const std::vector<std::string_view> lines =
      io::CsvLines(text, static_cast<size_t>(control::kMaxReferenceSamples) + 1);
  if (lines.empty())
    throw io::CsvError(fmt::format("{}: empty: no header t,q1..q{}", source, joints));
  std::vector<std::string> others;
  const std::vector<int> where = io::CsvHeaderColumns(lines[0], source, columns, &others);
  for (int c = 0; c <= joints; ++c) {
    if (where[static_cast<size_t>(c)] < 0) {
      throw io::CsvError(fmt::format("{}:1: missing column '{}' (the header needs t,q1..q{})",
                                     source, columns[static_cast<size_t>(c)], joints));
    }
  }
  const bool velocities = AllOrNone(where, 1 + joints, joints, source, "dq");
  const bool accelerations = AllOrNone(where, 1 + 2 * joints, joints, source, "ddq");
  if (accelerations && !velocities) {
    throw io::CsvError(fmt::format("{}:1: accelerations ddq need the velocities dq too", source));
  }
  const auto rows = static_cast<Eigen::Index>(lines.size()) - 1;
  if (rows < 2 || rows > control::kMaxReferenceSamples) {
    throw io::CsvError(fmt::format("{}: {} samples: a reference has 2 to {}", source,
                                   rows > control::kMaxReferenceSamples
                                       ? fmt::format("more than {}", control::kMaxReferenceSamples)
                                       : std::to_string(rows),
                                   control::kMaxReferenceSamples));
  }
  const size_t width = io::CsvFields(lines[0]).size();
  const int read =
      1 + joints * (1 + static_cast<int>(velocities) + static_cast<int>(accelerations));
  Eigen::MatrixXd values(rows, read);  // t, q, dq, ddq in the order of Columns
  for (Eigen::Index k = 0; k < rows; ++k) {
    const long line = static_cast<long>(k) + 2;
    const std::vector<std::string_view> fields = io::CsvFields(lines[static_cast<size_t>(k + 1)]);
    if (fields.size() != width) {
      throw io::CsvError(fmt::format("{}:{}: {} fields where the header has {}", source, line,
                                     fields.size(), width));
    }
    for (int c = 0; c < read; ++c) {
      const auto column = static_cast<size_t>(c);
      values(k, c) =
          io::CsvNumber(fields[static_cast<size_t>(where[column])], source, line, columns[column]);
    }
  }
  RequireBounded(values, source, columns);
  const Eigen::VectorXd t = values.col(0);
  RequireIncreasing(t, source);
  std::optional<Eigen::MatrixXd> qd, qdd;
  if (velocities) qd = values.middleCols(1 + joints, joints);
  if (accelerations) qdd = values.middleCols(1 + 2 * joints, joints);
  control::SplineReference r =
      control::FitSplineReference(source, t, values.middleCols(1, joints), qd, qdd);
  if (!r.coefficients.allFinite()) {
    throw io::CsvError(
        fmt::format("{}: the spline through the samples is not finite in doubles (times too "
                    "close, or their spacings too far apart)",
                    source));
  }
  return r;
}

control::SplineReference ReadReferenceFile(const std::filesystem::path& path, int joints) {
  return ParseReferenceCsv(io::ReadBoundedFile(path, kMaxReferenceFileBytes), path.string(),
                           joints);
}

}  // namespace armctl::scenario::internal
