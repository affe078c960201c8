#pragma once

// The report of a [robot] scenario (issue 37): what armctl reproduce writes for an arm of n
// joints. Its designs and runs, with the arm's table, a figure per run, the engines' agreement,
// the sampled regions of attraction, robustness over [uncertainty], the sample periods and the
// 3-D animation; the 2-link arm's other studies (sweep, certified regions, the comparison,
// identification) are not made on a robot yet, and the report says so.

#include <functional>
#include <string>

#include "armctl/report/reproduce.hpp"
#include "armctl/scenario/scenario.hpp"

namespace armctl::report::internal {

/// Reproduce for a scenario with a [robot] (scenario.robot set): the same folder contract
/// (staged, swapped into place; report.md, report.html, summary.json, figures/, runs/).
ReproduceResult ReproduceRobot(const scenario::Scenario& scenario, const ReproduceOptions& options,
                               const std::function<void(const std::string&)>& say);

}  // namespace armctl::report::internal
