// Which units armctl export writes, under which names, at which period and torque limit.

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <map>
#include <stdexcept>

#include "armctl/codegen/c_export.hpp"
#include "armctl/study/strategies.hpp"

namespace armctl::codegen {

namespace {

using scenario::Scenario;
using scenario::SimulationSpec;

// A unit before its period and limit are chosen.
struct Candidate {
  std::string name;
  std::string controller;
  std::optional<std::string> observer;
};

// Each controller alone, then each distinct pair the simulations run.
std::vector<Candidate> Candidates(const Scenario& s) {
  std::vector<Candidate> all;
  for (const auto& c : s.controllers) all.push_back({CIdentifier(c.name), c.name, std::nullopt});
  for (const auto& sim : s.simulations) {
    if (!sim.controller || !sim.observer) continue;
    const bool seen = std::any_of(all.begin(), all.end(), [&](const Candidate& u) {
      return u.controller == *sim.controller && u.observer == sim.observer;
    });
    if (!seen) {
      all.push_back(
          {CIdentifier(*sim.controller + "_" + *sim.observer), *sim.controller, *sim.observer});
    }
  }
  return all;
}

// The C standard library's headers (C99 and C11): a unit named like one would be found for it
// by a build that puts the unit's folder on the include path.
bool IsStandardHeader(std::string_view name) {
  static constexpr std::array<std::string_view, 29> kHeaders = {
      "assert",   "complex",   "ctype",       "errno",   "fenv",   "float",  "inttypes", "iso646",
      "limits",   "locale",    "math",        "setjmp",  "signal", "stdarg", "stdbool",  "stddef",
      "stdint",   "stdio",     "stdlib",      "string",  "tgmath", "time",   "wchar",    "wctype",
      "stdalign", "stdatomic", "stdnoreturn", "threads", "uchar"};
  return std::find(kHeaders.begin(), kHeaders.end(), name) != kHeaders.end();
}

// Two units may not share a file name, nor take a standard header's.
void RequireDistinctNames(const std::vector<Candidate>& all) {
  std::map<std::string, const Candidate*> by_name;
  const auto label = [](const Candidate& u) {
    return u.observer ? u.controller + "+" + *u.observer : u.controller;
  };
  for (const auto& u : all) {
    if (IsStandardHeader(u.name)) {
      throw std::invalid_argument(fmt::format(
          "export: '{}' would be written as {}.h, the name of a standard C header: rename it in "
          "the scenario",
          label(u), u.name));
    }
    const auto [it, inserted] = by_name.emplace(u.name, &u);
    if (!inserted) {
      throw std::invalid_argument(fmt::format(
          "export: '{}' and '{}' both become the C name '{}': rename one in the scenario",
          label(*it->second), label(u), u.name));
    }
  }
}

// The units --only names (by C name, scenario name, or "controller+observer"), in its order.
std::vector<Candidate> Select(const std::vector<Candidate>& all,
                              const std::vector<std::string>& only) {
  if (only.empty()) return all;
  std::vector<Candidate> chosen;
  for (const auto& want : only) {
    const auto it = std::find_if(all.begin(), all.end(), [&](const Candidate& u) {
      return u.name == want || (!u.observer && u.controller == want) ||
             (u.observer && u.controller + "+" + *u.observer == want);
    });
    if (it == all.end()) {
      std::string names;
      for (const auto& u : all) names += (names.empty() ? "" : ", ") + u.name;
      std::string shown;  // one line, whatever the name holds
      for (const char c : want.substr(0, 64)) {
        shown += std::isprint(static_cast<unsigned char>(c)) != 0 ? c : '?';
      }
      throw std::invalid_argument(fmt::format(
          "only: no controller or controller+observer pair '{}' (units: {})", shown, names));
    }
    const bool twice = std::any_of(chosen.begin(), chosen.end(),
                                   [&](const Candidate& u) { return u.name == it->name; });
    if (!twice) chosen.push_back(*it);
  }
  return chosen;
}

bool Runs(const SimulationSpec& sim, const ExportUnit& u) {
  return sim.controller == u.controller && sim.observer == u.observer;
}

bool SamePeriod(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(a, b); }

// The unit's period: its discrete designs', else --sample-time, a simulation's, the default.
void ChoosePeriod(const Scenario& s, const ExportRequest& request, ExportUnit* unit) {
  const scenario::ControllerSpec& c = *s.FindController(unit->controller);
  const scenario::ObserverSpec* o = unit->observer ? s.FindObserver(*unit->observer) : nullptr;
  std::optional<double> designed = c.sample_time;
  if (o != nullptr && o->sample_time) {
    if (designed && !SamePeriod(*designed, *o->sample_time)) {
      throw std::invalid_argument(
          fmt::format("export: '{}': controller '{}' is designed at {} s, observer '{}' at {} s",
                      unit->name, c.name, *designed, o->name, *o->sample_time));
    }
    designed = o->sample_time;
  }
  if (designed) {
    if (request.sample_time && !SamePeriod(*request.sample_time, *designed)) {
      throw std::invalid_argument(fmt::format(
          "sample_time: '{}' is a direct discrete design at {} s and runs at no other period "
          "(leave it out of the units, or request no sample time)",
          unit->name, *designed));
    }
    unit->sample_time = *designed;
    unit->sample_time_from = "the period its discrete design was made for";
    return;
  }
  if (request.sample_time) {
    unit->sample_time = *request.sample_time;
    unit->sample_time_from = "as requested";
    return;
  }
  for (const auto& sim : s.simulations) {
    if (Runs(sim, *unit) && sim.options.sampling) {
      unit->sample_time = sim.options.sampling->sample_time;
      unit->sample_time_from = fmt::format("simulation '{}', which samples at it", sim.name);
      return;
    }
  }
  unit->sample_time = kDefaultSampleTime;
  unit->sample_time_from = "armctl's default for a continuous design (1 kHz)";
}

void ChooseTorqueLimit(const Scenario& s, const ExportRequest& request, ExportUnit* unit) {
  for (const auto& sim : s.simulations) {
    if (Runs(sim, *unit) && sim.options.rate_limit) {
      unit->rate_limit = Eigen::VectorXd(*sim.options.rate_limit);
      unit->rate_limit_from = fmt::format("simulation '{}'", sim.name);
      break;
    }
  }
  if (request.torque_limit) {
    const scenario::ControllerSpec& c = *s.FindController(unit->controller);
    if (const scenario::MpcSpec* mpc = scenario::PlanningSpec(c);
        mpc != nullptr && !scenario::SameLimit(request.torque_limit, mpc->torque_limit)) {
      const char* source = scenario::PlannedLimitSource(s);
      throw std::invalid_argument(fmt::format(
          "torque_limit: '{}' is an {} that plans within {} ({}): export it without a torque "
          "limit of its own (the other units with --only), or change {}",
          unit->name, c.type(), source, scenario::TorqueLimitText(mpc->torque_limit), source));
    }
    unit->torque_limit = request.torque_limit;
    unit->torque_limit_from = "as requested";
    return;
  }
  bool run = false;
  for (const auto& sim : s.simulations) {
    if (!Runs(sim, *unit)) continue;
    run = true;
    if (auto limit = scenario::TorqueLimitOf(sim)) {
      unit->torque_limit = std::move(limit);
      unit->torque_limit_from = fmt::format("simulation '{}'", sim.name);
      return;
    }
  }
  // A robot's motors, where no simulation runs the unit (one that runs it with "none" is the
  // scenario's word, as on the 2-link arm).
  if (s.robot) {
    if (auto efforts = s.robot->efforts(); efforts && !run) {
      unit->torque_limit = std::move(efforts);
      unit->torque_limit_from = "the arm file's efforts";
    }
    return;
  }
  // A unit no simulation runs: the motors a study running it alone takes (study::MotorsOf: a
  // simulation of its controller with an observer, the [sweep], [actuators]), so that its
  // clip is its regions' and its MPC's. A run without a limit ("none") is the scenario's word.
  if (run) return;
  study::Strategy alone{unit->name, unit->controller, unit->observer, nullptr};
  for (const auto& sim : s.simulations) {
    if (sim.controller == unit->controller && (!unit->observer || sim.observer == unit->observer)) {
      alone.first = &sim;
      break;
    }
  }
  const study::StrategyMotors motors = study::MotorsOf(s, alone);
  if (motors.torque_limit) {
    unit->torque_limit = Eigen::VectorXd(*motors.torque_limit);
    unit->torque_limit_from = motors.from + ", as a study running the unit alone takes them";
  }
  if (!unit->rate_limit && motors.rate_limit) {
    unit->rate_limit = Eigen::VectorXd(*motors.rate_limit);
    unit->rate_limit_from = motors.from + ", as a study running the unit alone takes them";
  }
}

int Readings(const Scenario& s, const ExportUnit& unit) {
  const int n = s.joints();
  if (!unit.observer) return 2 * n;
  const scenario::ObserverSpec& o = *s.FindObserver(*unit.observer);
  const auto* ts = std::get_if<scenario::TsObserverSpec>(&o.kind);
  return ts != nullptr && ts->premises_from == fuzzy::PremiseSource::kPlant ? 2 * n : n;
}

void CheckRequest(const ExportRequest& request, int joints) {
  if (request.sample_time && !(*request.sample_time > 0.0 && *request.sample_time <= 10.0)) {
    throw std::invalid_argument(
        fmt::format("sample_time: must be in (0, 10] s (got {})", *request.sample_time));
  }
  if (request.torque_limit) {
    if (request.torque_limit->size() != joints) {
      throw std::invalid_argument(fmt::format("torque_limit: {} entries for an arm of {} joints",
                                              request.torque_limit->size(), joints));
    }
    for (int i = 0; i < joints; ++i) {
      const double limit = (*request.torque_limit)(i);
      if (!(limit > 0.0)) {  // +inf: that joint free
        throw std::invalid_argument(
            fmt::format("torque_limit: joint {} must be > 0 (got {})", i + 1, limit));
      }
    }
  }
}

}  // namespace

std::string CIdentifier(const std::string& name) {
  std::string id = name;
  std::replace_if(
      id.begin(), id.end(), [](char c) { return c == '.' || c == '-'; }, '_');
  if (!id.empty() && id[0] >= '0' && id[0] <= '9') id = "c_" + id;
  return id;
}

std::vector<ExportUnit> PlanExport(const Scenario& scenario, const ExportRequest& request) {
  CheckRequest(request, scenario.joints());
  const std::vector<Candidate> all = Candidates(scenario);
  RequireDistinctNames(all);
  std::vector<ExportUnit> units;
  for (const Candidate& c : Select(all, request.only)) {
    ExportUnit unit;
    unit.name = c.name;
    unit.controller = c.controller;
    unit.observer = c.observer;
    unit.joints = scenario.joints();
    ChoosePeriod(scenario, request, &unit);
    ChooseTorqueLimit(scenario, request, &unit);
    unit.readings = Readings(scenario, unit);
    units.push_back(std::move(unit));
  }
  return units;
}

}  // namespace armctl::codegen
