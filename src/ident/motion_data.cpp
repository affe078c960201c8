#include "armctl/ident/motion_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <vector>

#include "armctl/io/csv.hpp"

namespace armctl::ident {

namespace {

// The columns a motion file of n joints has, in the order MotionData holds them: t, q1..qn,
// u1..un (required), dq1..dqn (optional, all or none).
std::vector<std::string> Columns(int joints) { return io::JointColumns({"q", "u", "dq"}, joints); }

// "t,q1,q2,u1,u2", or "t,q1..q7,u1..u7".
std::string RequiredHeader(int joints) {
  return joints == 2 ? std::string("t,q1,q2,u1,u2") : fmt::format("t,q1..q{0},u1..u{0}", joints);
}

// Where each of Columns(joints) is in the header (-1: absent); the other columns' names go to
// *ignored (a file armctl wrote has more: excite's accelerations, simulate's estimates).
std::vector<int> HeaderColumns(std::string_view header, const std::string& source, int joints,
                               std::vector<std::string>* ignored) {
  const std::vector<std::string> columns = Columns(joints);
  const size_t required = 1 + 2 * static_cast<size_t>(joints);  // t, q, u
  std::vector<std::string> unknown;
  std::vector<int> where = io::CsvHeaderColumns(header, source, columns, &unknown);
  for (size_t c = 0; c < required; ++c) {
    if (where[c] < 0) {
      throw DataError(fmt::format("{}:1: missing column '{}' (the header needs {}{})", source,
                                  columns[c], RequiredHeader(joints),
                                  unknown.empty() ? std::string()
                                                  : fmt::format("; it has {} other, first '{}'",
                                                                unknown.size(), unknown.front())));
    }
  }
  const long velocities = std::count_if(where.begin() + static_cast<long>(required), where.end(),
                                        [](int w) { return w >= 0; });
  if (velocities != 0 && velocities != joints) {
    throw DataError(joints == 2
                        ? fmt::format("{}:1: give both dq1 and dq2, or neither", source)
                        : fmt::format("{}:1: give every dq1..dq{}, or none", source, joints));
  }
  *ignored = std::move(unknown);
  return where;
}

// The times increase at one rate.
void RequireFixedRate(const Eigen::VectorXd& t, const std::string& source) {
  const long n = t.size();
  const double dt = (t(n - 1) - t(0)) / static_cast<double>(n - 1);
  for (long k = 1; k < n; ++k) {
    const double step = t(k) - t(k - 1);
    if (!(step > 0.0)) {
      throw DataError(fmt::format("{}:{}: column t: {} does not increase (after {})", source, k + 2,
                                  t(k), t(k - 1)));
    }
    if (std::abs(step - dt) > kRateTolerance * dt) {
      throw DataError(
          fmt::format("{}:{}: column t: a step of {:.6g} s where the rate is {:.6g} s: "
                      "resample the data to a fixed rate",
                      source, k + 2, step, dt));
    }
  }
}

}  // namespace

MotionData ParseMotionCsv(std::string_view text, const std::string& source, int joints) {
  if (joints < 1 || joints > kMaxMotionJoints) {
    throw DataError(
        fmt::format("{}: an arm of {} joints (1 to {})", source, joints, kMaxMotionJoints));
  }
  const std::vector<std::string_view> lines = io::CsvLines(text);
  if (lines.empty()) {
    throw DataError(fmt::format("{}: empty: no header {}", source, RequiredHeader(joints)));
  }
  MotionData data;
  const std::vector<int> where = HeaderColumns(lines[0], source, joints, &data.ignored_columns);
  const std::vector<std::string> columns = Columns(joints);
  const size_t width = io::CsvFields(lines[0]).size();
  const long n = static_cast<long>(lines.size()) - 1;
  if (n < kMinMotionSamples) {
    throw DataError(fmt::format("{}: {} samples: at least {} are needed to identify the arm",
                                source, n, kMinMotionSamples));
  }
  const bool velocities = where.back() >= 0;
  data.source = source;
  data.t.resize(n);
  data.q.resize(n, joints);
  data.u.resize(n, joints);
  if (velocities) data.qd = Eigen::MatrixXd(n, joints);
  for (long k = 0; k < n; ++k) {
    const long line = k + 2;
    const std::vector<std::string_view> fields = io::CsvFields(lines[static_cast<size_t>(k + 1)]);
    if (fields.size() != width) {
      throw DataError(fmt::format("{}:{}: {} fields where the header has {}", source, line,
                                  fields.size(), width));
    }
    const auto value = [&](int c) {
      return io::CsvNumber(fields[static_cast<size_t>(where[static_cast<size_t>(c)])], source, line,
                           columns[static_cast<size_t>(c)]);
    };
    // In the order of Columns: t, every q, every u, every dq (the first bad field is named).
    data.t(k) = value(0);
    for (int j = 0; j < joints; ++j) data.q(k, j) = value(1 + j);
    for (int j = 0; j < joints; ++j) data.u(k, j) = value(1 + joints + j);
    for (int j = 0; velocities && j < joints; ++j) (*data.qd)(k, j) = value(1 + 2 * joints + j);
  }
  RequireFixedRate(data.t, source);
  return data;
}

MotionData ReadMotionCsv(const std::filesystem::path& path, int joints) {
  return ParseMotionCsv(io::ReadBoundedFile(path, kMaxMotionBytes), path.string(), joints);
}

}  // namespace armctl::ident
