#pragma once

// The main job (armctl reproduce): designs every controller and observer of a scenario, runs
// every simulation, the sweep and the MuJoCo validation, and writes one folder with a figure per
// thesis panel (PNG, SVG, the data and the gnuplot script that drew it), report.md, a
// self-contained report.html and summary.json. The folder is written beside DIR under a
// temporary name and renamed into place at the end: an interrupted run never leaves a half
// report.

#include <filesystem>
#include <functional>
#include <string>

#include "armctl/scenario/scenario.hpp"

namespace armctl::report {

struct ReproduceOptions {
  std::filesystem::path out = "out/thesis";
  bool force = false;    ///< replace a DIR that armctl did not make
  bool quick = false;    ///< a 10x coarser sweep grid
  unsigned threads = 0;  ///< 0: all cores
  /// Called as sweep runs finish (done, total), e.g. for a progress bar.
  std::function<void(size_t, size_t)> sweep_progress;
};

struct ReproduceResult {
  std::filesystem::path out;
  int figures = 0;
  std::vector<std::string> missing;  ///< parts that could not be made, and why
  double seconds = 0.0;
};

/// Name of the marker file that identifies a folder written by armctl.
inline constexpr const char* kReportMarker = ".armctl-report";

/// @throws std::invalid_argument when DIR exists and is not armctl's (without force);
///         std::runtime_error on I/O failure (the temporary folder is removed).
ReproduceResult Reproduce(const scenario::Scenario& scenario, const ReproduceOptions& options,
                          const std::function<void(const std::string&)>& progress = {});

}  // namespace armctl::report
