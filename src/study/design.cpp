#include "armctl/study/design.hpp"

#include <fmt/format.h>

#include <chrono>
#include <complex>
#include <type_traits>

#include "armctl/cluster/cluster.hpp"
#include "armctl/linear/discretization.hpp"
#include "messages.hpp"

namespace armctl::study {

namespace {

// The bisection's upper end for decay = "max" (MaximizePdcDecay's default).
constexpr double kMaxDecaySearched = 5.0;

// A pole is stable: in the open left half plane, or inside the unit circle when discrete.
bool StablePole(std::complex<double> p, bool discrete) {
  return discrete ? std::abs(p) < 1.0 : p.real() < 0.0;
}

int UnstablePoles(const Eigen::VectorXcd& poles, bool discrete) {
  int unstable = 0;
  for (Eigen::Index i = 0; i < poles.size(); ++i) unstable += !StablePole(poles(i), discrete);
  return unstable;
}

bool Stable(const Eigen::VectorXcd& poles, bool discrete) {
  return poles.size() > 0 && UnstablePoles(poles, discrete) == 0;
}

// A warning for poles that leave the loop unstable (a placement does what it is asked).
void WarnUnstable(const Eigen::VectorXcd& poles, bool observer, bool discrete,
                  std::vector<std::string>* out) {
  if (const int unstable = UnstablePoles(poles, discrete); unstable > 0) {
    out->push_back(fmt::format("{} of the {} {} have {}: the {} is unstable", unstable,
                               poles.size(), observer ? "error poles" : "closed-loop poles",
                               discrete ? "|z| >= 1" : "Re >= 0",
                               observer ? "estimation error" : "closed loop"));
  }
}

// The model a linear kind is designed on: the linearisation, or its ZOH discretisation.
struct DesignModel {
  Eigen::MatrixXd A, B, C;
  std::optional<double> sample_time;
};

DesignModel ModelFor(const linear::StateSpace& sys, std::optional<double> sample_time) {
  if (!sample_time) return {sys.A, sys.B, sys.C, std::nullopt};
  linear::DiscreteModel d = linear::ZeroOrderHold(sys.A, sys.B, *sample_time);
  return {std::move(d.Ad), std::move(d.Bd), sys.C, sample_time};
}

// The poles a placement asks for in the design model's plane: s-plane poles of a discrete
// design map to z = exp(s T).
Eigen::VectorXcd PolesFor(const DesignModel& m, const scenario::PlaceSpec& k) {
  if (!m.sample_time || k.z_plane) return k.poles;
  return (k.poles * *m.sample_time).array().exp().matrix();
}

// The design of each controller kind: dlqr (DARE) and z-plane placement when discrete.
ControllerDesign::Result Design(const DesignModel& m, const scenario::LqrSpec& k) {
  control::LqrOptions options;
  options.N = k.N;
  return m.sample_time ? control::DiscreteLqr(m.A, m.B, k.Q, k.R, options)
                       : control::Lqr(m.A, m.B, k.Q, k.R, options);
}

ControllerDesign::Result Design(const DesignModel& m, const scenario::PlaceSpec& k) {
  return control::PlacePoles(m.A, m.B, PolesFor(m, k));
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

ControllerDesign DesignController(const model::ArmParameters& plant,
                                  const scenario::ControllerSpec& spec,
                                  const scenario::UncertaintySpec* uncertainty) {
  ControllerDesign d;
  d.name = spec.name;
  d.linearization = linear::LinearizeAtConfiguration(plant, spec.at);
  d.sample_time = spec.sample_time;
  if (const auto* ts = std::get_if<scenario::TsPdcSpec>(&spec.kind)) {
    FuzzyDesignOn f{MakeTsModel(plant, ts->ts), {}};
    std::shared_ptr<const fuzzy::UncertainArmModel> robust;
    if (ts->robust) {
      if (uncertainty == nullptr) {
        throw std::invalid_argument(
            fmt::format("controller '{}': robust needs an [uncertainty] table", spec.name));
      }
      robust = std::make_shared<const fuzzy::UncertainArmModel>(
          scenario::RangesOf(plant, *uncertainty), ts->ts.box,
          fuzzy::GravityCompensation::kNominal);
    }
    f.fuzzy = DesignPdcFor(*f.ts_model, *ts, std::nullopt, spec.sample_time, std::move(robust));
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
  const DesignModel m = ModelFor(d.linearization.sys, spec.sample_time);
  if (const auto* lqr = std::get_if<scenario::LqrSpec>(&spec.kind)) {
    d.result = Design(m, *lqr);
  } else {
    d.result = Design(m, std::get<scenario::PlaceSpec>(spec.kind));
  }
  if (const auto* r = std::get_if<control::PlacementResult>(&d.result)) d.warnings = r->warnings;
  if (d.ok()) {
    const bool discrete = spec.sample_time.has_value();
    d.stable = Stable(*d.closed_loop_poles(), discrete);
    WarnUnstable(*d.closed_loop_poles(), false, discrete, &d.warnings);
  }
  return d;
}

ObserverDesign DesignObserver(const model::ArmParameters& plant,
                              const scenario::ObserverSpec& spec) {
  ObserverDesign d;
  d.name = spec.name;
  d.linearization = linear::LinearizeAtConfiguration(plant, spec.at);
  d.sample_time = spec.sample_time;
  d.form = spec.form;
  const DesignModel m = ModelFor(d.linearization.sys, spec.sample_time);
  if (const auto* ts = std::get_if<scenario::TsObserverSpec>(&spec.kind)) {
    FuzzyDesignOn f{MakeTsModel(plant, ts->ts), {}};
    f.fuzzy = DesignFuzzyObserverFor(*f.ts_model, *ts, std::nullopt, spec.sample_time);
    d.result = std::move(f);
    d.premises_from = ts->premises_from;
    d.stable = d.ok();
    return d;
  }
  const bool discrete = spec.sample_time.has_value();
  control::ObserverDesign r;
  if (const auto* lqr = std::get_if<scenario::LqrSpec>(&spec.kind)) {
    r = discrete ? control::DiscreteLqrObserver(m.A, m.C, lqr->Q, lqr->R, spec.form)
                 : control::LqrObserver(m.A, m.C, lqr->Q, lqr->R);
  } else {
    d.requested_poles = PolesFor(m, std::get<scenario::PlaceSpec>(spec.kind));
    r = discrete ? control::DiscretePlaceObserver(m.A, m.C, d.requested_poles, spec.form)
                 : control::PlaceObserver(m.A, m.C, d.requested_poles);
  }
  d.warnings = r.warnings;
  d.result = std::move(r);
  if (d.ok()) {
    d.stable = Stable(d.luenberger()->poles, discrete);
    WarnUnstable(d.luenberger()->poles, true, discrete, &d.warnings);
  }
  return d;
}

std::optional<double> DesignPeriod(const ControllerDesign& controller,
                                   const ObserverDesign* observer) {
  if (controller.sample_time) return controller.sample_time;
  return observer != nullptr ? observer->sample_time : std::nullopt;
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

void ShareDesigns(const cluster::Cluster& cluster, DesignSet* designs) {
  const size_t nc = designs->controllers.size();
  const size_t count = nc + designs->observers.size();
  // Each design travels in the same order both ways: controllers, then observers.
  const auto each = [&](int rank, auto&& archive) {
    for (const size_t job : cluster::JobsOf(count, rank, cluster.size())) {
      if (job < nc) {
        archive(designs->controllers[job]);
      } else {
        archive(designs->observers[job - nc]);
      }
    }
  };
  cluster::AllGatherShares(cluster, each);
}

DesignSet DesignAll(const scenario::Scenario& scenario, const cluster::Cluster& cluster) {
  const auto timed = [](auto&& design) {
    const auto t0 = std::chrono::steady_clock::now();
    auto d = design();
    d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return d;
  };
  // Each rank designs its share (controllers, then observers, as one list of jobs); every rank
  // then has every design, each made once.
  DesignSet set;
  set.controllers.resize(scenario.controllers.size());
  set.observers.resize(scenario.observers.size());
  const size_t nc = set.controllers.size();
  cluster::Phase(cluster, [&] {
    for (const size_t job : cluster::JobsOf(nc + set.observers.size(), cluster)) {
      if (job < nc) {
        set.controllers[job] = timed([&] {
          return DesignController(scenario.plant, scenario.controllers[job],
                                  scenario.uncertainty ? &*scenario.uncertainty : nullptr);
        });
      } else {
        set.observers[job - nc] =
            timed([&] { return DesignObserver(scenario.plant, scenario.observers[job - nc]); });
      }
    }
  });
  ShareDesigns(cluster, &set);
  return set;
}

}  // namespace armctl::study
