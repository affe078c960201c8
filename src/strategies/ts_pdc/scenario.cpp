// The keys of the TS-fuzzy kinds: "ts-pdc" controllers and "ts" observers, both designed on a
// TS model over its box (model, box) with a decay rate.

#include "strategies/scenario.hpp"

#include "scenario/toml_text.hpp"

namespace armctl::scenario::kinds {

namespace {

// The keys both fuzzy kinds share: the TS model and its box.
TsModelSpec ReadTsModel(TableReader& reader) {
  TsModelSpec ts;
  ts.model = internal::ReadWord<fuzzy::TsModelKind>(reader, "model",
                                                    {{"thesis", fuzzy::TsModelKind::kThesis},
                                                     {"exact", fuzzy::TsModelKind::kExact},
                                                     {"naive", fuzzy::TsModelKind::kNaive}},
                                                    fuzzy::TsModelKind::kThesis);
  if (auto b = reader.NumberList("box", 4)) {
    for (int k = 0; k < 4; ++k) {
      if (!((*b)[static_cast<size_t>(k)] > 0.0)) reader.Fail("box", "every entry must be > 0");
    }
    if (!((*b)[1] < 1.5707963267948966)) reader.Fail("box", "the |q2| bound must be < pi/2");
    ts.box = Eigen::Map<const model::Vector4d>(b->data());
  }
  return ts;
}

// decay: a rate >= 0, or "max" where `max_allowed`.
std::optional<double> ReadDecay(TableReader& reader, bool max_allowed) {
  const toml::node* d = reader.Get("decay");
  if (d == nullptr) return 0.0;
  if (d->is_string()) {
    if (d->as_string()->get() != "max") reader.Fail("decay", "expected a number >= 0 or \"max\"");
    if (!max_allowed) {
      reader.Fail("decay", "\"max\" is for controllers: give an observer its decay rate");
    }
    return std::nullopt;
  }
  const auto v = reader.Number("decay");
  if (!(*v >= 0.0)) reader.Fail("decay", fmt::format("must be >= 0 (got {})", *v));
  return *v;
}

// gain_bound: a bound > 0, or "min" (the gain-norm objective, at a fixed decay rate).
void ReadGainBound(TableReader& reader, TsPdcSpec* spec) {
  const toml::node* g = reader.Get("gain_bound");
  if (g == nullptr) return;
  if (g->is_string()) {
    if (g->as_string()->get() != "min")
      reader.Fail("gain_bound", "expected a number > 0 or \"min\"");
    if (!spec->decay)
      reader.Fail("gain_bound", "\"min\" needs a fixed decay rate (decay is \"max\")");
    spec->minimize_gain = true;
    return;
  }
  const auto k = reader.Number("gain_bound");
  if (!(*k > 0.0)) reader.Fail("gain_bound", fmt::format("must be > 0 (got {})", *k));
  spec->gain_bound = *k;
}

std::string TsModelToToml(const TsModelSpec& ts) {
  return fmt::format("model = {}\nbox = {}\n", internal::TomlValue(fuzzy::ToString(ts.model)),
                     internal::VectorToToml(ts.box));
}

}  // namespace

KindRules Rules(Tag<TsPdcSpec>, Role /*role*/) {
  return {"ts-pdc",
          {"model", "box", "decay", "input_bound", "gain_bound", "x0", "conditions", "robust"}};
}

TsPdcSpec Read(TableReader& reader, Tag<TsPdcSpec>, const ReadContext& context) {
  TsPdcSpec spec;
  spec.ts = ReadTsModel(reader);
  spec.decay = ReadDecay(reader, true);
  if (auto mu = reader.Number("input_bound")) {
    if (!(*mu > 0.0)) reader.Fail("input_bound", fmt::format("must be > 0 (got {})", *mu));
    spec.input_bound = *mu;
  }
  ReadGainBound(reader, &spec);
  if (auto x0 = reader.NumberList("x0", 4)) spec.x0 = Eigen::Map<const model::Vector4d>(x0->data());
  spec.conditions = internal::ReadWord<fuzzy::PdcConditions>(
      reader, "conditions",
      {{"thesis", fuzzy::PdcConditions::kThesis}, {"tuan2001", fuzzy::PdcConditions::kTuan2001}},
      fuzzy::PdcConditions::kThesis);
  spec.robust = reader.Bool("robust").value_or(false);
  if (spec.robust && spec.ts.model != fuzzy::TsModelKind::kExact) {
    reader.Fail("robust", "needs model = \"exact\" (its rules share the arm's p and r premises)");
  }
  if (spec.robust && spec.conditions != fuzzy::PdcConditions::kThesis) {
    reader.Fail("robust", "uses the thesis's pair conditions: conditions = \"thesis\"");
  }
  if (context.discrete && spec.conditions != fuzzy::PdcConditions::kThesis) {
    reader.Fail("conditions",
                "a discrete design (sample_time) uses Tanaka & Wang's conditions: \"thesis\"");
  }
  if (context.discrete && spec.robust) {
    reader.Fail("robust", "a continuous design only (no sample_time)");
  }
  return spec;
}

std::string ToToml(const TsPdcSpec& spec) {
  using internal::TomlValue;
  std::string out = TsModelToToml(spec.ts) +
                    fmt::format("decay = {}\n", spec.decay ? TomlValue(*spec.decay) : "\"max\"");
  if (spec.input_bound) out += fmt::format("input_bound = {}\n", TomlValue(*spec.input_bound));
  if (spec.gain_bound) out += fmt::format("gain_bound = {}\n", TomlValue(*spec.gain_bound));
  if (spec.minimize_gain) out += "gain_bound = \"min\"\n";
  if (spec.x0) out += fmt::format("x0 = {}\n", internal::VectorToToml(*spec.x0));
  if (spec.robust) out += "robust = true\n";
  return out + fmt::format("conditions = {}\n", TomlValue(fuzzy::ToString(spec.conditions)));
}

KindRules Rules(Tag<TsObserverSpec>, Role /*role*/) {
  return {"ts", {"model", "box", "decay", "premises_from"}, true};
}

TsObserverSpec Read(TableReader& reader, Tag<TsObserverSpec>, const ReadContext& /*context*/) {
  TsObserverSpec spec;
  spec.ts = ReadTsModel(reader);
  spec.decay = *ReadDecay(reader, false);
  spec.premises_from = internal::ReadWord<fuzzy::PremiseSource>(
      reader, "premises_from",
      {{"estimate", fuzzy::PremiseSource::kEstimate}, {"plant", fuzzy::PremiseSource::kPlant}},
      fuzzy::PremiseSource::kEstimate);
  return spec;
}

std::string ToToml(const TsObserverSpec& spec) {
  using internal::TomlValue;
  return TsModelToToml(spec.ts) + fmt::format("decay = {}\npremises_from = {}\n",
                                              TomlValue(spec.decay),
                                              TomlValue(fuzzy::ToString(spec.premises_from)));
}

}  // namespace armctl::scenario::kinds
