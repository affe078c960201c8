#include "armctl/study/design.hpp"

#include <fmt/format.h>

#include <type_traits>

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
void WarnUnstable(const Eigen::VectorXcd& poles, bool observer, std::vector<std::string>* out) {
  int unstable = 0;
  for (Eigen::Index i = 0; i < poles.size(); ++i) unstable += !(poles(i).real() < 0.0);
  if (unstable > 0) {
    out->push_back(fmt::format("{} of the {} {} have Re >= 0: the {} is unstable", unstable,
                               poles.size(), observer ? "error poles" : "closed-loop poles",
                               observer ? "estimation error" : "closed loop"));
  }
}

// The design of each controller kind.
ControllerDesign::Result Design(const linear::StateSpace& sys, const scenario::LqrSpec& k) {
  control::LqrOptions options;
  options.N = k.N;
  return control::Lqr(sys.A, sys.B, k.Q, k.R, options);
}

ControllerDesign::Result Design(const linear::StateSpace& sys, const scenario::PlaceSpec& k) {
  return control::PlacePoles(sys.A, sys.B, k.poles);
}

}  // namespace

bool Succeeded(const DesignStatus& status) {
  return std::visit(
      [](auto s) {
        if constexpr (std::is_same_v<decltype(s), lmi::LmiStatus>) {
          return s == lmi::LmiStatus::kFeasible;
        } else {
          return s == decltype(s)::kSuccess;
        }
      },
      status);
}

const char* ToString(const DesignStatus& status) {
  return std::visit([](auto s) { return ToString(s); }, status);
}

DesignStatus ControllerDesign::status() const {
  return std::visit(
      [](const auto& r) -> DesignStatus {
        if constexpr (std::is_same_v<std::decay_t<decltype(r)>, FuzzyDesignOn>) {
          return r.fuzzy.status;
        } else {
          return r.status;
        }
      },
      result);
}

const std::string& ControllerDesign::message() const {
  return std::visit(
      [](const auto& r) -> const std::string& {
        if constexpr (std::is_same_v<std::decay_t<decltype(r)>, FuzzyDesignOn>) {
          return r.fuzzy.message;
        } else {
          return r.message;
        }
      },
      result);
}

const char* ControllerDesign::type() const {
  constexpr const char* kNames[] = {"lqr", "place", "ts-pdc"};
  return kNames[result.index()];
}

const Eigen::MatrixXd* ControllerDesign::K() const {
  if (const auto* r = std::get_if<control::LqrResult>(&result)) return &r->K;
  if (const auto* r = std::get_if<control::PlacementResult>(&result)) return &r->K;
  return nullptr;
}

const Eigen::VectorXcd* ControllerDesign::closed_loop_poles() const {
  if (const auto* r = std::get_if<control::LqrResult>(&result)) return &r->closed_loop_poles;
  if (const auto* r = std::get_if<control::PlacementResult>(&result)) return &r->achieved;
  return nullptr;
}

DesignStatus ObserverDesign::status() const {
  if (const auto* l = luenberger()) {
    return std::visit([](auto s) -> DesignStatus { return s; }, l->status);
  }
  return fuzzy()->fuzzy.status;
}

const std::string& ObserverDesign::message() const {
  return luenberger() ? luenberger()->message : fuzzy()->fuzzy.message;
}

const char* ObserverDesign::type() const {
  if (fuzzy()) return "ts";
  return std::holds_alternative<control::PlacementStatus>(luenberger()->status) ? "place" : "lqr";
}

std::shared_ptr<const fuzzy::TsModel> MakeTsModel(const model::ArmParameters& plant,
                                                  const scenario::TsModelSpec& spec) {
  return std::make_shared<const fuzzy::TsModel>(plant, spec.model, spec.box);
}

lmi::LmiOptions FuzzyLmiOptions() {
  lmi::LmiOptions o;
  o.shift_nonstrict = true;
  return o;
}

fuzzy::PdcOptions PdcOptionsFor(const scenario::TsPdcSpec& spec) {
  fuzzy::PdcOptions o;
  o.decay = spec.decay.value_or(0.0);
  o.conditions = spec.conditions;
  o.x0 = spec.x0;
  o.input_bound = spec.input_bound;
  o.gain_bound = spec.gain_bound;
  o.lmi = FuzzyLmiOptions();
  return o;
}

