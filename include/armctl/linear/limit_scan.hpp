#pragma once

// The search both sample-period analyses share: the largest x in [lower, upper] up to which a
// property holds, found on a log-spaced grid and refined by bisection on the first loss.

#include <cassert>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

namespace armctl::linear {

template <typename Value>
struct LimitScan {
  /// The largest grid or bisection point where the property held before the first loss;
  /// nullopt when it fails at `lower`; `upper` when it holds on the whole grid.
  std::optional<double> limit;
  /// The smallest point found where it fails (`lower`, or the bisection's upper end); nullopt
  /// when it holds on the whole grid.
  std::optional<double> first_loss;
  bool holds_over_scan = false;
  std::vector<std::pair<double, Value>> scan;  ///< (x, evaluate(x)) on the grid, x increasing
  int evaluations = 0;
};

/// Scans `points` values log-spaced over [lower, upper] (0 < lower < upper, points >= 2), then
/// bisects (geometric midpoints) between the last point that holds and the first that does not,
/// to a relative `tolerance`. `holds(evaluate(x))` is the property. Points between two that
/// hold are assumed to hold.
template <typename Evaluate, typename Holds>
auto FindLimit(double lower, double upper, int points, double tolerance, const Evaluate& evaluate,
               const Holds& holds) {
  assert(lower > 0.0 && upper > lower && points >= 2 && tolerance > 0.0);
  using Value = decltype(evaluate(lower));
  LimitScan<Value> out;
  const auto value = [&](double x) {
    ++out.evaluations;
    return evaluate(x);
  };
  for (int i = 0; i < points; ++i) {
    const double x = lower * std::pow(upper / lower, static_cast<double>(i) / (points - 1));
    out.scan.emplace_back(x, value(x));
    if (holds(out.scan.back().second)) continue;
    if (i == 0) {
      out.first_loss = x;
      return out;
    }
    double lo = out.scan[static_cast<size_t>(i - 1)].first, hi = x;
    while (hi - lo > tolerance * hi) {
      const double mid = std::sqrt(lo * hi);
      (holds(value(mid)) ? lo : hi) = mid;
    }
    out.limit = lo;
    out.first_loss = hi;
    return out;
  }
  out.holds_over_scan = true;
  out.limit = upper;
  return out;
}

}  // namespace armctl::linear
