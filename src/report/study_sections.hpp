#pragma once

// What the report of the 2-link arm and that of a [robot] share of their studies: the
// robustness stage (every simulation but MuJoCo's on the [uncertainty] arms) and its section,
// and the rows of the sample-period table.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "armctl/report/document.hpp"
#include "armctl/report/reproduce.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/robustness.hpp"
#include "armctl/study/sampling.hpp"

namespace armctl::report::internal {

/// The robustness study of the report on `scenario` (which has [uncertainty]): every simulation
/// not on MuJoCo (a model compile per arm: `armctl robustness` runs those), on its samples (at
/// most 100 with options.quick, and 20 runs of the worst-case search instead of 200). nullopt, with
/// the reason added to `missing`, when every simulation runs on MuJoCo. `say` gets the progress
/// line, after `step` ("[7/9] ").
std::optional<study::RobustnessStudy> ReportRobustness(
    const scenario::Scenario& scenario, const study::DesignSet& designs,
    const ReproduceOptions& options, const std::string& step,
    const std::function<void(const std::string&)>& say, std::vector<std::string>* missing);

/// The section: per run its success rate, settling distribution, certificate and worst arm.
void AddRobustness(Document& doc, const scenario::Scenario& scenario,
                   const study::RobustnessStudy& study,
                   const std::vector<study::SimulationRun>* nominal = nullptr);

/// The sample-period table's rows, an entry each: strategy, T* [s], how it was found, the
/// period at which the settling time is 10 % longer (and on which run).
std::vector<std::vector<std::string>> SampleTimeRows(
    const std::vector<study::SamplingEntry>& entries);

}  // namespace armctl::report::internal
