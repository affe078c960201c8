#pragma once

// What the studies send between ranks (cluster/archive.hpp): the designs, the certificates and
// each job's result, every field named once for both directions. A field added to one of these
// structs must be added here, or the ranks' copies lose it: tests/cluster/cluster_test.cpp
// compares every design of the project's scenarios, as the CLI prints them, across ranks.

#include <memory>

#include "armctl/cluster/archive.hpp"
#include "armctl/control/lqr.hpp"
#include "armctl/control/mpc_terminal_set.hpp"
#include "armctl/control/observer_design.hpp"
#include "armctl/control/pd_gravity.hpp"
#include "armctl/control/pole_placement.hpp"
#include "armctl/fuzzy/pdc_design.hpp"
#include "armctl/fuzzy/ts_model.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/model/arm_parameters.hpp"
#include "armctl/roa/certified_region.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/roa.hpp"
#include "armctl/study/robustness.hpp"
#include "armctl/study/sweep.hpp"

namespace armctl::model {
template <class A>
void Fields(A& a, ArmParameters& p) {
  for (const ParameterField& field : ArmParameterFields()) a(p.*field.member);
}
}  // namespace armctl::model

namespace armctl::linear {
template <class A>
void Fields(A& a, StateSpace& s) {
  a(s.A, s.B, s.C, s.D);
}
template <class A>
void Fields(A& a, ArmLinearization& l) {
  a(l.sys, l.x0, l.u0, l.residual);
}
}  // namespace armctl::linear

namespace armctl::control {
template <class A>
void Fields(A& a, MpcTerminalSet& t) {
  a(t.level, t.limited_by, t.stage_bound, t.certified_cost);
}
template <class A>
void Fields(A& a, LqrResult& r) {
  a(r.status, r.message, r.K, r.P, r.closed_loop_poles, r.relative_residual);
}
template <class A>
void Fields(A& a, MpcResult& r) {
  a(r.status, r.message, r.horizon, r.A, r.B, r.Q, r.R, r.P, r.riccati_residual, r.x0, r.u0, r.H,
    r.F, r.lo, r.hi, r.G, r.h0, r.S, r.w, r.max_iterations, r.tolerance, r.torque_limit,
    r.state_box, r.K, r.closed_loop_poles);
}
template <class A>
void Fields(A& a, NmpcResult& r) {
  a(r.status, r.message, r.arm, r.sample_time, r.horizon, r.substeps, r.x_target, r.u_target, r.Q,
    r.R, r.P, r.riccati_residual, r.torque_limit, r.state_box, r.w, r.max_iterations, r.tolerance,
    r.linearisation, r.K, r.closed_loop_poles);
}
template <class A>
void Fields(A& a, PlacementResult& r) {
  a(r.status, r.message, r.K, r.requested, r.achieved, r.max_relative_error, r.check_floor,
    r.eigenvector_condition, r.iterations, r.warnings);
}
template <class A>
void Fields(A& a, PdGains& g) {
  a(g.kp, g.kd);
}
template <class A>
void Fields(A& a, PdGravityResult& r) {
  a(r.status, r.message, r.gains, r.target, r.K, r.linearised_K, r.closed_loop_poles);
}
template <class A>
void Fields(A& a, ComputedTorqueGains& g) {
  a(g.Kp, g.Kd, g.Ki);
}
template <class A>
void Fields(A& a, SlidingModeGains& g) {
  a(g.lambda, g.eta, g.boundary_layer);
}
template <class A>
void Fields(A& a, SwitchingGainDesign& d) {
  a(d.status, d.eta, d.bound, d.inertia_error, d.arms, d.states, d.message);
}
template <class A>
void Fields(A& a, PassivityGains& g) {
  a(g.lambda, g.Kd);
}
template <class A>
void Fields(A& a, ChainPdGains& g) {
  a(g.kp, g.kd);
}
template <class A>
void Fields(A& a, AdaptiveGains& g) {
  a(g.lambda, g.Kd, g.gamma, g.theta0);
}
template <class A>
void Fields(A& a, ObserverDesign& o) {
  a(o.status, o.message, o.L, o.poles, o.P, o.relative_residual, o.eigenvector_condition,
    o.warnings);
}
}  // namespace armctl::control

namespace armctl::model {
template <class A>
void Fields(A& a, LinkInertia& l) {
  a(l.mass, l.com, l.inertia);
}
template <class A>
void Fields(A& a, JointLimits& l) {
  a(l.effort, l.velocity, l.lower, l.upper);
}
template <class A>
void Fields(A& a, ChainJoint& j) {
  a(j.name, j.link, j.type, j.rotation, j.origin, j.axis, j.damping, j.friction, j.limits,
    j.inertia);
}
template <class A>
void Fields(A& a, SerialChain& c) {
  a(c.name, c.joints, c.gravity, c.tip);
}
}  // namespace armctl::model

