// The "place" kind's keys: poles (s-plane), or poles_z (z-plane) for a direct discrete design.

#include "strategies/scenario.hpp"

#include <complex>

#include "scenario/toml_text.hpp"

namespace armctl::scenario::kinds {

namespace {

// Poles for placement: conjugate pairs, each at most `max_multiplicity` times (the number of
// inputs, or of outputs for an observer).
void RequireAdmissiblePoles(TableReader& reader, std::string_view key,
                            const Eigen::VectorXcd& poles, int max_multiplicity, const char* what) {
  const auto same = [](std::complex<double> a, std::complex<double> b) {
    return std::abs(a - b) <= 1e-10 * std::max(1.0, std::abs(a));
  };
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    int copies = 0, conjugates = 0;
    for (Eigen::Index j = 0; j < poles.size(); ++j) {
      copies += same(poles(i), poles(j));
      conjugates += same(std::conj(poles(i)), poles(j));
    }
    const std::string pole = poles(i).imag() == 0.0
                                 ? fmt::format("{}", poles(i).real())
                                 : fmt::format("{}{:+}j", poles(i).real(), poles(i).imag());
    if (poles(i).imag() != 0.0 && copies != conjugates) {
      reader.Fail(key, fmt::format("complex pole {} has no conjugate partner", pole));
    }
    if (copies > max_multiplicity) {
      reader.Fail(key, fmt::format("pole {} is repeated {} times; at most {} (the number of "
                                   "{}) is possible",
                                   pole, copies, max_multiplicity, what));
    }
  }
}

}  // namespace

KindRules Rules(Tag<PlaceSpec>, Role /*role*/) {
  return {"place", {"at", "poles", "poles_z"}, false, true};
}

PlaceSpec Read(TableReader& reader, Tag<PlaceSpec>, const ReadContext& context) {
  const bool z_plane = reader.Get("poles_z") != nullptr;
  if (z_plane && !context.discrete) {
    reader.Fail("poles_z", "only for a discrete design (sample_time)");
  }
  if (z_plane && reader.Get("poles") != nullptr) {
    reader.Fail("poles_z", "give poles (s-plane) or poles_z (z-plane), not both");
  }
  const char* key = z_plane ? "poles_z" : "poles";
  auto poles = reader.ComplexList(key, static_cast<size_t>(context.states()));
  if (!poles) reader.Fail("poles", "required for type \"place\" (or poles_z)");
  RequireAdmissiblePoles(reader, key, *poles,
                         context.role == Role::kController ? context.inputs() : context.outputs(),
                         context.role == Role::kController ? "inputs" : "outputs");
  return {*poles, z_plane};
}

std::string ToToml(const PlaceSpec& spec) {
  return fmt::format("{} = {}\n", spec.z_plane ? "poles_z" : "poles",
                     internal::PolesToToml(spec.poles));
}

}  // namespace armctl::scenario::kinds
