// libFuzzer harness: scenario loading, then the linearisation and the linear designs of what
// loads, then the round trip of `armctl scenario`. A crash, a sanitizer report, a hang (timeout),
// an exception other than the documented ScenarioError, or a round trip that does not reproduce
// its TOML is a finding.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string_view>
#include <variant>

#include "armctl/control/lqr.hpp"
#include "armctl/control/observer_design.hpp"
#include "armctl/control/pole_placement.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/scenario/scenario.hpp"

namespace {

void Abort(const char* what) {
  std::fprintf(stderr, "finding: %s\n", what);
  std::abort();
}

void DesignLinear(const armctl::scenario::Scenario& s) {
  namespace sc = armctl::scenario;
  for (const sc::ControllerSpec& spec : s.controllers) {
    if (spec.kind.index() == 2) continue;  // the fuzzy kind: not linear
    const auto lin = armctl::linear::LinearizeAtConfiguration(s.plant, spec.at);
    if (!lin.sys.A.allFinite() || !lin.sys.B.allFinite()) Abort("non-finite linearisation");
    if (const auto* lqr = std::get_if<sc::LqrSpec>(&spec.kind)) {
      armctl::control::LqrOptions o;
      o.N = lqr->N;
      (void)armctl::control::Lqr(lin.sys.A, lin.sys.B, lqr->Q, lqr->R, o);
    } else {
      (void)armctl::control::PlacePoles(lin.sys.A, lin.sys.B,
                                        std::get<sc::PlaceSpec>(spec.kind).poles);
    }
  }
  for (const sc::ObserverSpec& spec : s.observers) {
    if (spec.kind.index() == 2) continue;
    const auto lin = armctl::linear::LinearizeAtConfiguration(s.plant, spec.at);
    if (const auto* lqr = std::get_if<sc::LqrSpec>(&spec.kind)) {
      (void)armctl::control::LqrObserver(lin.sys.A, lin.sys.C, lqr->Q, lqr->R);
    } else {
      (void)armctl::control::PlaceObserver(lin.sys.A, lin.sys.C,
                                           std::get<sc::PlaceSpec>(spec.kind).poles);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  armctl::scenario::Scenario s;
  try {
    s = armctl::scenario::ParseScenario(text, "fuzz.toml");
  } catch (const armctl::scenario::ScenarioError&) {
    return 0;  // refused cleanly: the documented outcome for bad input
  }
  DesignLinear(s);  // the algorithms throw only on shapes, which loading has checked
  const std::string once = armctl::scenario::ToToml(s);
  armctl::scenario::Scenario back;
  try {
    back = armctl::scenario::ParseScenario(once, "round-trip.toml");
  } catch (const armctl::scenario::ScenarioError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    Abort("armctl scenario printed TOML that does not load");
  }
  if (armctl::scenario::ToToml(back) != once) Abort("the round trip changed the scenario");
  return 0;
}
