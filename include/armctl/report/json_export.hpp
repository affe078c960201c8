#pragma once

// JSON forms of armctl's results, shared by the CLI (--json) and the report (summary.json).
// Matrices are row-major nested arrays, complex numbers [re, im].

#include <nlohmann/json.hpp>

#include "armctl/ident/identification.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/identification.hpp"
#include "armctl/study/roa.hpp"
#include "armctl/study/robot_regions.hpp"
#include "armctl/study/robustness.hpp"
#include "armctl/study/sampling.hpp"
#include "armctl/study/simulate.hpp"

namespace armctl::report {

/// {"type", "K", "closed_loop_poles", "at", ...type-specific keys}.
nlohmann::json ToJson(const study::ControllerDesign& d);

/// {"type", "L", "poles", "at", ...type-specific keys}.
nlohmann::json ToJson(const study::ObserverDesign& d);

/// {"position_settling_time" (null when not settled), "position_band": [2],
///  "final_position_error": [2], "settling_time": [4, null when not settled],
///  "overshoot_percent": [q1, q2], "iae", "ise", "norm_settling_time", "control_energy",
///  "peak_torque", "peak_velocity", "time_at_velocity_limit", "estimation_settling_time",
///  "final_error_norm", "left_box_time"}.
nlohmann::json ToJson(const sim::RunMetrics& m);

/// {"status", "message", "end_time", "plant", "controller", "observer", "final_state",
///  "metrics", "steps", "rhs_evaluations", "velocity_limit_switches", "limits":
///  {"torque_limit", "velocity_limit", "rate_limit"} (each [2] or null)}; final_state and
/// metrics are null for a run that did not finish.
nlohmann::json ToJson(const study::SimulationRun& run);

/// The `armctl sampling --json` entry: {"controller", "observer", "max_stable_sample_time",
///  "stable_over_scan", "method", "simulation", "continuous_settling_time",
///  "degraded_10pct_sample_time", "design_sample_time", "scan": [[T, rho or certified], ...]}.
nlohmann::json ToJson(const study::SamplingEntry& e);

/// {"simulation", "continuous": RUN, "sampled": [RUN, ...]}, RUN = {"sample_time" (null when
/// continuous), "status", "settling_time", "peak_torque"}.
nlohmann::json ToJson(const study::PeriodStudy& study);

/// The `armctl roa --json` entry: {"controller", "observer" (null for the state-feedback loop),
///  "center", "certified": {"P", "level", "box", "volume", "method", "certificate":
///  {"min_eigenvalue", "solves"}} or null, "reason" (null when certified), "riccati_level" (as
///  certified, or null), "sampled": {"samples", "grid", "converged", "fraction", "seed", "t_end",
///  "plant", "box"}, "certified_violations", "certify_seconds", "sample_seconds"}.
nlohmann::json ToJson(const study::RoaEntry& e, const study::RoaOptions& options);

/// A [robot]'s entry, in the same shape: "certified" and "riccati_level" null with the
/// "reason", "sampled" with "grid" 0, "certified_violations" 0.
nlohmann::json ToJson(const study::RobotRegion& r, const study::RoaOptions& options);

/// The `armctl robustness --json` entries, keyed by simulation: {"samples", "succeeded",
///  "success_rate", "seed", "skipped" (null or why), "metrics": {"settling_time" | "iae" |
///  "peak_torque": {"count", "median", "p95", "max"} (null values without runs)}, "worst":
///  {"sample", "parameters": {NAME: value}, "status", "settling_time", "final_error_norm"},
///  "worst_case": {"parameters", "status", "success", "settling_time", "final_error_norm",
///  "runs", "method"} or null (study::WorstCase)}.
nlohmann::json ToJson(const study::RobustnessStudy& study);

/// The `armctl identify --json` object: {"identification": {"base_parameters": {NAME: {"value",
///  "std" (null when infinite), "unit"}}, "plant": {base parameters, "l2", "g"}, "arm": {full
///  set} or null, "condition_number", "residual_rms", "residual_rms_per_joint", "samples",
///  "half_window", "ill_conditioned", "flags"}}; `like` gives l2 and g.
nlohmann::json ToJson(const ident::Identification& id, const model::ArmParameters& like);

/// The same without "plant", "arm" and the units: a robot's base set (its parameters named as
/// ident::ChainBaseParameters names them), n entries in "residual_rms_per_joint".
nlohmann::json ToJson(const ident::Identification& id);

/// {"true_arm": {full set}, "truth": {NAME: value}, "error_in_std": {NAME: z or null},
///  "within_3_std": bool, "tracking_error": [q1, q2], "samples", "excitation":
///  {"condition_number", "duration", "periods", "harmonics", "sample_time"}, "skipped" (null or
///  why), "simulations": {NAME: {"nominal" | "identified" | "truth": RUN}}}, RUN as for a
///  simulation (ToJson(SimulationRun)) plus "succeeded".
nlohmann::json ToJson(const study::IdentificationStudy& study);

}  // namespace armctl::report
