#pragma once

// A [[simulation]]'s reference = { type = "csv", file = "..." }: the samples of the desired
// joint angles, read from a CSV file and fitted by control::FitSplineReference.

#include <cstddef>
#include <filesystem>
#include <string>

#include "armctl/control/reference.hpp"

namespace armctl::scenario::internal {

/// The largest magnitude of a reference file's value (a time, an angle, a velocity or an
/// acceleration): beyond any arm's, and small enough that the spline's sums stay finite.
inline constexpr double kMaxReferenceValue = 1e9;

/// The largest reference file armctl reads.
inline constexpr std::size_t kMaxReferenceFileBytes = std::size_t{256} << 20;  ///< 256 MiB

/// The spline through the file's samples. Its header names the columns (any order): t (s,
/// strictly increasing) and q1..qn (rad) required, dq1..dqn (rad/s) all or none, ddq1..ddqn
/// (rad/s^2) all or none and only with dq; other columns are ignored (a run's CSV has them).
/// At least 2 and at most control::kMaxReferenceSamples rows, every value within
/// +-kMaxReferenceValue. @throws io::CsvError naming the file, line and column.
control::SplineReference ReadReferenceFile(const std::filesystem::path& path, int joints);

/// The same for the file's text (`source` names it in messages and in the result).
control::SplineReference ParseReferenceCsv(std::string_view text, const std::string& source,
                                           int joints);

}  // namespace armctl::scenario::internal
