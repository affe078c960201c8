#include "armctl/study/validate.hpp"

#include <map>

namespace armctl::study {

namespace {

using scenario::PlantKind;

// The digital controller both plants run under: the spec's own, else a zero-order hold at the
// MuJoCo step (what MuJoCo's stepped plant does with a continuous controller anyway).
sim::Sampling CommonSampling(const scenario::SimulationSpec& spec) {
  sim::Sampling sampling =
      spec.options.sampling.value_or(sim::Sampling{spec.mujoco_timestep, 0.0, {}});
  sampling.delay_is_solve_time = false;  // the same delay on both plants: none, not two clocks
  return sampling;
}

// The three runs a pair compares, named after the spec: each plant under the common sampled
// controller, and the analytic plant under the continuous one.
std::string Twin(const std::string& name, const char* what) { return name + "@" + what; }

// A run of a direct discrete design: it has no continuous counterpart.
bool RunsDiscreteDesign(const scenario::Scenario& s, const scenario::SimulationSpec& spec) {
  const scenario::ControllerSpec* c =
      spec.controller ? s.FindController(*spec.controller) : nullptr;
  const scenario::ObserverSpec* o = spec.observer ? s.FindObserver(*spec.observer) : nullptr;
  return (c != nullptr && c->sample_time) || (o != nullptr && o->sample_time);
}

// `continuous_needed`: the continuous run on the analytic plant is to be made too.
void AddRuns(const scenario::SimulationSpec& spec, bool continuous_needed,
             std::vector<scenario::SimulationSpec>* runs) {
  for (const PlantKind plant : {PlantKind::kNonlinear, PlantKind::kMujoco}) {
    scenario::SimulationSpec twin = spec;
    twin.name = Twin(spec.name, plant == PlantKind::kNonlinear ? "model-zoh" : "mujoco-zoh");
    twin.plant = plant;
    twin.options.sampling = CommonSampling(spec);
    runs->push_back(std::move(twin));
  }
  if (continuous_needed) {
    scenario::SimulationSpec twin = spec;
    twin.name = Twin(spec.name, "model");
    twin.plant = PlantKind::kNonlinear;
    twin.options.DropSampling();
    runs->push_back(std::move(twin));
  }
}

std::array<double, 4> MaxAbsDifference(const sim::SimulationResult& a,
                                       const sim::SimulationResult& b) {
  const Eigen::VectorXd diff = (b.x - a.x).cwiseAbs().colwise().maxCoeff();
  return {diff(0), diff(1), diff(2), diff(3)};
}

// One pair's entry from its three runs (two for a discrete design: `model` is null).
ValidationEntry Compare(const scenario::SimulationSpec& spec, const SimulationRun& model_zoh,
                        const SimulationRun& mujoco_zoh, const SimulationRun* model) {
  ValidationEntry e;
  e.name = spec.name;
  e.sample_time = CommonSampling(spec).sample_time;
  for (const SimulationRun* run : {&model_zoh, &mujoco_zoh, model}) {
    if (run != nullptr && run->skipped) {
      e.status = RunStatus::kNoDesign;
      e.message = *run->skipped;
      return e;
    }
  }
  const std::pair<const SimulationRun*, const char*> sides[] = {
      {&model_zoh, "model"}, {&mujoco_zoh, "mujoco"}, {model, "continuous model"}};
  for (const auto& [run, label] : sides) {
    if (run != nullptr && !run->result.ok()) {
      e.status = StatusOf(run->result.status);
      e.message = std::string(label) + ": " + run->result.message;
      return e;
    }
  }
  e.status = RunStatus::kOk;
  e.max_abs_diff = MaxAbsDifference(model_zoh.result, mujoco_zoh.result);
  if (model != nullptr) e.sampling_diff = MaxAbsDifference(model->result, model_zoh.result);
  return e;
}

}  // namespace

std::vector<ValidationEntry> RunValidation(const scenario::Scenario& s, const DesignSet& designs,
                                           unsigned threads,
                                           const std::vector<SimulationRun>* done) {
  scenario::RequireTwoLinkArm(s, "the MuJoCo validation");
  // Runs already made, by name: a continuous run on the analytic plant is reused.
  std::map<std::string, const SimulationRun*> known;
  if (done != nullptr) {
    for (const SimulationRun& run : *done) known[run.spec->name] = &run;
  }
  const auto continuous_known = [&](const scenario::SimulationSpec& spec) {
    return spec.plant == PlantKind::kNonlinear && !spec.options.sampling &&
           known.count(spec.name) > 0;
  };
  // Every missing run of every pair, in one parallel batch.
  scenario::Scenario missing = s;
  missing.simulations.clear();
  std::vector<const scenario::SimulationSpec*> pairs;
  for (const auto& spec : s.simulations) {
    if (spec.plant == PlantKind::kLinear) continue;
    pairs.push_back(&spec);
    AddRuns(spec, !continuous_known(spec) && !RunsDiscreteDesign(s, spec), &missing.simulations);
  }
  const std::vector<SimulationRun> runs = missing.simulations.empty()
                                              ? std::vector<SimulationRun>{}
                                              : RunSimulations(missing, designs, {}, threads);
  std::map<std::string, const SimulationRun*> made;
  for (const SimulationRun& run : runs) made[run.spec->name] = &run;

  std::vector<ValidationEntry> out;
  for (const scenario::SimulationSpec* spec : pairs) {
    const SimulationRun* model = RunsDiscreteDesign(s, *spec) ? nullptr
                                 : continuous_known(*spec)    ? known[spec->name]
                                                              : made[Twin(spec->name, "model")];
    out.push_back(Compare(*spec, *made[Twin(spec->name, "model-zoh")],
                          *made[Twin(spec->name, "mujoco-zoh")], model));
  }
  return out;
}

}  // namespace armctl::study
