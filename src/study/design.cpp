#include "armctl/study/design.hpp"

#include <fmt/format.h>

#include "armctl/control/lqr.hpp"
#include "armctl/control/observer_design.hpp"
#include "armctl/control/pole_placement.hpp"

namespace armctl::study {

namespace {

// The bisection's upper end for decay = "max" (MaximizePdcDecay's default).
constexpr double kMaxDecaySearched = 5.0;

// True when every pole lies in the open left half plane.
bool Hurwitz(const Eigen::VectorXcd& poles) {
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    if (!(poles(i).real() < 0.0)) return false;
  }
  return poles.size() > 0;
}

// A warning for poles that leave the loop unstable (a placement does what it is asked).
void WarnUnstable(const Eigen::VectorXcd& poles, const char* what, std::vector<std::string>* out) {
  int unstable = 0;
  for (Eigen::Index i = 0; i < poles.size(); ++i) unstable += !(poles(i).real() < 0.0);
  if (unstable > 0) {
    out->push_back(
        fmt::format("{} of the {} {} have Re >= 0: the {} is unstable", unstable, poles.size(),
                    what, std::string(what) == "error poles" ? "estimation error" : "closed loop"));
  }
}

}  // namespace

std::shared_ptr<const fuzzy::TsModel> MakeTsModel(const model::ArmParameters& plant,
                                                  const scenario::LinearDesignSpec& spec) {
  const fuzzy::TsModelKind kind = spec.ts_model == "exact"   ? fuzzy::TsModelKind::kExact
                                  : spec.ts_model == "naive" ? fuzzy::TsModelKind::kNaive
                                                             : fuzzy::TsModelKind::kThesis;
  return std::make_shared<const fuzzy::TsModel>(plant, kind, spec.box);
}

lmi::LmiOptions FuzzyLmiOptions() {
  lmi::LmiOptions o;
  o.shift_nonstrict = true;
  return o;
}

fuzzy::PdcOptions PdcOptionsFor(const scenario::LinearDesignSpec& spec) {
  fuzzy::PdcOptions o;
  o.decay = spec.decay.value_or(0.0);
  o.conditions = spec.conditions == "tuan2001" ? fuzzy::PdcConditions::kTuan2001
                                               : fuzzy::PdcConditions::kThesis;
  o.x0 = spec.ts_x0;
  o.input_bound = spec.input_bound;
  o.gain_bound = spec.gain_bound;
  o.lmi = FuzzyLmiOptions();
  return o;
}

LinearControllerDesign DesignController(const model::ArmParameters& plant,
                                        const scenario::LinearDesignSpec& spec) {
  LinearControllerDesign d;
  d.name = spec.name;
  d.type = spec.type;
  d.linearization = linear::LinearizeAtConfiguration(plant, spec.at);
  const linear::StateSpace& sys = d.linearization.sys;
  if (spec.type == "ts-pdc") {
    d.ts_model = MakeTsModel(plant, spec);
    const fuzzy::PdcOptions o = PdcOptionsFor(spec);
    if (spec.minimize_gain) {
      d.fuzzy = fuzzy::MinimizePdcGain(*d.ts_model, o);
    } else if (spec.decay) {
      d.fuzzy = fuzzy::DesignPdc(*d.ts_model, o);
    } else {
      d.fuzzy = fuzzy::MaximizePdcDecay(*d.ts_model, o, kMaxDecaySearched);
    }
    d.ok = d.fuzzy.ok;
    d.message = d.fuzzy.message;
    d.stable = d.ok;
    if (d.ok && !spec.decay && !spec.minimize_gain && d.fuzzy.decay >= kMaxDecaySearched - 1e-2) {
      d.warnings.push_back(
          fmt::format("decay: at least {:g}: the upper end of the search", kMaxDecaySearched));
    }
    return d;
  }
  if (spec.type == "lqr") {
    control::LqrOptions options;
    options.N = spec.N;
    const control::LqrResult r = control::Lqr(sys.A, sys.B, spec.Q, spec.R, options);
    d.ok = r.ok();
    d.message = r.message;
    d.K = r.K;
    d.P = r.P;
    d.riccati_residual = r.relative_residual;
    d.closed_loop_poles = r.closed_loop_poles;
  } else {
    const control::PlacementResult r = control::PlacePoles(sys.A, sys.B, spec.poles);
    d.ok = r.ok();
    d.message = r.message;
    d.K = r.K;
    d.requested_poles = r.requested;
    d.closed_loop_poles = r.achieved;
    d.eigenvector_condition = r.eigenvector_condition;
    d.max_relative_pole_error = r.max_relative_error;
    d.warnings = r.warnings;
  }
  d.stable = d.ok && Hurwitz(d.closed_loop_poles);
  if (d.ok) WarnUnstable(d.closed_loop_poles, "closed-loop poles", &d.warnings);
  return d;
}

LinearObserverDesign DesignObserver(const model::ArmParameters& plant,
                                    const scenario::LinearDesignSpec& spec) {
  LinearObserverDesign d;
  d.name = spec.name;
  d.type = spec.type;
  d.linearization = linear::LinearizeAtConfiguration(plant, spec.at);
  const linear::StateSpace& sys = d.linearization.sys;
  if (spec.type == "ts") {
    d.ts_model = MakeTsModel(plant, spec);
    fuzzy::ObserverOptions o;
    o.decay = spec.decay.value_or(0.0);
    o.lmi = FuzzyLmiOptions();
    d.fuzzy = fuzzy::DesignFuzzyObserver(*d.ts_model, o);
    d.ok = d.fuzzy.ok;
    d.message = d.fuzzy.message;
    d.stable = d.ok;
    return d;
  }
  const control::ObserverDesign r = spec.type == "lqr"
                                        ? control::LqrObserver(sys.A, sys.C, spec.Q, spec.R)
                                        : control::PlaceObserver(sys.A, sys.C, spec.poles);
  d.ok = r.ok;
  d.message = r.message;
  d.L = r.L;
  d.poles = r.poles;
  d.P = r.P;
  d.riccati_residual = r.relative_residual;
  d.requested_poles = spec.poles;
  d.eigenvector_condition = r.eigenvector_condition;
  d.warnings = r.warnings;
  d.stable = d.ok && Hurwitz(d.poles);
  if (d.ok) WarnUnstable(d.poles, "error poles", &d.warnings);
  return d;
}

DesignSet DesignAll(const scenario::Scenario& scenario) {
  DesignSet set;
  for (const auto& spec : scenario.controllers) {
    set.controllers.push_back(DesignController(scenario.plant, spec));
  }
  for (const auto& spec : scenario.observers) {
    set.observers.push_back(DesignObserver(scenario.plant, spec));
  }
  return set;
}

}  // namespace armctl::study
