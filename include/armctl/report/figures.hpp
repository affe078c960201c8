#pragma once

// The report's figures: each is a data file and a self-contained gnuplot script that draws it
// as PNG and SVG (the same picture alone, in a batch, or redrawn by the user), and the runner
// that starts gnuplot without a shell.
//
// Every script starts with `reset session`, sets its own terminal, ranges and styles, prints
// names literally (no enhanced text) and gives every axis its unit; ranges come from the data
// (autoscale, or computed here with padding), so the plotted data always lie inside the drawn
// axes. Strings that enter a script are single-quoted with GnuplotString (no backquote or macro
// substitution happens inside single quotes).

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "armctl/scenario/scenario.hpp"
#include "armctl/sim/simulator.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/sampling.hpp"
#include "armctl/study/sweep.hpp"
#include "armctl/study/validate.hpp"

namespace armctl::report {

/// One figure: NAME.gp draws NAME.png and NAME.svg from `data_file` (NAME.dat unless it
/// shares another figure's data).
struct Figure {
  std::string name;  ///< an identifier: the file names
  std::string caption;
  std::string data;       ///< content of NAME.dat; empty when the figure reads another's
  std::string data_file;  ///< the .dat the script reads
  std::string script;     ///< content of NAME.gp
};

/// A gnuplot single-quoted string literal of `text`: ' doubled, control characters and the
/// characters of gnuplot's substitutions (backquote, @) replaced by '?'.
std::string GnuplotString(std::string_view text);

/// The states of a run over time. `left_box_time`: when a TS-fuzzy loop first left its model's
/// validity box (drawn as a dashed line).
Figure StateFigure(const scenario::SimulationSpec& spec, const sim::SimulationResult& result,
                   const std::string& caption, const std::string& label,
                   std::optional<double> left_box_time);
/// The torques of a run (reads the state figure's data).
Figure TorqueFigure(const scenario::SimulationSpec& spec, const std::string& label);
/// The estimation error x - xhat of a run with an observer.
Figure ErrorFigure(const scenario::SimulationSpec& spec, const sim::SimulationResult& result);
/// The closed-loop poles of the linear designs on a symmetric-log real axis (every pole shown,
/// stable or not; a discrete design's z-plane poles mapped to s = ln(z) / T, its equivalent
/// continuous poles, and named so in the key). nullopt when no linear design succeeded.
std::optional<Figure> PoleMap(const std::vector<study::ControllerDesign>& designs);
/// What a digital implementation costs: each simulation's settling time of ||x|| and its peak
/// torque against the sample period (log axis), one line per simulation, finished runs only
/// (a run that does not settle has no settling point). nullopt when nothing is left to draw.
std::optional<Figure> SamplePeriodSettling(const std::vector<study::PeriodStudy>& studies);
std::optional<Figure> SamplePeriodTorque(const std::vector<study::PeriodStudy>& studies);
/// The sweep's integral of ||x|| over (alpha_cl, alpha_obs). nullopt without observer grid.
std::optional<Figure> SweepHeatmap(const study::SweepResult& sweep);
/// The largest position difference MuJoCo - model per run, on a log axis. nullopt when no
/// validation entry has a difference.
std::optional<Figure> MujocoDifference(const std::vector<study::ValidationEntry>& validation);

/// gnuplot's path on PATH, or nullopt.
std::optional<std::filesystem::path> FindGnuplot();

/// gnuplot failed on a script: what() names the script and gnuplot's first error line.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Draws the figures `names` (NAME.gp in `folder`) with up to `processes` gnuplot processes
/// started by posix_spawn (argument vector, working folder `folder`, no shell); their output
/// goes to `folder`/gnuplot.log. @throws RenderError when gnuplot fails or cannot start.
void RenderFigures(const std::filesystem::path& gnuplot, const std::filesystem::path& folder,
                   const std::vector<std::string>& names, unsigned processes);

}  // namespace armctl::report