fuzzy::FuzzyDesign DesignPdcFor(const fuzzy::TsModel& model, const scenario::TsPdcSpec& spec,
                                std::optional<double> decay) {
  fuzzy::PdcOptions o = PdcOptionsFor(spec);
  if (decay) o.decay = *decay;
  if (spec.minimize_gain) return fuzzy::MinimizePdcGain(model, o);
  if (decay || spec.decay) return fuzzy::DesignPdc(model, o);
  return fuzzy::MaximizePdcDecay(model, o, kMaxDecaySearched);
}

fuzzy::FuzzyDesign DesignFuzzyObserverFor(const fuzzy::TsModel& model,
                                          const scenario::TsObserverSpec& spec,
                                          std::optional<double> decay) {
  fuzzy::ObserverOptions o;
  o.decay = decay.value_or(spec.decay);
  o.lmi = FuzzyLmiOptions();
  return fuzzy::DesignFuzzyObserver(model, o);
}

ControllerDesign DesignController(const model::ArmParameters& plant,
                                  const scenario::ControllerSpec& spec) {
  ControllerDesign d;
  d.name = spec.name;
  d.linearization = linear::LinearizeAtConfiguration(plant, spec.at);
  if (const auto* ts = std::get_if<scenario::TsPdcSpec>(&spec.kind)) {
    FuzzyDesignOn f{MakeTsModel(plant, ts->ts), {}};
    f.fuzzy = DesignPdcFor(*f.ts_model, *ts);
    const bool capped = f.fuzzy.ok() && !ts->decay && !ts->minimize_gain &&
                        f.fuzzy.decay >= kMaxDecaySearched - 1e-2;
    d.result = std::move(f);
    d.stable = d.ok();
    if (capped) {
      d.warnings.push_back(
          fmt::format("decay: at least {:g}: the upper end of the search", kMaxDecaySearched));
    }
    return d;
  }
  if (const auto* lqr = std::get_if<scenario::LqrSpec>(&spec.kind)) {
    d.result = Design(d.linearization.sys, *lqr);
  } else {
    d.result = Design(d.linearization.sys, std::get<scenario::PlaceSpec>(spec.kind));
  }
  if (const auto* r = std::get_if<control::PlacementResult>(&d.result)) d.warnings = r->warnings;
  if (d.ok()) {
    d.stable = Hurwitz(*d.closed_loop_poles());
    WarnUnstable(*d.closed_loop_poles(), false, &d.warnings);
  }
  return d;
}

ObserverDesign DesignObserver(const model::ArmParameters& plant,
                              const scenario::ObserverSpec& spec) {
  ObserverDesign d;
  d.name = spec.name;
  d.linearization = linear::LinearizeAtConfiguration(plant, spec.at);
  const linear::StateSpace& sys = d.linearization.sys;
  if (const auto* ts = std::get_if<scenario::TsObserverSpec>(&spec.kind)) {
    FuzzyDesignOn f{MakeTsModel(plant, ts->ts), {}};
    f.fuzzy = DesignFuzzyObserverFor(*f.ts_model, *ts);
    d.result = std::move(f);
    d.premises_from = ts->premises_from;
    d.stable = d.ok();
    return d;
  }
  control::ObserverDesign r;
  if (const auto* lqr = std::get_if<scenario::LqrSpec>(&spec.kind)) {
    r = control::LqrObserver(sys.A, sys.C, lqr->Q, lqr->R);
  } else {
    d.requested_poles = std::get<scenario::PlaceSpec>(spec.kind).poles;
    r = control::PlaceObserver(sys.A, sys.C, d.requested_poles);
  }
  d.warnings = r.warnings;
  d.result = std::move(r);
  if (d.ok()) {
    d.stable = Hurwitz(d.luenberger()->poles);
    WarnUnstable(d.luenberger()->poles, true, &d.warnings);
  }
  return d;
}

const ControllerDesign* DesignSet::FindController(std::string_view name) const {
  for (const auto& d : controllers) {
    if (d.name == name) return &d;
  }
  return nullptr;
}

const ObserverDesign* DesignSet::FindObserver(std::string_view name) const {
  for (const auto& d : observers) {
    if (d.name == name) return &d;
  }
  return nullptr;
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
