// armctl export: every controller (and controller-observer pair) as C99 (codegen/c_export.hpp).

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "armctl/codegen/c_export.hpp"
#include "armctl/fuzzy/sampled_pdc.hpp"
#include "armctl/io/json.hpp"
#include "armctl/io/output_folder.hpp"
#include "armctl/model/serial_chain.hpp"
#include "armctl/study/sampling.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

namespace {

struct ExportArgs {
  std::vector<std::string> only;
  std::string out;
  std::optional<double> sample_time;
  std::vector<std::string> torque_limit;  ///< per joint, a number or "none" (that joint free)
  bool json = false;
};

codegen::ExportRequest RequestOf(const ExportArgs& args) {
  codegen::ExportRequest request;
  request.only = args.only;
  request.sample_time = args.sample_time;
  if (!args.torque_limit.empty()) {
    Eigen::VectorXd limit(static_cast<Eigen::Index>(args.torque_limit.size()));
    for (Eigen::Index j = 0; j < limit.size(); ++j) {
      const std::string& entry = args.torque_limit[static_cast<size_t>(j)];
      const std::optional<double> number = ParseFiniteNumber(entry);
      if (entry != "none" && !number) {
        throw std::invalid_argument(
            fmt::format("torque_limit: joint {} must be a number or \"none\" (got '{}')", j + 1,
                        model::PrintableText(entry, 32)));
      }
      limit(j) = number.value_or(std::numeric_limits<double>::infinity());
    }
    request.torque_limit = limit;
  }
  return request;
}

codegen::Provenance ProvenanceOf(const GlobalOptions& global) {
  return {ArmctlVersionText(), global.scenario_path.empty()
                                   ? std::string("the embedded thesis scenario")
                                   : global.scenario_path};
}

// The designs the units need, each made once, in the order the units name them.
struct UnitDesigns {
  std::map<std::string, study::ControllerDesign> controllers;
  std::map<std::string, study::ObserverDesign> observers;
};

UnitDesigns DesignUnits(const scenario::Scenario& s,
                        const std::vector<codegen::ExportUnit>& units) {
  UnitDesigns designs;
  for (const auto& unit : units) {
    if (!designs.controllers.contains(unit.controller)) {
      const study::ControllerDesign d =
          study::DesignController(s, *s.FindController(unit.controller));
      RequireDesigned(d);
      designs.controllers.emplace(unit.controller, d);
    }
    if (unit.observer && !designs.observers.contains(*unit.observer)) {
      const study::ObserverDesign d = study::DesignObserver(s, *s.FindObserver(*unit.observer));
      RequireDesigned(d);
      designs.observers.emplace(*unit.observer, d);
    }
  }
  return designs;
}

// A unit's period against its strategy's largest stable (or certified) period T*
// (study::AnalyseStability, what `armctl sampling` reports): refused above it (exit 3), a warning
// within 20 % of it, a warning when the strategy has no T* to check against.
void CheckPeriod(const codegen::ExportUnit& unit, const study::ControllerDesign& controller,
                 const study::ObserverDesign* observer) {
  const double T = unit.sample_time;
  // A continuous PDC alone: its vertex LMIs at T and at 1.25 T (two solves, not the search for
  // T* that `armctl sampling` makes).
  if (const study::FuzzyDesignOn* f = controller.pdc();
      f != nullptr && observer == nullptr && !controller.sample_time) {
    const auto certified = [&](double period) {
      return fuzzy::CertifySampledPdc(*f->ts_model, f->fuzzy.F, period, study::FuzzyLmiOptions())
          .ok();
    };
    if (!certified(T)) {
      throw NumericalRefusal(fmt::format(
          "unit '{}': at T = {:g} s the discrete vertex LMIs do not certify the PDC (armctl "
          "sampling gives its largest certified period); export it at a shorter --sample-time",
          unit.name, T));
    }
    if (!certified(1.25 * T)) {
      fmt::print(stderr,
                 "warning: unit '{}': T = {:g} s is within 20 % of its largest certified "
                 "period\n",
                 unit.name, T);
    }
    return;
  }
  const study::SamplingEntry e = study::AnalyseStability(controller, observer);
  if (e.design_sample_time) {
    // A direct discrete design (or a continuous controller at a discrete observer's period):
    // PlanExport runs it at that period; refused when its loop is unstable there.
    if (e.analysis && !e.analysis->max_stable_sample_time) {
      throw NumericalRefusal(
          fmt::format("unit '{}': its sampled loop is unstable at its design period {:g} s ({})",
                      unit.name, *e.design_sample_time, e.analysis->method));
    }
    return;
  }
  if (!e.analysis) {
    fmt::print(stderr, "warning: unit '{}': its period is not checked: {}\n", unit.name,
               e.skipped.value_or("no analysis"));
    return;
  }
  const std::optional<double>& t_star = e.analysis->max_stable_sample_time;
  if (t_star && T > *t_star && e.analysis->stable_over_scan) {
    // Stable at every period scanned: T* is a lower bound, and T beyond the scan unexamined.
    fmt::print(stderr,
               "warning: unit '{}': T = {:g} s is beyond the periods analysed (stable up to "
               "{:g} s)\n",
               unit.name, T, *t_star);
    return;
  }
  if (!t_star || T > *t_star) {
    throw NumericalRefusal(fmt::format(
        "unit '{}': at T = {:g} s its sampled loop is unstable: T* = {} ({}); export it at a "
        "shorter --sample-time",
        unit.name, T, t_star ? fmt::format("{:.4g} s", *t_star) : "none in the periods scanned",
        e.analysis->method));
  }
  if (!e.analysis->stable_over_scan && T > 0.8 * *t_star) {
    fmt::print(stderr,
               "warning: unit '{}': T = {:g} s is within 20 % of its largest stable period "
               "T* = {:.4g} s\n",
               unit.name, T, *t_star);
  }
}

// A torque limit below the torque that holds the operating point: the unit could not hold the
// arm where it regulates to (exit 3, naming the joint).
void CheckHoldingTorque(const codegen::ExportUnit& unit,
                        const study::ControllerDesign& controller) {
  if (!unit.torque_limit) return;
  const Eigen::VectorXd& u0 = controller.linearization.u0;
  if (u0.size() != unit.torque_limit->size()) return;
  for (Eigen::Index j = 0; j < u0.size(); ++j) {
    if (std::abs(u0(j)) > (*unit.torque_limit)(j)) {
      throw NumericalRefusal(fmt::format(
          "unit '{}': joint {}'s torque limit {:g} N m is below the {:.4g} N m that holds its "
          "operating point: it could not hold the arm there (raise --torque-limit)",
          unit.name, j + 1, (*unit.torque_limit)(j), std::abs(u0(j))));
    }
  }
}

int RunExport(const GlobalOptions& global, const ExportArgs& args) {
  const scenario::Scenario s = LoadSelectedScenario(global);
  const std::vector<codegen::ExportUnit> units = [&] {
    try {
      return codegen::PlanExport(s, RequestOf(args));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(WithFlagName(e.what(), {"only", "sample_time", "torque_limit"}));
    }
  }();
  io::OutputFolder folder(args.out, "export");  // checked and staged before any design
  const UnitDesigns designs = DesignUnits(s, units);
  for (const auto& unit : units) {  // every unit checked before any file is written
    CheckHoldingTorque(unit, designs.controllers.at(unit.controller));
    CheckPeriod(unit, designs.controllers.at(unit.controller),
                unit.observer ? &designs.observers.at(*unit.observer) : nullptr);
  }
  const codegen::Provenance provenance = ProvenanceOf(global);
  nlohmann::json listed = nlohmann::json::object();
  std::string text;
  for (const auto& unit : units) {
    const study::ObserverDesign* observer =
        unit.observer ? &designs.observers.at(*unit.observer) : nullptr;
    const codegen::CFiles files =
        codegen::ExportC(unit, s, designs.controllers.at(unit.controller), observer, provenance);
    folder.Write(unit.name + ".h", files.header);
    folder.Write(unit.name + ".c", files.source);
    listed[unit.name] = {
        {"controller", unit.controller},
        {"observer", unit.observer ? nlohmann::json(*unit.observer) : nlohmann::json(nullptr)},
        {"sample_time", unit.sample_time},
        {"readings", unit.readings},
        {"torque_limit", io::LimitToJson(unit.torque_limit)},
        {"files", {unit.name + ".h", unit.name + ".c"}}};
    text += fmt::format(
        "{:<20} {:<28} T = {:g} s, {} readings{}\n", unit.name,
        unit.observer ? unit.controller + " + " + *unit.observer : unit.controller,
        unit.sample_time, unit.readings,
        unit.torque_limit ? ", |u| <= " + scenario::TorqueLimitText(unit.torque_limit) : "");
  }
  folder.Commit();
  if (args.json) {
    fmt::print("{}\n",
               nlohmann::json({{"export", {{"folder", args.out}, {"units", listed}}}}).dump(2));
  } else {
    fmt::print("{} units as C99 in {} (NAME.h, NAME.c each):\n{}", units.size(), args.out, text);
  }
  return kOk;
}

}  // namespace

void RegisterExportCommands(CLI::App& app, const GlobalOptions& global,
                            std::vector<std::pair<CLI::App*, CommandBody>>& commands) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "export", "every controller (and controller+observer pair) as dependency-free C99");
  cmd->add_option("--only", args->only,
                  "export only these units: a controller, or controller+observer (repeatable)");
  AddOutOption(cmd, &args->out, "the folder to write NAME.h and NAME.c into")->required();
  cmd->add_option("--sample-time", args->sample_time,
                  "s: the period of continuous designs (default: a simulation's, else 0.001)");
  cmd->add_option("--torque-limit", args->torque_limit,
                  "N m per joint, one per joint of the arm, or none (that joint free): clamp "
                  "the torques (default: the simulations' limit)")
      ->expected(1, model::kMaxChainJoints);
  cmd->add_flag("--json", args->json, "one JSON object on stdout");
  commands.emplace_back(cmd, [&global, args] { return RunExport(global, *args); });
}

}  // namespace armctl::cli
