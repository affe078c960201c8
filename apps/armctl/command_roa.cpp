// armctl roa: certified and measured regions of attraction of every controller
// (study/roa.hpp).

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "armctl/io/json.hpp"
#include "armctl/io/output_folder.hpp"
#include "armctl/report/figures.hpp"
#include "armctl/report/json_export.hpp"
#include "armctl/study/roa.hpp"
#include "armctl/study/robot_regions.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

namespace {

struct RoaArgs {
  std::vector<std::string> only;
  int samples = 1000;
  std::optional<int> grid;  ///< nullopt: RoaOptions' 21
  std::optional<std::uint64_t> seed;
  std::string plant = "nonlinear";
  unsigned threads = 0;
  std::string out;
  bool json = false;
};

// The options the regions study refuses by name, and the flags that give them.
const std::vector<std::pair<std::string, std::string>> kRoaFlags = {{"samples", "--samples"},
                                                                    {"grid", "--grid"}};

// A linear MPC's terminal set on an entry's line (empty for any other kind).
std::string TerminalSetText(const std::optional<control::MpcTerminalSet>& t, int certified,
                            int samples, int not_converged) {
  if (!t) return "";
  if (std::isinf(t->level)) {
    return fmt::format(
        "; on its model, nothing limits the DARE's law: every start is certified "
        "({}/{}), {} of them not converging on the arm",
        certified, samples, not_converged);
  }
  return fmt::format(
      "; on its model, the terminal set (dx' P dx <= {:.4g}{}) certifies {}/{} starts (plan cost "
      "<= {:.4g}), {} of them not converging on the arm",
      t->level, t->limited_by.empty() ? "" : ", at " + t->limited_by, certified, samples,
      t->certified_cost, not_converged);
}

std::string EntryText(const study::RoaEntry& e) {
  const int n = static_cast<int>(e.samples.size());
  std::string certified =
      e.certified ? fmt::format("volume {:.4g}", e.certified->Volume()) : "none (" + e.reason + ")";
  if (e.certified && e.certified->energy) {
    const roa::EnergyRegion& r = *e.certified->energy;
    certified += r.whole_box ? " (energy function: the whole box)"
                             : fmt::format(" (energy V <= {:.4g} J inside the box)", r.level);
  }
  const std::string sampled =
      n > 0 ? fmt::format("{}/{} converge ({:.1f} %)", e.converged, n, 100.0 * e.converged / n)
            : std::string("none");
  std::string more;
  if (e.riccati_level) {
    more = fmt::format("; Riccati level {:.4g}, volume {:.4g}", e.riccati_level->Level(),
                       e.riccati_level->Volume());
  }
  more += TerminalSetText(e.terminal_set, e.model_certified, n, e.model_certified_unconverged);
  return fmt::format("{:<18} certified: {}; sampled: {}{}\n", e.name, certified, sampled, more);
}

// A [robot]'s regions: sampled only (study/robot_regions.hpp), the runs shared over the ranks.
int RunRobotRoa(const cluster::Cluster& cluster, const scenario::Scenario& s,
                const study::RoaOptions& o, const RoaArgs& args) {
  // The output folder is checked (and staged) before any work, by the rank that writes it.
  std::optional<io::OutputFolder> folder;
  OnRoot(cluster, [&] {
    if (!args.out.empty()) folder.emplace(args.out, "roa");
  });
  const study::DesignSet designs = study::DesignAll(s, cluster);
  const std::vector<study::RobotRegion> regions =
      NamingFlags(kRoaFlags, [&] { return study::SampleRobotRegions(s, o, designs, cluster); });
  if (!cluster.root()) return kOk;  // rank 0 holds every region and writes them
  if (args.json) {
    nlohmann::json out = {{"roa", nlohmann::json::object()}};
    for (const auto& r : regions) out["roa"][r.name] = report::ToJson(r, o);
    fmt::print("{}\n", out.dump(2));
  } else {
    std::string text = fmt::format(
        "regions of attraction of a [robot] ({} joints) about each design's operating point: {} "
        "random initial states on the nonlinear chain, {:g} s each (no (q1, q2) grid: that is "
        "the 2-link arm's); {}\n",
        s.joints(), o.samples, o.t_end,
        regions.empty() ? std::string() : regions.front().certified_reason);
    for (const auto& r : regions) {
      const int n = static_cast<int>(r.samples.size());
      std::vector<std::string> box;
      for (Eigen::Index i = 0; i < r.box.size(); ++i)
        box.push_back(fmt::format("{:.3g}", r.box(i)));
      text += fmt::format(
          "{:<18} sampled: {}/{} converge ({:.1f} %) in the box +-[{}]{}\n", r.name, r.converged, n,
          100.0 * r.converged / n, fmt::join(box, ", "),
          TerminalSetText(r.terminal_set, r.model_certified, n, r.model_certified_unconverged));
    }
    fmt::print("{}", text);
  }
  if (folder) {
    folder->Write("samples.csv", study::RobotRegionsCsv(regions));
    folder->Commit();
  }
  return kOk;
}

int RunRoa(const GlobalOptions& global, const RoaArgs& args) {
  const cluster::Cluster& cluster = ClusterOf(global);
  const scenario::Scenario s = LoadSelectedScenario(global);
  study::RoaOptions o;
  o.only = args.only;
  o.samples = args.samples;
  if (args.grid) o.grid = *args.grid;
  o.seed = args.seed.value_or(1);
  o.threads = cluster::ThreadsPerRank(args.threads);
  if (args.plant == "nonlinear") {
    o.plant = scenario::PlantKind::kNonlinear;
  } else if (args.plant == "mujoco") {
    o.plant = scenario::PlantKind::kMujoco;
  } else {
    throw std::invalid_argument(
        fmt::format("--plant: \"nonlinear\" or \"mujoco\" (got \"{}\")", args.plant));
  }
  if (s.robot) {
    if (args.grid) {
      throw std::invalid_argument(
          "--grid: the (q1, q2) grid at rest is the 2-link arm's; a [robot]'s regions are "
          "random states only (--samples)");
    }
    return RunRobotRoa(cluster, s, o, args);
  }
  // The output folder is checked (and staged) before any work, by the rank that writes it.
  std::optional<io::OutputFolder> folder;
  OnRoot(cluster, [&] {
    if (!args.out.empty()) folder.emplace(args.out, "roa");
  });
  study::DesignSet designs;
  const std::vector<study::RoaEntry> entries =
      NamingFlags(kRoaFlags, [&] { return study::AnalyseRegions(s, o, &designs, cluster); });
  if (!cluster.root()) return kOk;  // rank 0 holds every entry and writes them
  // The promise that binds the two estimates: a violation is a refusal, loudly.
  std::string violations;
  for (const auto& e : entries) {
    if (e.certified_violations > 0) {
      violations += fmt::format(
          "{}{}: {} runs from inside the certified set break it (diverge, leave "
          "it or do not decrease V)",
          violations.empty() ? "" : "; ", e.name, e.certified_violations);
    }
  }
  if (args.json) {
    nlohmann::json out = {{"roa", nlohmann::json::object()}};
    for (const auto& e : entries) out["roa"][e.name] = report::ToJson(e, o);
    fmt::print("{}\n", out.dump(2));
  } else {
    std::string text = fmt::format(
        "regions of attraction about each design's operating point: certified sets (volume in "
        "rad^2 (rad/s)^2) and {} sampled initial states on the {} plant, {:g} s each\n",
        entries.empty() ? 0 : entries.front().samples.size(), scenario::ToString(o.plant), o.t_end);
    for (const auto& e : entries) text += EntryText(e);
    fmt::print("{}", text);
  }
  if (!violations.empty()) throw NumericalRefusal(violations);
  // A strategy without a design has no region: the request has no valid answer for it.
  std::string undesigned;
  for (const auto& e : entries) {
    const study::ControllerDesign* c = designs.FindController(e.controller);
    const study::ObserverDesign* obs = e.observer ? designs.FindObserver(*e.observer) : nullptr;
    if ((c != nullptr && !c->ok()) || (obs != nullptr && !obs->ok())) {
      undesigned += fmt::format("{}{}: {}", undesigned.empty() ? "" : "; ", e.name, e.reason);
    }
  }
  if (!undesigned.empty()) throw NumericalRefusal(undesigned);
  if (folder) {
    folder->Write("samples.csv", study::RoaCsv(entries));
    std::vector<report::Figure> figures;
    for (const auto& e : entries) {
      if (auto f = report::RoaBasinMap(e, report::RoaMarks(s, e))) figures.push_back(std::move(*f));
    }
    if (auto f = report::RoaCertifiedSlices(entries)) figures.push_back(std::move(*f));
    // Drawn when gnuplot is installed; the scripts and data are written either way.
    report::WriteFigures(figures, *folder, report::FindGnuplot(), 2);
    folder->Commit();
  }
  return kOk;
}

}  // namespace

