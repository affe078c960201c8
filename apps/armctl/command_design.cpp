// armctl design: every linear controller and observer of the scenario (thesis 3.2-3.5).

#include <fmt/format.h>

#include <cmath>
#include <cstdio>

#include "armctl/linear/analysis.hpp"
#include "armctl/overloaded.hpp"
#include "armctl/report/json_export.hpp"
#include "armctl/study/design.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

namespace {

std::string FuzzyText(const char* kind, const std::string& name, const std::string& type,
                      const fuzzy::TsModel& m, const fuzzy::FuzzyDesign& f) {
  std::string out = fmt::format("{} '{}' ({}, {} model, {} rules)\n", kind, name, type,
                                fuzzy::ToString(m.kind()), m.rules());
  out += "  premise bounds over the box:";
  for (const auto& b : m.premise_bounds())
    out += fmt::format(" {} [{:.5g}, {:.5g}]", b.name, b.lo, b.hi);
  out += fmt::format("\n  decay rate {:.4g}, certified {}, largest LMI eigenvalue {:.3g}\n",
                     f.decay, f.ok() ? "yes" : "no", f.lmi_max_eigenvalue);
  if (f.sample_time) {
    out += fmt::format("  discrete design at T = {:g} s on the ZOH vertices: decay radius {:.6g}\n",
                       *f.sample_time, std::exp(-f.decay * *f.sample_time));
  }
  out += fmt::format("  largest gain norm {:.4g}, cond(X) {:.4g}, {} in {:.3f} s ({})\n",
                     f.max_gain_norm, f.cond_X, f.solver, f.solve_time_s,
                     f.solves > 1 ? fmt::format("the last of {} solves", f.solves) : "1 solve");
  if (f.gain_bound) out += fmt::format("  certified gain bound {:.4g}\n", *f.gain_bound);
  if (f.robust_vertices > 0) {
    out += fmt::format(
        "  robust: stability and decay certified on every arm of [uncertainty] ({} plant "
        "vertices)\n",
        f.robust_vertices);
  }
  return out;
}

// ", discrete at T = ... s" for a direct discrete design.
std::string DiscreteNote(const std::optional<double>& T) {
  return T ? fmt::format(", discrete at T = {:g} s", *T) : std::string();
}

std::string Warnings(const std::vector<std::string>& warnings) {
  std::string out;
  for (const auto& w : warnings) out += fmt::format("  warning: {}\n", w);
  return out;
}

std::string ControllerText(const study::ControllerDesign& d) {
  // The linear gain's lines (the gain about the operating point and its poles).
  const auto linear = [&](const std::string& heading) {
    std::string out = heading;
    out += FormatMatrix("  K", *d.K(), 4);
    out += fmt::format("  closed-loop poles{}: {} ({})\n", d.sample_time ? " (z-plane)" : "",
                       linear::FormatComplexList(*d.closed_loop_poles()),
                       d.stable ? "stable" : "UNSTABLE");
    return out;
  };
  const std::string linearised =
      fmt::format("controller '{}' ({}, linearised at q = [{}, {}]{})\n", d.name, d.type(),
                  d.linearization.x0(0), d.linearization.x0(1), DiscreteNote(d.sample_time));
  const std::string text = std::visit(
      Overloaded{[&](const control::LqrResult& r) {
                   return linear(linearised) +
                          fmt::format("  relative Riccati residual: {:.2e}\n", r.relative_residual);
                 },
                 [&](const control::PlacementResult& p) {
                   return linear(linearised) +
                          fmt::format(
                              "  eigenvector condition number: {:.4g}, largest pole error: "
                              "{:.2e}\n",
                              p.eigenvector_condition, p.max_relative_error);
                 },
                 [&](const study::FuzzyDesignOn& f) {
                   return FuzzyText("controller", d.name, d.type(), *f.ts_model, f.fuzzy);
                 },
                 [&](const study::PdGravityDesignOn& p) {
                   const control::PdGains& g = p.pd.gains;
                   return linear(fmt::format(
                       "controller '{}' ({}, u = G(q) - Kp (q - q*) - Kd dq, q* = [{}, {}])\n"
                       "  Kp = diag({:.6g}, {:.6g}) N m/rad, Kd = diag({:.6g}, {:.6g}) N m s/rad\n"
                       "  the law linearised at q*:\n",
                       d.name, d.type(), p.pd.target(0), p.pd.target(1), g.kp(0), g.kp(1), g.kd(0),
                       g.kd(1)));
                 }},
      d.result);
  return text + Warnings(d.warnings);
}

std::string ObserverText(const study::ObserverDesign& d) {
  return std::visit(
      Overloaded{[&](const control::ObserverDesign& l) {
                   std::string out = fmt::format(
                       "observer '{}' ({}, linearised at q = [{}, {}]{})\n", d.name, d.type(),
                       d.linearization.x0(0), d.linearization.x0(1),
                       d.sample_time ? fmt::format("{}, {} form", DiscreteNote(d.sample_time),
                                                   linear::ToString(d.form))
                                     : std::string());
                   out += FormatMatrix("  L", l.L, 4);
                   out += fmt::format(
                       "  error poles {}: {} ({})\n", d.sample_time ? "(z-plane)" : "eig(A - LC)",
                       linear::FormatComplexList(l.poles), d.stable ? "stable" : "UNSTABLE");
                   // A Riccati design (lqr) has a residual; a placement (place) has none.
                   if (std::holds_alternative<control::LqrStatus>(l.status)) {
                     out += fmt::format("  relative Riccati residual (dual): {:.2e}\n",
                                        l.relative_residual);
                   }
                   return out + Warnings(d.warnings);
                 },
                 [&](const study::FuzzyDesignOn& f) {
                   return FuzzyText("observer", d.name, d.type(), *f.ts_model, f.fuzzy);
                 }},
      d.result);
}

int RunDesign(const GlobalOptions& global, const std::string& only, bool json) {
  const scenario::Scenario s = LoadSelectedScenario(global);
  if (!only.empty() && s.FindController(only) == nullptr && s.FindObserver(only) == nullptr) {
    throw std::invalid_argument(
        fmt::format("--only: no controller or observer named '{}' in {}", only, s.source));
  }
  const auto wanted = [&only](const std::string& name) { return only.empty() || name == only; };

  // Design first, print after: a refusal leaves nothing half-printed.
  std::vector<study::ControllerDesign> controllers;
  std::vector<study::ObserverDesign> observers;
  for (const auto& spec : s.controllers) {
    if (!wanted(spec.name)) continue;
    controllers.push_back(
        study::DesignController(s.plant, spec, s.uncertainty ? &*s.uncertainty : nullptr));
    RequireDesigned(controllers.back());
  }
  for (const auto& spec : s.observers) {
    if (!wanted(spec.name)) continue;
    observers.push_back(study::DesignObserver(s.plant, spec));
    RequireDesigned(observers.back());
  }

  if (json) {
    nlohmann::json out = {{"controllers", nlohmann::json::object()},
                          {"observers", nlohmann::json::object()}};
    for (const auto& d : controllers) out["controllers"][d.name] = report::ToJson(d);
    for (const auto& d : observers) out["observers"][d.name] = report::ToJson(d);
    fmt::print("{}\n", out.dump(2));
    return kOk;
  }
  std::string text;
  for (const auto& d : controllers) text += ControllerText(d) + "\n";
  for (const auto& d : observers) text += ObserverText(d) + "\n";
  if (text.empty()) text = "the scenario defines no controllers or observers\n";
  fmt::print("{}", text);
  return kOk;
}

}  // namespace

void RegisterDesignCommands(CLI::App& app, const GlobalOptions& global,
                            std::vector<std::pair<CLI::App*, CommandBody>>& commands) {
  auto only = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* design =
      app.add_subcommand("design", "design every controller and observer of the scenario");
  design->add_option("--only", *only, "design only the controller or observer of this name");
  design->add_flag("--json", *json, "one JSON object on stdout");
  commands.emplace_back(design, [&global, only, json] { return RunDesign(global, *only, *json); });
}

}  // namespace armctl::cli
