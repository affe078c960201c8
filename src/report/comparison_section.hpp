#pragma once

// The report's answer to its question: the comparison section (the verdict's axes, scores,
// best strategies, Pareto set and sentences), the thesis's claims checked, and the arm
// animation of the runs.

#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "armctl/report/document.hpp"
#include "armctl/report/verdict.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/simulate.hpp"
#include "armctl/study/strategies.hpp"
#include "thesis_comparison.hpp"

namespace armctl::report::internal {

/// The section with id "recommendation": the strategy to use, how it was chosen (the
/// constraints and their source), and why each other one was left out.
void AddRecommendation(Document& doc, const Verdict& verdict);

/// The section with id "comparison"; `pareto` the drawn Pareto figure, when there is one.
void AddComparison(Document& doc, const Verdict& verdict,
                   const std::optional<Document::FigureRef>& pareto);

/// The claims checklist (section id "claims"), each claim marked with its verdict's word.
/// Nothing without claims.
void AddClaims(Document& doc, const std::vector<Claim>& claims);

/// The claims as the summary's `comparison.thesis_claims`.
nlohmann::json ClaimsJson(const std::vector<Claim>& claims);

/// The CSV path of a run in the report folder: runs/NAME.csv for the scenario's simulations,
/// runs/common/NAME.csv for the comparison's runs (no simulation name holds a '/').
std::string RunCsvPath(const study::SimulationRun& run, bool common);

/// The animation section (id "animation"): every strategy from the first common initial state
/// shown side by side, every other run selectable.
void AddArmPlayer(Document& doc, const scenario::Scenario& s,
                  const std::vector<study::SimulationRun>& runs,
                  const study::CommonStartRuns& starts);

}  // namespace armctl::report::internal
