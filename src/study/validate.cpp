#include "armctl/study/validate.hpp"

#include <map>

namespace armctl::study {

std::vector<ValidationEntry> RunValidation(const scenario::Scenario& s, const DesignSet& designs,
                                           unsigned threads,
                                           const std::vector<SimulationRun>* done) {
  // Results already made, by name (their plant is the spec's own).
  using scenario::PlantKind;
  std::map<std::string, const SimulationRun*> known;
  if (done != nullptr) {
    for (const SimulationRun& run : *done) known[run.spec->name] = &run;
  }
  // The missing side of every pair, all in one parallel batch.
  scenario::Scenario missing = s;
  missing.simulations.clear();
  std::vector<std::string> names;
  for (const auto& spec : s.simulations) {
    if (spec.plant == PlantKind::kLinear) continue;
    names.push_back(spec.name);
    for (const PlantKind plant : {PlantKind::kNonlinear, PlantKind::kMujoco}) {
      if (spec.plant == plant && known.count(spec.name) > 0) continue;
      scenario::SimulationSpec twin = spec;
      twin.name = spec.name + "@" + scenario::ToString(plant);
      twin.plant = plant;
      missing.simulations.push_back(twin);
    }
  }
  const std::vector<SimulationRun> runs = missing.simulations.empty()
                                              ? std::vector<SimulationRun>{}
                                              : RunSimulations(missing, designs, {}, threads);
  for (const SimulationRun& run : runs) known[run.spec->name] = &run;

  std::vector<ValidationEntry> out;
  for (const auto& name : names) {
    const scenario::SimulationSpec& spec = *s.FindSimulation(name);
    const auto side = [&](PlantKind plant) {
      return spec.plant == plant && known.count(name) > 0
                 ? known[name]
                 : known[name + "@" + scenario::ToString(plant)];
    };
    const SimulationRun& ra = *side(PlantKind::kNonlinear);
    const SimulationRun& rb = *side(PlantKind::kMujoco);
    const sim::SimulationResult& a = ra.result;
    const sim::SimulationResult& b = rb.result;
    ValidationEntry e;
    e.name = name;
    if (ra.skipped || rb.skipped) {
      e.status = RunStatus::kNoDesign;
      e.message = ra.skipped ? *ra.skipped : *rb.skipped;
    } else if (a.ok() && b.ok()) {
      e.status = RunStatus::kOk;
      const Eigen::VectorXd diff = (b.x - a.x).cwiseAbs().colwise().maxCoeff();
      e.max_abs_diff = std::array<double, 4>{diff(0), diff(1), diff(2), diff(3)};
    } else {
      e.status = StatusOf(!a.ok() ? a.status : b.status);
      e.message = !a.ok() ? "model: " + a.message : "mujoco: " + b.message;
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace armctl::study
