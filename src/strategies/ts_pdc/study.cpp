// The "ts-pdc" controller kind, a PDC by LMIs on a TS model of the arm (thesis sections
// 4.3-4.4), and the "ts" observer kind on the same kind of model (section 4.5).

#include "strategies/study.hpp"

#include <fmt/format.h>

#include <cmath>

#include "armctl/fuzzy/fuzzy_loop.hpp"

namespace armctl::study {

namespace {

// The bisection's upper end for decay = "max" (MaximizePdcDecay's default).
constexpr double kMaxDecaySearched = 5.0;

// What both fuzzy kinds report: the TS model (its premises, bounds and vertices), the gains
// (F_i of a PDC, K_i of an observer) and the LMI certificate.
BriefReport FuzzyBrief(const FuzzyDesignOn& r, bool controller) {
  const fuzzy::TsModel& m = *r.ts_model;
  const fuzzy::FuzzyDesign& f = r.fuzzy;
  BriefReport b;
  b.summary = fmt::format("{} model, {} rules", fuzzy::ToString(m.kind()), m.rules());
  std::vector<std::string> names;
  Eigen::MatrixXd bounds(static_cast<Eigen::Index>(m.premise_bounds().size()), 2);
  std::string bounds_text;
  for (size_t i = 0; i < m.premise_bounds().size(); ++i) {
    const auto& p = m.premise_bounds()[i];
    names.push_back(p.name);
    bounds.row(static_cast<Eigen::Index>(i)) << p.lo, p.hi;
    bounds_text += fmt::format("{}{} [{:.5g}, {:.5g}]", i ? " " : "", p.name, p.lo, p.hi);
  }
  std::vector<BriefRecord> vertices;
  for (const auto& v : m.vertices()) {
    vertices.push_back(
        {BriefFact("A", "", Eigen::MatrixXd(v.A)), BriefFact("B", "", Eigen::MatrixXd(v.B))});
  }
  std::vector<Eigen::MatrixXd> gains;
  if (controller) {
    for (const auto& F : f.F) gains.emplace_back(F);
  } else {
    for (const auto& K : f.K) gains.emplace_back(K);
  }
  b.Add("model", "", std::string(fuzzy::ToString(m.kind())));
  b.Add("rules", "", m.rules());
  b.Add("premises", "", names);
  b.Add("premise_bounds", "", bounds);
  b.Add("", "premise bounds over the box", bounds_text);
  b.Add("vertices", "", vertices);
  b.Add(controller ? "F" : "K", "", gains);
  b.Add("P", "", Eigen::MatrixXd(f.P));
  b.Add("decay", "decay rate", f.decay, 4);
  b.Add("certified", "certified", f.ok());
  b.Add("lmi_max_eigenvalue", "largest LMI eigenvalue", f.lmi_max_eigenvalue, 3);
  b.Add("max_gain_norm", "largest gain norm", f.max_gain_norm, 4);
  b.Add("cond_X", "cond(X)", f.cond_X, 4);
  b.Add("solver", "solver", f.solver);
  b.Add("solve_time_s", "solve time", f.solve_time_s, 3).unit = "s";
  b.Add("lmi_solves", "LMI solves", f.solves);
  b.Add("gain_bound", f.gain_bound ? "certified gain bound" : "",
        f.gain_bound ? BriefValue(*f.gain_bound) : BriefValue(), 4);
  b.Add("decay_radius", f.sample_time ? "decay radius on the ZOH vertices" : "",
        f.sample_time ? BriefValue(std::exp(-f.decay * *f.sample_time)) : BriefValue());
  return b;
}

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

BriefReport BriefOf(const ControllerDesign& /*d*/, const FuzzyDesignOn& r) {
  BriefReport b = FuzzyBrief(r, true);
  // 0: designed on the nominal arm.
  b.Add("robust_vertices",
        r.fuzzy.robust_vertices > 0
            ? "robust: certified on every arm of [uncertainty], plant vertices"
            : "",
        r.fuzzy.robust_vertices);
  return b;
}

BriefReport BriefOf(const ObserverDesign& /*d*/, const FuzzyDesignOn& r) {
  return FuzzyBrief(r, false);
}

ObserverCapabilities CapabilitiesOf(const ObserverDesign& /*d*/, const FuzzyDesignOn& r) {
  return {r.fuzzy.status, &r.fuzzy.message, "ts", TsObserverLaw{&r}};
}

std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& /*d*/,
                                                const FuzzyDesignOn& r) {
  return std::make_unique<fuzzy::PdcController>(r.ts_model, r.fuzzy.F);
}

std::unique_ptr<sim::Observer> MakeObserver(const ObserverDesign& d, const FuzzyDesignOn& r) {
  return std::make_unique<fuzzy::TsObserver>(r.ts_model, r.fuzzy.K, d.premises_from);
}

std::unique_ptr<sim::DiscreteObserver> MakeDigitalObserver(const ObserverDesign& d,
                                                           const FuzzyDesignOn& r,
                                                           double sample_time) {
  if (d.sample_time) {
    return std::make_unique<fuzzy::DiscreteTsObserver>(r.ts_model, *d.sample_time, r.fuzzy.K,
                                                       d.premises_from);
  }
  return std::make_unique<fuzzy::ZohTsObserver>(r.ts_model, r.fuzzy.K, d.premises_from,
                                                sample_time);
}

}  // namespace kinds
}  // namespace armctl::study
