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

#include "armctl/io/output_folder.hpp"
#include "armctl/report/document.hpp"
#include "armctl/report/verdict.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/sim/simulator.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/identification.hpp"
#include "armctl/study/roa.hpp"
#include "armctl/study/robustness.hpp"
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

/// A state for people, as captions print it: "[q1, q2, dq1, dq2]" to 4 significant digits
/// (2n entries on an arm of n joints).
std::string StateText(const Eigen::VectorXd& x);

/// The states of a run over time (on an arm of n != 2 joints, its angles), and the desired angles
/// (dashed, in their joint's colour) of a run that follows a reference. `left_box_time`: when a
/// TS-fuzzy loop first left its model's validity box (drawn as a dashed line).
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
/// What a digital implementation costs: each simulation's settling time of the joint positions
/// and its peak torque against the sample period (log axis), one line per simulation labelled
/// by its strategy, at the periods where the run settles. nullopt when nothing is left to draw.
/// `sampling` gives each strategy's T*: a period above it is not drawn (the loop is unstable
/// there, whatever the run's finite horizon shows).
std::optional<Figure> SamplePeriodSettling(const std::vector<study::PeriodStudy>& studies,
                                           const std::vector<study::SamplingEntry>& sampling);
std::optional<Figure> SamplePeriodTorque(const std::vector<study::PeriodStudy>& studies,
                                         const std::vector<study::SamplingEntry>& sampling);
/// The sweep's integral of ||x|| over (alpha_cl, alpha_obs). nullopt without observer grid.
std::optional<Figure> SweepHeatmap(const study::SweepResult& sweep);
/// The largest position difference MuJoCo - model per run, on a log axis. nullopt when no
/// validation entry has a difference.
std::optional<Figure> MujocoDifference(const std::vector<study::ValidationEntry>& validation);

/// An initial state of one of the scenario's runs, marked on a basin map by its angles.
struct RoaMark {
  std::string label;  ///< the simulation's name
  double q1 = 0.0, q2 = 0.0;
};

/// The figure name of a strategy's basin map: "roa_" + the entry's name ("roa_CONTROLLER" or
/// "roa_CONTROLLER+OBSERVER": '+' is in no scenario name, so no two entries share one).
std::string RoaFigureName(const std::string& entry);
/// The initial states of the scenario's runs of a strategy (same controller and observer).
std::vector<RoaMark> RoaMarks(const scenario::Scenario& s, const study::RoaEntry& e);
/// One strategy's basin on the (q1, q2) plane at zero velocity: the grid's initial states by
/// outcome, the slice of the certified set at dq = 0 (an ellipse, when certified) and `marks`.
/// Equal axis scales, ranges from all of it. nullopt without grid samples.
std::optional<Figure> RoaBasinMap(const study::RoaEntry& e, const std::vector<RoaMark>& marks);
/// Every certified set's slice at dq = 0 in one figure. nullopt when nothing is certified.
std::optional<Figure> RoaCertifiedSlices(const std::vector<study::RoaEntry>& entries);

/// The robustness study's settling times as empirical distributions: per simulation, the
/// percentage of all sampled arms on which the run has succeeded (settled and converged) by a
/// given settling time; a curve ends at its success rate. nullopt when no run succeeded.
std::optional<Figure> RobustnessSettling(const study::RobustnessStudy& study);

/// The comparison's trade-off: each strategy's settling time against its peak torque (log
/// axes, from the common initial states), marker area by its region of attraction (certified
/// volume, else measured fraction; equal markers when neither was computed), the Pareto-optimal
/// strategies filled. Strategies that do not settle cannot be placed: the caption names them.
/// nullopt when no strategy settles.
std::optional<Figure> ParetoFigure(const Verdict& verdict);

/// The identification test's torques against the identified model's over the first period of
/// the excitation: measured (every 5th sample) and Y(q, qd, qdd) pi-hat from the same
/// derivatives the fit used. nullopt when the test was not identified.
std::optional<Figure> IdentificationFit(const study::IdentificationStudy& study);

/// A drawn figure as the document shows it (figures/NAME.png, its caption and bytes), or
/// nullopt when it was not drawn (no gnuplot).
std::optional<Document::FigureRef> DrawnFigure(const Figure& f,
                                               const std::filesystem::path& figdir);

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

/// Writes every figure's data and script into `out`'s figures/ folder with all.gp (redraws
/// them all in one process), then draws them with RenderFigures when `gnuplot` is given.
void WriteFigures(const std::vector<Figure>& figures, const io::OutputFolder& out,
                  const std::optional<std::filesystem::path>& gnuplot, unsigned processes);

}  // namespace armctl::report
