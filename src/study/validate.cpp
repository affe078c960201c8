#include "armctl/study/validate.hpp"

#include "armctl/study/simulate.hpp"

namespace armctl::study {

std::vector<ValidationEntry> RunValidation(const scenario::Scenario& s, const DesignSet& designs,
                                           unsigned threads) {
  // The same runs twice, once per plant, in one parallel batch.
  scenario::Scenario pairs = s;
  pairs.simulations.clear();
  std::vector<std::string> names;
  for (const auto& spec : s.simulations) {
    if (spec.plant == "linear") continue;
    names.push_back(spec.name);
    scenario::SimulationSpec analytic = spec, multibody = spec;
    analytic.name = spec.name + "@model";
    analytic.plant = "nonlinear";
    multibody.name = spec.name + "@mujoco";
    multibody.plant = "mujoco";
    pairs.simulations.push_back(analytic);
    pairs.simulations.push_back(multibody);
  }
  const std::vector<SimulationRun> runs = RunSimulations(pairs, designs, {}, threads);
  std::vector<ValidationEntry> out;
  for (size_t i = 0; i < names.size(); ++i) {
    const SimulationRun& a = runs[2 * i];
    const SimulationRun& b = runs[2 * i + 1];
    ValidationEntry e;
    e.name = names[i];
    if (a.result.ok() && b.result.ok()) {
      e.status = "ok";
      const Eigen::VectorXd diff = (b.result.x - a.result.x).cwiseAbs().colwise().maxCoeff();
      e.max_abs_diff = std::array<double, 4>{diff(0), diff(1), diff(2), diff(3)};
    } else {
      e.status = "failed";
      e.message = !a.result.ok() ? "model: " + a.result.message : "mujoco: " + b.result.message;
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace armctl::study
