#pragma once

// JSON forms of armctl's results, shared by the CLI (--json) and the report (summary.json).
// Matrices are row-major nested arrays, complex numbers [re, im].

#include <nlohmann/json.hpp>

#include "armctl/study/design.hpp"

namespace armctl::report {

/// {"type", "K", "closed_loop_poles", "at", ...type-specific keys}.
nlohmann::json ToJson(const study::LinearControllerDesign& d);

/// {"type", "L", "poles", "at", ...type-specific keys}.
nlohmann::json ToJson(const study::LinearObserverDesign& d);

}  // namespace armctl::report