void RegisterRoaCommands(CLI::App& app, const GlobalOptions& global,
                         std::vector<std::pair<CLI::App*, CommandBody>>& commands) {
  auto args = std::make_shared<RoaArgs>();
  CLI::App* roa =
      app.add_subcommand("roa", "certified and measured regions of attraction of every controller");
  roa->add_option("--only", args->only,
                  "analyse only these: a controller, or CONTROLLER+OBSERVER for a pair that a "
                  "simulation runs (repeatable)");
  roa->add_option("--samples", args->samples, "seeded random initial states in the box (1000)");
  roa->add_option("--grid", args->grid, "grid x grid states on (q1, q2) at rest (21; 0: none)");
  AddSeedOption(roa, "--seed", &args->seed, "seed of the random states (1)");
  roa->add_option("--plant", args->plant, "\"nonlinear\" (default) or \"mujoco\"");
  AddThreadsOption(roa, &args->threads, kThreadsHelp);
  AddOutOption(roa, &args->out,
               "write the samples as CSV (samples.csv) and the basin maps (figures/) into "
               "this folder (a new, empty or armctl-written folder, replaced whole)");
  roa->add_flag("--json", args->json, "one JSON object on stdout");
  commands.emplace_back(roa, [&global, args] { return RunRoa(global, *args); });
}

}  // namespace armctl::cli
