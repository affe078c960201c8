#pragma once

// The main job (armctl reproduce): designs every controller and observer of a scenario, runs
// every simulation, the sweep and the MuJoCo validation, and writes one folder with a figure per
// thesis panel (PNG, SVG, the data and the gnuplot script that drew it), report.md, a
// self-contained report.html and summary.json. The folder is staged beside DIR and swapped
// into place at the end (io::OutputFolder): an interrupted run never leaves a half report, and
// only a folder armctl wrote (or an empty one) is ever replaced.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "armctl/scenario/scenario.hpp"

namespace armctl::report {

struct ReproduceOptions {
  std::filesystem::path out = "out/thesis";
  /// gnuplot's path (report::FindGnuplot); nullopt: write the scripts and data, draw nothing.
  std::optional<std::filesystem::path> gnuplot;
  bool quick = false;    ///< a 10x coarser sweep grid, fewer sampled arms and searches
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

/// @throws io::FilesystemError when DIR may not be written (see io::OutputFolder) or on I/O
///         failure; std::invalid_argument when two simulations' figures would share a name;
///         RenderError when gnuplot fails on a script. The staging folder is removed then.
ReproduceResult Reproduce(const scenario::Scenario& scenario, const ReproduceOptions& options,
                          const std::function<void(const std::string&)>& progress = {});

}  // namespace armctl::report
