// What the linear kinds (lqr.cpp, place.cpp) share: their design model and stability checks.

#include "strategies/study.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <complex>
#include <variant>

#include "armctl/demand.hpp"
#include "armctl/linear/discretization.hpp"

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

}  // namespace

DesignModel ModelFor(const linear::StateSpace& sys, std::optional<double> sample_time) {
  if (!sample_time) return {sys.A, sys.B, sys.C, std::nullopt};
  linear::DiscreteModel d = linear::ZeroOrderHold(sys.A, sys.B, *sample_time);
  return {std::move(d.Ad), std::move(d.Bd), sys.C, sample_time};
}

void JudgePoles(const Eigen::VectorXcd& poles, bool observer, bool discrete, bool* stable,
                std::vector<std::string>* warnings) {
  *stable = Stable(poles, discrete);
  WarnUnstable(poles, observer, discrete, warnings);
}

ObserverDesign WithLuenberger(ObserverDesign d, control::ObserverDesign r) {
  d.warnings = r.warnings;
  if (r.ok()) JudgePoles(r.poles, true, d.sample_time.has_value(), &d.stable, &d.warnings);
  d.result = std::move(r);
  return d;
}

ControllerCapabilities AffineCapabilities(const ControllerDesign& d, DesignStatus status,
                                          const std::string& message, const char* type,
                                          const Eigen::MatrixXd& K, const Eigen::VectorXcd& poles) {
  ControllerCapabilities c;
  c.status = status;
  c.message = &message;
  c.type = type;
  c.law = AffineLaw{&K, d.linearization.x0, d.linearization.u0};
  c.K = &K;
  c.poles = &poles;
  c.operating_point = d.linearization.x0;
  return c;
}

ObserverCapabilities CapabilitiesOf(const ObserverDesign& /*d*/, const control::ObserverDesign& r) {
  // The dual design's status says which kind made it: Riccati (lqr) or placement (place).
  const bool placed = std::holds_alternative<control::PlacementStatus>(r.status);
  return {std::visit([](auto s) -> DesignStatus { return s; }, r.status), &r.message,
          placed ? "place" : "lqr", LuenbergerLaw{&r.L}};
}

// The 2-link simulator's blocks are of fixed sizes: a design of another arm is a caller's bug
// (its runs are study/robot_runs.cpp's).
void RequireTwoLinkDesign(const linear::ArmLinearization& lin, const std::string& name) {
  ARMCTL_DEMAND(
      lin.x0.size() == 4 && lin.u0.size() == 2,
      fmt::format("'{}': a design of {} joints in the 2-link simulator", name, lin.u0.size()));
}

std::unique_ptr<sim::Controller> AffineController(const ControllerDesign& d,
                                                  const Eigen::MatrixXd& K) {
  RequireTwoLinkDesign(d.linearization, d.name);
  return std::make_unique<sim::StateFeedbackController>(K, d.linearization.x0, d.linearization.u0);
}

std::unique_ptr<sim::Observer> MakeObserver(const ObserverDesign& d,
                                            const control::ObserverDesign& r) {
  RequireTwoLinkDesign(d.linearization, d.name);
  return std::make_unique<sim::LuenbergerObserver>(d.linearization, r.L);
}

std::unique_ptr<sim::DiscreteObserver> MakeDigitalObserver(const ObserverDesign& d,
                                                           const control::ObserverDesign& r,
                                                           double sample_time) {
  RequireTwoLinkDesign(d.linearization, d.name);
  if (d.sample_time) {
    return std::make_unique<sim::DiscreteLuenbergerObserver>(d.linearization, *d.sample_time, r.L,
                                                             d.form);
  }
  return std::make_unique<sim::ZohLuenbergerObserver>(d.linearization, r.L, sample_time);
}

namespace {

// The configuration q0 of a linearisation (x0 = [q0; 0]).
Eigen::VectorXd Configuration(const linear::ArmLinearization& lin) {
  return lin.x0.head(lin.u0.size());
}

// "[0, 0]": a configuration as the brief reports print it.
std::string ConfigurationText(const linear::ArmLinearization& lin) {
  const Eigen::VectorXd q = Configuration(lin);
  return fmt::format("[{}]", fmt::join(q.data(), q.data() + q.size(), ", "));
}

}  // namespace

BriefReport LinearBrief(const ControllerDesign& d, const Eigen::MatrixXd& K,
                        const Eigen::VectorXcd& poles) {
  BriefReport b;
  b.summary = "linearised at q = " + ConfigurationText(d.linearization);
  b.Add("K", "K", K, 4);
  b.Add("closed_loop_poles", d.sample_time ? "closed-loop poles (z-plane)" : "closed-loop poles",
        poles)
      .note = d.stable ? "stable" : "UNSTABLE";
  b.Add("at", "", Configuration(d.linearization));
  return b;
}

BriefReport BriefOf(const ObserverDesign& d, const control::ObserverDesign& r) {
  BriefReport b;
  b.summary = "linearised at q = " + ConfigurationText(d.linearization);
  b.Add("L", "L", r.L, 4);
  b.Add("poles", d.sample_time ? "error poles (z-plane)" : "error poles eig(A - LC)", r.poles)
      .note = d.stable ? "stable" : "UNSTABLE";
  b.Add("at", "", Configuration(d.linearization));
  // Riccati (lqr) or placement (place), as the dual design's status says.
  if (std::holds_alternative<control::LqrStatus>(r.status)) {
    b.Add("P", "", r.P);
    b.Add("riccati_residual", "relative Riccati residual (dual)", r.relative_residual, 3);
  } else {
    b.Add("requested_poles", "", d.requested_poles);
    b.Add("eigenvector_condition", "eigenvector condition number", r.eigenvector_condition, 4);
  }
  return b;
}

}  // namespace armctl::study::kinds
