// libFuzzer harness: scenario loading, then the linearisation and the linear designs of what
// loads, then the round trip of `armctl scenario`. A crash, a sanitizer report, a hang (timeout),
// an exception other than the documented ScenarioError, or a round trip that does not reproduce
// its TOML is a finding.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <variant>

#include "armctl/control/lqr.hpp"
#include "armctl/control/mpc.hpp"
#include "armctl/control/nmpc.hpp"
#include "armctl/control/observer_design.hpp"
#include "armctl/control/pd_gravity.hpp"
#include "armctl/control/pole_placement.hpp"
#include "armctl/linear/discretization.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/overloaded.hpp"
#include "armctl/scenario/scenario.hpp"

namespace {

void Abort(const char* what) {
  std::fprintf(stderr, "finding: %s\n", what);
  std::abort();
}

// The model a linear kind is designed on (ZOH-discretised for a discrete design), and its
// placement poles in that model's plane.
struct Model {
  Eigen::MatrixXd A, B, C;
};

Model DesignModel(const armctl::linear::ArmLinearization& lin, std::optional<double> T) {
  if (!T) return {lin.sys.A, lin.sys.B, lin.sys.C};
  const auto d = armctl::linear::ZeroOrderHold(lin.sys.A, lin.sys.B, *T);
  return {d.Ad, d.Bd, lin.sys.C};
}

Eigen::VectorXcd Poles(const armctl::scenario::PlaceSpec& k, std::optional<double> T) {
  if (!T || k.z_plane) return k.poles;
  return (k.poles * *T).array().exp().matrix();
}

// Every design but the LMI ones (slow: the fuzzer would test the SDP solver's time), by one
// visit over each spec's kind: a kind added to the scenario without a case here does not build.
void DesignLinear(const armctl::scenario::Scenario& s) {
  namespace sc = armctl::scenario;
  namespace ctl = armctl::control;
  using armctl::Overloaded;
  for (const sc::ControllerSpec& spec : s.controllers) {
    const auto lin = armctl::linear::LinearizeAtConfiguration(s.plant, spec.at);
    if (!lin.sys.A.allFinite() || !lin.sys.B.allFinite()) Abort("non-finite linearisation");
    const Model m = DesignModel(lin, spec.sample_time);
    std::visit(Overloaded{[&](const sc::LqrSpec& lqr) {
                            ctl::LqrOptions o;
                            o.N = lqr.N;
                            (void)(spec.sample_time ? ctl::DiscreteLqr(m.A, m.B, lqr.Q, lqr.R, o)
                                                    : ctl::Lqr(m.A, m.B, lqr.Q, lqr.R, o));
                          },
                          [&](const sc::PlaceSpec& place) {
                            (void)ctl::PlacePoles(m.A, m.B, Poles(place, spec.sample_time));
                          },
                          [&](const sc::PdGravitySpec& pd) {
                            const ctl::PdGains g =
                                pd.gains ? *pd.gains
                                         : ctl::PdGainsFromBandwidth(s.plant, spec.at, pd.bandwidth,
                                                                     pd.damping);
                            (void)ctl::DesignPdGravity(lin, g);
                          },
                          [](const sc::TsPdcSpec&) {},
                          // The tracking kinds are a [robot]'s; their gains checked by the reader.
                          [](const sc::ComputedTorqueSpec&) {}, [](const sc::SlidingModeSpec&) {},
                          [](const sc::AdaptiveSpec&) {}, [](const sc::PassivitySpec&) {},
                          // An MPC: its design, and one solve from a disturbed state.
                          [&](const sc::MpcSpec& mpc) {
                            ctl::MpcOptions o;
                            o.horizon = mpc.horizon;
                            o.torque_limit = mpc.torque_limit;
                            o.state_box = mpc.state_box;
                            o.soft_penalty = mpc.soft_penalty;
                            o.max_iterations = mpc.max_iterations;
                            const ctl::MpcResult d =
                                ctl::DesignMpc(m.A, m.B, mpc.Q, mpc.R, lin.x0, lin.u0, o);
                            if (!d.ok()) return;
                            ctl::MpcController c(d);
                            Eigen::VectorXd u(d.inputs());
                            c.Step(lin.x0 + Eigen::VectorXd::Constant(lin.x0.size(), 0.1), u);
                            if (!u.allFinite()) Abort("non-finite MPC torque");
                          },
                          // An NMPC: its design, and one real-time iteration.
                          [&](const sc::NmpcSpec& mpc) {
                            ctl::MpcOptions o;
                            o.horizon = std::min(mpc.horizon, 50);  // the fuzzer's time
                            o.torque_limit = mpc.torque_limit;
                            o.state_box = mpc.state_box;
                            o.soft_penalty = mpc.soft_penalty;
                            o.max_iterations = mpc.max_iterations;
                            const ctl::NmpcResult d =
                                ctl::DesignNmpc(s.plant, lin.x0, lin.u0, m.A, m.B,
                                                spec.sample_time.value_or(0.01), mpc.Q, mpc.R, o);
                            if (!d.ok()) return;
                            ctl::NmpcController c(d);
                            const Eigen::Vector2d u =
                                c.Step(lin.x0 + Eigen::Vector4d::Constant(0.1));
                            if (!u.allFinite()) Abort("non-finite NMPC torque");
                          }},
               spec.kind);
  }
  for (const sc::ObserverSpec& spec : s.observers) {
    const auto lin = armctl::linear::LinearizeAtConfiguration(s.plant, spec.at);
    const Model m = DesignModel(lin, spec.sample_time);
    std::visit(Overloaded{[&](const sc::LqrSpec& lqr) {
                            (void)(spec.sample_time
                                       ? ctl::DiscreteLqrObserver(m.A, m.C, lqr.Q, lqr.R, spec.form)
                                       : ctl::LqrObserver(m.A, m.C, lqr.Q, lqr.R));
                          },
                          [&](const sc::PlaceSpec& place) {
                            const Eigen::VectorXcd poles = Poles(place, spec.sample_time);
                            (void)(spec.sample_time
                                       ? ctl::DiscretePlaceObserver(m.A, m.C, poles, spec.form)
                                       : ctl::PlaceObserver(m.A, m.C, poles));
                          },
                          [](const sc::TsObserverSpec&) {}},
               spec.kind);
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
