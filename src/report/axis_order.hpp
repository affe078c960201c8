#pragma once

// How two values on a comparison axis compare: the verdict's and the recommendation's one rule
// (values within 1e-9 relative are ties; +infinity ties only with itself).

#include <algorithm>
#include <cmath>

#include "armctl/report/verdict.hpp"

namespace armctl::report::internal {

inline constexpr double kTieTolerance = 1e-9;

inline bool Tie(double a, double b) {
  if (a == b) return true;  // also both infinite
  if (std::isinf(a) || std::isinf(b)) return false;
  return std::abs(a - b) <= kTieTolerance * std::max(std::abs(a), std::abs(b));
}

/// a is strictly better than b on the axis.
inline bool Better(const Axis& axis, double a, double b) {
  if (Tie(a, b)) return false;
  return axis.higher_is_better ? a > b : a < b;
}

}  // namespace armctl::report::internal
