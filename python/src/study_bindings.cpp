// Scenarios and the studies on them, as the CLI has them: design, simulate, roa, robustness,
// sampling. Results are the CLI's JSON as Python objects, with numpy arrays for the runs.

#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <filesystem>

#include "armctl/report/json_export.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/roa.hpp"
#include "armctl/study/robot_regions.hpp"
#include "armctl/study/robustness.hpp"
#include "armctl/study/sampling.hpp"
#include "armctl/study/simulate.hpp"
#include "bindings.hpp"

namespace armctl::python {

namespace py = pybind11;

namespace {

// The designs a command needs, each refused loudly when it failed (as the CLI does).
study::DesignSet DesignedOrThrow(const scenario::Scenario& s) {
  study::DesignSet designs = study::DesignAll(s);
  for (const auto& d : designs.controllers) {
    if (!d.ok()) throw NumericalError(fmt::format("controller '{}': {}", d.name, d.message()));
  }
  for (const auto& d : designs.observers) {
    if (!d.ok()) throw NumericalError(fmt::format("observer '{}': {}", d.name, d.message()));
  }
  return designs;
}

std::vector<std::string> NamesOf(const py::object& names, const char* what) {
  if (names.is_none()) return {};
  if (py::isinstance<py::str>(names)) return {names.cast<std::string>()};
  try {
    return names.cast<std::vector<std::string>>();
  } catch (const py::cast_error&) {
    throw std::invalid_argument(fmt::format("{}: a name or a list of names", what));
  }
}

}  // namespace

void BindStudy(py::module_& m) {
  py::class_<scenario::Scenario>(
      m, "Scenario",
      "A loaded scenario (load_scenario): its arm, controllers, observers, simulations and\n"
      "studies. str() is its resolved TOML (every default filled in).")
      .def_readonly("name", &scenario::Scenario::name)
      .def_readonly("description", &scenario::Scenario::description)
      .def_readonly("plant", &scenario::Scenario::plant)
      .def_property_readonly("joints", &scenario::Scenario::joints,
                             "the arm's joints: a [robot]'s n, or the 2-link [plant]'s 2 (whose "
                             "parameters `plant` holds)")
      .def_property_readonly("controllers",
                             [](const scenario::Scenario& s) {
                               std::vector<std::string> names;
                               for (const auto& c : s.controllers) names.push_back(c.name);
                               return names;
                             })
      .def_property_readonly("observers",
                             [](const scenario::Scenario& s) {
                               std::vector<std::string> names;
                               for (const auto& o : s.observers) names.push_back(o.name);
                               return names;
                             })
      .def_property_readonly("simulations",
                             [](const scenario::Scenario& s) {
                               std::vector<std::string> names;
                               for (const auto& r : s.simulations) names.push_back(r.name);
                               return names;
                             })
      .def("__str__", &scenario::ToToml)
      .def("__repr__", [](const scenario::Scenario& s) {
        return fmt::format("Scenario('{}': {} controllers, {} observers, {} simulations)", s.name,
                           s.controllers.size(), s.observers.size(), s.simulations.size());
      });

  m.def(
      "load_scenario",
      [](const std::string& path_or_text) {
        // Text when it holds a line break or a '=' (no scenario path needs either), else a path.
        if (path_or_text.find_first_of("\n=") != std::string::npos) {
          return scenario::ParseScenario(path_or_text, "<text>");
        }
        if (path_or_text == "thesis") return scenario::ThesisScenario();
        return scenario::LoadScenarioFile(std::filesystem::path(path_or_text));
      },
      py::arg("path_or_text"),
      "A scenario from a TOML file's path, from TOML text, or 'thesis' (the embedded thesis\n"
      "scenario). Raises ValueError naming the file, line, key and reason for bad input (the\n"
      "CLI's messages).");

  m.def(
      "design",
      [](const scenario::Scenario& s) {
        nlohmann::json out = {{"controllers", nlohmann::json::object()},
                              {"observers", nlohmann::json::object()}};
        {
          py::gil_scoped_release release;
          const study::DesignSet designs = DesignedOrThrow(s);
          for (const auto& d : designs.controllers) out["controllers"][d.name] = report::ToJson(d);
          for (const auto& d : designs.observers) out["observers"][d.name] = report::ToJson(d);
        }
        return ToPython(out);
      },
      py::arg("scenario"),
      "Every controller and observer of the scenario, as `armctl design --json`:\n"
      "{'controllers': {NAME: {...}}, 'observers': {NAME: {...}}}. Raises NumericalError when a\n"
      "design fails (named).");

  m.def(
      "simulate",
      [](const scenario::Scenario& s, const py::object& name, unsigned threads) {
        const std::vector<std::string> only = NamesOf(name, "name");
        std::vector<study::SimulationRun> runs;
        {
          py::gil_scoped_release release;
          const study::DesignSet designs = study::DesignAll(s);
          runs = study::RunSimulations(s, designs, only, threads);
        }
        py::dict out;
        for (const auto& run : runs) {
          py::dict d = ToPython(report::ToJson(run));
          d["t"] = Eigen::VectorXd(run.result.t);
          d["x"] = Eigen::MatrixXd(run.result.x);
          d["u"] = Eigen::MatrixXd(run.result.u);
          if (run.result.xhat.size() > 0) d["xhat"] = Eigen::MatrixXd(run.result.xhat);
          out[py::str(run.spec->name)] = d;
        }
        return out;
      },
      py::arg("scenario"), py::arg("name") = py::none(), py::kw_only(), py::arg("threads") = 0,
      "Runs the scenario's simulations (all, or `name`: one name or a list), without the GIL,\n"
      "on `threads` threads (0: all cores). Returns {NAME: {'t' (N,) [s], 'x' (N, 2n) [rad,\n"
      "rad/s], 'u' (N, n) [N m], 'xhat' (N, 2n) with an observer, 'status', 'message',\n"
      "'metrics', ...}} as `armctl simulate --json`. A run whose design failed has status\n"
      "'no design' and no samples.");

  m.def(
      "roa",
      [](const scenario::Scenario& s, const py::object& only, int samples, int grid,
         std::uint64_t seed, unsigned threads) {
        study::RoaOptions o;
        o.only = NamesOf(only, "only");
        o.samples = samples;
        o.grid = grid;
        o.seed = seed;
        o.threads = threads;
        nlohmann::json out = nlohmann::json::object();
        {
          py::gil_scoped_release release;
          if (s.robot) {
            // A [robot]'s regions: sampled only (study/robot_regions.hpp).
            const study::DesignSet designs = study::DesignAll(s);
            for (const auto& r : study::SampleRobotRegions(s, o, designs)) {
              out[r.name] = report::ToJson(r, o);
            }
          } else {
            study::DesignSet designs;
            for (const auto& e : study::AnalyseRegions(s, o, &designs)) {
              out[e.name] = report::ToJson(e, o);
            }
          }
        }
        return ToPython(out);
      },
      py::arg("scenario"), py::kw_only(), py::arg("only") = py::none(), py::arg("samples") = 1000,
      py::arg("grid") = 21, py::arg("seed") = 1, py::arg("threads") = 0,
      "Regions of attraction of every strategy (or those in `only`), as `armctl roa --json`'s\n"
      "'roa' object: certified ellipsoids and sampled initial states (on a [robot]: sampled\n"
      "only, 'certified' None with the reason).");

  m.def(
      "robustness",
      [](const scenario::Scenario& s, const py::object& only, std::optional<int> samples,
         std::optional<std::uint64_t> seed, int search_runs, bool certify, unsigned threads) {
        study::RobustnessOptions o;
        o.only = NamesOf(only, "only");
        o.samples = samples;
        o.seed = seed;
        o.worst_case_runs = search_runs;
        o.certify = certify;
        o.threads = threads;
        nlohmann::json out;
        {
          py::gil_scoped_release release;
          const study::DesignSet designs = DesignedOrThrow(s);
          out = report::ToJson(study::AnalyseRobustness(s, designs, o));
        }
        return ToPython(out);
      },
      py::arg("scenario"), py::kw_only(), py::arg("only") = py::none(),
      py::arg("samples") = py::none(), py::arg("seed") = py::none(), py::arg("search_runs") = 200,
      py::arg("certify") = true, py::arg("threads") = 0,
      "Monte Carlo over the scenario's [uncertainty] arms, as `armctl robustness --json`'s\n"
      "'robustness' object (per simulation: success rate, metric quantiles, worst arm, worst\n"
      "case of a local search, certified robust stability).");

  m.def(
      "sampling",
      [](const scenario::Scenario& s, const py::object& only, std::optional<double> delay,
         unsigned threads) {
        study::SamplingOptions o;
        o.only = NamesOf(only, "only");
        o.delay = delay;
        o.threads = threads;
        nlohmann::json out = nlohmann::json::object();
        {
          py::gil_scoped_release release;
          study::DesignSet designs;
          for (const auto& e : study::AnalyseSampling(s, o, &designs))
            out[e.name] = report::ToJson(e);
        }
        return ToPython(out);
      },
      py::arg("scenario"), py::kw_only(), py::arg("only") = py::none(),
      py::arg("delay") = py::none(), py::arg("threads") = 0,
      "The largest stable sample period T* of every controller and pair, as `armctl sampling\n"
      "--json`'s 'sampling' object.");
}

}  // namespace armctl::python