namespace armctl::ident {
template <class A>
void Fields(A& a, ChainBaseParameters& b) {
  a(b.rank, b.independent, b.dependent, b.beta, b.names);
}
}  // namespace armctl::ident

namespace armctl::fuzzy {
template <class A>
void Fields(A& a, FuzzyDesign& d) {
  a(d.status, d.message, d.F, d.K, d.P, d.decay, d.sample_time, d.lmi_max_eigenvalue,
    d.max_gain_norm, d.cond_X, d.solver, d.solve_time_s, d.solves, d.gain_bound, d.robust_vertices);
}
}  // namespace armctl::fuzzy

namespace armctl::roa {
template <class A>
void Fields(A& a, Ellipsoid& e) {
  a(e.P, e.level, e.volume);
}
template <class A>
void Fields(A& a, EnergyFunction& v) {
  a(v.arm, v.kp, v.target);
}
template <class A>
void Fields(A& a, EnergyRegion& r) {
  a(r.V, r.level, r.box, r.whole_box, r.volume);
}
template <class A>
void Fields(A& a, Certificate& c) {
  a(c.status, c.message, c.region, c.energy, c.min_eigenvalue, c.method, c.solves);
}
}  // namespace armctl::roa

namespace armctl::study {

// A TS model travels as what builds it (arm, kind, box): rebuilt on the receiving rank by the
// same code from the same numbers, it is the same model.
template <class A>
void Fields(A& a, FuzzyDesignOn& d) {
  model::ArmParameters arm;
  fuzzy::TsModelKind kind = fuzzy::TsModelKind::kExact;
  model::Vector4d box = model::Vector4d::Ones();
  if constexpr (!A::kReading) {
    arm = d.ts_model->parameters();
    kind = d.ts_model->kind();
    box = d.ts_model->box();
  }
  a(arm, kind, box, d.fuzzy);
  if constexpr (A::kReading) d.ts_model = std::make_shared<const fuzzy::TsModel>(arm, kind, box);
}
template <class A>
void Fields(A& a, PdGravityDesignOn& d) {
  a(d.arm, d.pd);
}
template <class A>
void Fields(A& a, TrackingDesignOn& d) {
  a(d.arm, d.status, d.message, d.target, d.linearised_K, d.closed_loop_poles, d.law_states);
}
template <class A>
void Fields(A& a, ComputedTorqueDesignOn& d) {
  a(d.gains, d.on);
}
template <class A>
void Fields(A& a, SlidingModeDesignOn& d) {
  a(d.gains, d.derived, d.on);
}
template <class A>
void Fields(A& a, AdaptiveDesignOn& d) {
  a(d.gains, d.base, d.on);
}
template <class A>
void Fields(A& a, PassivityDesignOn& d) {
  a(d.gains, d.on);
}
template <class A>
void Fields(A& a, ChainPdGravityDesignOn& d) {
  a(d.gains, d.on);
}
template <class A>
void Fields(A& a, ControllerDesign& d) {
  a(d.name, d.linearization, d.chain, d.result, d.sample_time, d.stable, d.warnings, d.seconds);
}
template <class A>
void Fields(A& a, ObserverDesign& d) {
  a(d.name, d.linearization, d.result, d.requested_poles, d.premises_from, d.sample_time, d.form,
    d.stable, d.warnings, d.seconds);
}
template <class A>
void Fields(A& a, DesignSet& d) {
  a(d.controllers, d.observers);
}
template <class A>
void Fields(A& a, RobustnessSample& s) {
  a(s.index, s.status, s.success, s.settling_time, s.iae, s.peak_torque, s.final_error_norm,
    s.tracking_error, s.solves_not_optimal);
}
template <class A>
void Fields(A& a, WorstCase& w) {
  a(w.parameters, w.status, w.success, w.settling_time, w.final_error_norm, w.runs);
}
template <class A>
void Fields(A& a, RobustCertificate& c) {
  a(c.analysed, c.certified, c.reason, c.found, c.box, c.vertices, c.seconds);
}
// A region sample's outcome (its initial state is known to every rank).
template <class A>
void Fields(A& a, RoaSample& s) {
  a(s.outcome, s.time_to_converge, s.inside_certified, s.kept_certificate, s.model_certified);
}
template <class A>
void Fields(A& a, SweepRun& r) {
  a(r.status, r.settling_time, r.iae_norm, r.peak_torque);
}

/// Every rank gets every design of `designs` (controllers, then observers: job k of
/// controllers.size() + observers.size()), of which rank r made the jobs JobsOf(count, r,
/// size) and the others hold defaults. Collective.
void ShareDesigns(const cluster::Cluster& cluster, DesignSet* designs);

}  // namespace armctl::study
