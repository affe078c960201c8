// What the linear kinds (lqr.cpp, place.cpp) share: their design model and stability checks.

#include <fmt/format.h>

#include <complex>
#include <variant>

#include "armctl/linear/discretization.hpp"
#include "kinds.hpp"

namespace armctl::study::kinds {

namespace {

// A pole is stable: in the open left half plane, or inside the unit circle when discrete.
bool StablePole(std::complex<double> p, bool discrete) {
  return discrete ? std::abs(p) < 1.0 : p.real() < 0.0;
}

int UnstablePoles(const Eigen::VectorXcd& poles, bool discrete) {
  int unstable = 0;
  for (Eigen::Index i = 0; i < poles.size(); ++i) unstable += !StablePole(poles(i), discrete);
  return unstable;
}

}  // namespace

DesignModel ModelFor(const linear::StateSpace& sys, std::optional<double> sample_time) {
  if (!sample_time) return {sys.A, sys.B, sys.C, std::nullopt};
  linear::DiscreteModel d = linear::ZeroOrderHold(sys.A, sys.B, *sample_time);
  return {std::move(d.Ad), std::move(d.Bd), sys.C, sample_time};
}

bool Stable(const Eigen::VectorXcd& poles, bool discrete) {
  return poles.size() > 0 && UnstablePoles(poles, discrete) == 0;
}

void WarnUnstable(const Eigen::VectorXcd& poles, bool observer, bool discrete,
                  std::vector<std::string>* out) {
  if (const int unstable = UnstablePoles(poles, discrete); unstable > 0) {
    out->push_back(fmt::format("{} of the {} {} have {}: the {} is unstable", unstable,
                               poles.size(), observer ? "error poles" : "closed-loop poles",
                               discrete ? "|z| >= 1" : "Re >= 0",
                               observer ? "estimation error" : "closed loop"));
  }
}

ObserverCapabilities CapabilitiesOf(const ObserverDesign& /*d*/, const control::ObserverDesign& r) {
  // The dual design's status says which kind made it: Riccati (lqr) or placement (place).
  const bool placed = std::holds_alternative<control::PlacementStatus>(r.status);
  return {std::visit([](auto s) -> DesignStatus { return s; }, r.status), &r.message,
          placed ? "place" : "lqr", LuenbergerLaw{&r.L}};
}

}  // namespace armctl::study::kinds
