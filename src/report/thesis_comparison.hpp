#pragma once

// Everything in the report that compares with the thesis: its printed numbers, its figure
// captions, its claims and armctl's departures from it. Each part appears only where the
// scenario has what it compares (the thesis's arm, a design specified as the thesis's), so a
// report on another scenario compares with nothing it does not have.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "armctl/report/document.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/simulate.hpp"
#include "armctl/study/sweep.hpp"
#include "armctl/study/validate.hpp"

namespace armctl::report::internal {

/// The scenario's arm is Table 2.2's.
bool HasThesisArm(const scenario::Scenario& s);

/// The scenario is the thesis's own (named "thesis", on Table 2.2's arm).
bool IsThesisScenario(const scenario::Scenario& s);

/// A run's caption and panel label: the thesis figure's caption when the scenario is the
/// thesis and the run is named after a panel ("fig3_2a"), else one built from the run.
struct Panel {
  std::string caption;
  std::string label;
  std::string group;  ///< the figure the panel belongs to (the thesis figure, or the run)
};
Panel PanelOf(const scenario::Scenario& s, const scenario::SimulationSpec& spec);

/// The linearisation at the upright position and its structure; beside the thesis's (3.5),
/// (3.6) on Table 2.2's arm.
void AddModelSection(Document& doc, const scenario::Scenario& s);

/// A printed gain next to armctl's, for a design specified as the thesis specifies it.
struct GainComparison {
  std::string label;
  Eigen::MatrixXd printed, ours;
  double relative_difference = 0.0;       ///< ||ours - printed||_F / ||printed||_F
  double largest_entry_difference = 0.0;  ///< max |ours - printed|
};

/// Every design that compares with a printed gain (none off the thesis's arm).
std::vector<GainComparison> CompareGains(const scenario::Scenario& s,
                                         const study::DesignSet& designs);

/// The summary's `thesis_gain_comparison`.
nlohmann::json GainComparisonJson(const std::vector<GainComparison>& gains);

/// The section of the comparisons. Nothing when no design compares.
void AddGainComparison(Document& doc, const std::vector<GainComparison>& gains);

/// What the thesis says of its sweep, beside armctl's (thesis scenario only), or empty.
std::string SweepComparison(const scenario::Scenario& s, const study::SweepResult& sweep);

/// The thesis's chapter-5 finding beside armctl's multibody runs (thesis only), or empty.
std::string MultibodyComparison(const scenario::Scenario& s);

/// A claim of the thesis checked against armctl's runs.
enum class ClaimVerdict { kReproduced, kContradicted, kNotReproducible };

/// "reproduced", "contradicted", "not reproducible" (the words the checklist marks claims with).
const char* ToString(ClaimVerdict v);

struct Claim {
  std::string where;  ///< "Figure 3.2", "Section 3.5", ...
  std::string words;  ///< the thesis's words
  std::string test;   ///< what armctl checks, with its threshold
  ClaimVerdict verdict = ClaimVerdict::kNotReproducible;
  std::string numbers;  ///< armctl's numbers beside them
  /// The verdict on the thesis's settling (lsiminfo's 2 % of the peak of ||x||), where it
  /// differs from the one on the joint positions, with its numbers.
  std::optional<ClaimVerdict> verdict_on_norm = std::nullopt;
  std::string numbers_on_norm = {};
  /// Where armctl's own reading of the thesis decides the verdict (the pole pairing), or "".
  std::string note = {};
};

/// The thesis's claims (its conclusions and the comparisons of chapters 3-5), each checked
/// against the runs of the thesis scenario on the settling of the joint positions (the
/// report's definition; the final position errors where neither run of a pair settles), and
/// again on the thesis's lsiminfo settling of ||x|| (counted when the run also ends within 2 %
/// of its initial error), kept where the verdict differs. Empty for any other scenario.
std::vector<Claim> ThesisClaims(const scenario::Scenario& s,
                                const std::vector<study::SimulationRun>& runs,
                                const std::vector<study::ValidationEntry>& validation);

/// Where armctl departs from the thesis and why (thesis scenario only; empty otherwise).
std::vector<std::string> Departures(const scenario::Scenario& s);

}  // namespace armctl::report::internal
