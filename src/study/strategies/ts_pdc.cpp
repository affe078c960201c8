// The "ts-pdc" controller kind, a PDC by LMIs on a TS model of the arm (thesis sections
// 4.3-4.4), and the "ts" observer kind on the same kind of model (section 4.5).

#include <fmt/format.h>

#include "kinds.hpp"

namespace armctl::study {

namespace {

// The bisection's upper end for decay = "max" (MaximizePdcDecay's default).
constexpr double kMaxDecaySearched = 5.0;

}  // namespace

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
                                std::optional<double> decay, std::optional<double> sample_time,
                                std::shared_ptr<const fuzzy::UncertainArmModel> robust) {
  fuzzy::PdcOptions o = PdcOptionsFor(spec);
  if (decay) o.decay = *decay;
  o.sample_time = sample_time;
  o.robust = std::move(robust);
  if (spec.minimize_gain) return fuzzy::MinimizePdcGain(model, o);
  if (decay || spec.decay) return fuzzy::DesignPdc(model, o);
  return fuzzy::MaximizePdcDecay(model, o, kMaxDecaySearched);
}

fuzzy::FuzzyDesign DesignFuzzyObserverFor(const fuzzy::TsModel& model,
                                          const scenario::TsObserverSpec& spec,
                                          std::optional<double> decay,
                                          std::optional<double> sample_time) {
  fuzzy::ObserverOptions o;
  o.decay = decay.value_or(spec.decay);
  o.sample_time = sample_time;
  o.lmi = FuzzyLmiOptions();
  return fuzzy::DesignFuzzyObserver(model, o);
}

namespace kinds {

ControllerDesign Design(ControllerDesign d, const DesignInput& in,
                        const scenario::TsPdcSpec& spec) {
  FuzzyDesignOn f{MakeTsModel(in.plant, spec.ts), {}};
  std::shared_ptr<const fuzzy::UncertainArmModel> robust;
  if (spec.robust) {
    if (in.uncertainty == nullptr) {
      throw std::invalid_argument(
          fmt::format("controller '{}': robust needs an [uncertainty] table", d.name));
    }
    robust = std::make_shared<const fuzzy::UncertainArmModel>(
        scenario::RangesOf(in.plant, *in.uncertainty), spec.ts.box,
        fuzzy::GravityCompensation::kNominal);
  }
  f.fuzzy = DesignPdcFor(*f.ts_model, spec, std::nullopt, d.sample_time, std::move(robust));
  const bool capped = f.fuzzy.ok() && !spec.decay && !spec.minimize_gain &&
                      f.fuzzy.decay >= kMaxDecaySearched - 1e-2;
  d.stable = f.fuzzy.ok();
  d.result = std::move(f);
  if (capped) {
    d.warnings.push_back(
        fmt::format("decay: at least {:g}: the upper end of the search", kMaxDecaySearched));
  }
  return d;
}

ObserverDesign Design(ObserverDesign d, const DesignInput& in,
                      const scenario::TsObserverSpec& spec) {
  FuzzyDesignOn f{MakeTsModel(in.plant, spec.ts), {}};
  f.fuzzy = DesignFuzzyObserverFor(*f.ts_model, spec, std::nullopt, d.sample_time);
  d.stable = f.fuzzy.ok();
  d.result = std::move(f);
  d.premises_from = spec.premises_from;
  return d;
}

ControllerCapabilities CapabilitiesOf(const ControllerDesign& /*d*/, const FuzzyDesignOn& r) {
  ControllerCapabilities c;
  c.status = r.fuzzy.status;
  c.message = &r.fuzzy.message;
  c.type = "ts-pdc";
  c.law = PdcLaw{&r};
  c.operating_point = model::Vector4d::Zero();  // the TS model is of the arm about upright
  c.validity_box = r.ts_model->box();
  return c;
}

ObserverCapabilities CapabilitiesOf(const ObserverDesign& /*d*/, const FuzzyDesignOn& r) {
  return {r.fuzzy.status, &r.fuzzy.message, "ts", TsObserverLaw{&r}};
}

}  // namespace kinds
}  // namespace armctl::study
