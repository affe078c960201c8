// The model-based tracking kinds in an exported unit: the arm's dynamics generated into it (the
// tables of model::ChainDynamics' compiled chain and the Newton-Euler passes of tracking/chain.c,
// so that the board needs no library), the target the unit holds without a desired motion, the
// law's own state, and the law's C (each kind's law.c).

#include "strategies/codegen.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <vector>

#include "armctl/control/tracking_law.hpp"
#include "armctl/model/chain_dynamics.hpp"

namespace armctl::codegen::kinds {

namespace {

// A table of ints: "static const int NAME_table[n] = {a, b};".
std::string IntTable(const UnitText& unit, const std::string& table, const std::vector<int>& v) {
  return fmt::format("static const int {}_{}[{}] = {{{}}};\n", unit.name(), table, v.size(),
                     fmt::join(v, ", "));
}

// The compiled chain's tables the generated dynamics read (only those it reads: a C compiler
// warns of an unused static table).
std::string ChainTables(const UnitText& unit, const model::SerialChain& arm,
                        const TrackingLawC& law) {
  const std::vector<model::CompiledJoint> joints = model::CompileChain(arm);
  const Eigen::Index n = static_cast<Eigen::Index>(joints.size());
  std::vector<Eigen::MatrixXd> E, to_chain, inertia;
  Eigen::MatrixXd origin(n, 3), moment(n, 3);
  Eigen::VectorXd mass(n), damping(n);
  std::vector<int> axis;
  for (Eigen::Index i = 0; i < n; ++i) {
    const model::CompiledJoint& j = joints[static_cast<size_t>(i)];
    E.push_back(j.placement_E);
    to_chain.push_back(j.to_chain);
    inertia.push_back(j.origin_inertia);
    origin.row(i) = j.origin.transpose();
    moment.row(i) = j.first_moment.transpose();
    mass(i) = j.mass;
    damping(i) = j.damping;
    axis.push_back(j.axis_index());
  }
  const std::string joints_dim = fmt::format("[{}]", n);
  std::string t = IntTable(unit, "chain_axis", axis) + unit.RuleTable("chain_E", E) +
                  unit.Table("chain_r", joints_dim + "[3]", origin) +
                  unit.Table("chain_gravity", "[3]", arm.gravity);
  if (law.rnea) {
    t += unit.Table("chain_m", joints_dim, mass) +
         unit.Table("chain_h", joints_dim + "[3]", moment) + unit.RuleTable("chain_I", inertia) +
         unit.Table("chain_damping", joints_dim, damping);
  }
  if (law.regressor) t += unit.RuleTable("chain_to_chain", to_chain);
  return t;
}

// The plant's Coulomb friction F tanh(qd / v) as the law's model has it (ModelTorques).
bool HasCoulomb(const model::SerialChain& arm) {
  for (const model::ChainJoint& j : arm.joints) {
    if (j.friction > 0.0) return true;
  }
  return false;
}

std::string CoulombTables(const UnitText& unit, const model::SerialChain& arm) {
  model::ChainDynamics dynamics(arm);
  const Eigen::Index n = dynamics.dof();
  Eigen::VectorXd force(n);
  for (Eigen::Index i = 0; i < n; ++i) force(i) = arm.joints[static_cast<size_t>(i)].friction;
  const std::string dim = fmt::format("[{}]", n);
  return unit.Table("coulomb_force", dim, force) +
         unit.Table("coulomb_scale", dim, model::CoulombVelocityScales(dynamics));
}

}  // namespace

FeedbackC TrackingFeedback(const UnitText& unit, const study::ControllerDesign& d,
                           const study::TrackingDesignOn& on, const TrackingLawC& law) {
  // The model's friction where the law compensates it (not pd-gravity's G(q)).
  const bool coulomb = HasCoulomb(on.arm) && (law.inverse_dynamics || law.slotine_li);
  FeedbackC c;
  c.tracking = true;
  c.tables = ChainTables(unit, on.arm, law) + (coulomb ? CoulombTables(unit, on.arm) : "") +
             unit.Table("target", fmt::format("[{}]", on.target.size()), on.target) + law.tables;
  const std::unique_ptr<control::TrackingLaw> made = std::get<study::TrackingLawOf>(d.law()).make();
  c.initial_law_state = made->InitialState();
  c.law_state_doc = law.state_doc;
  if (c.initial_law_state.size() > 0) {
    c.tables +=
        unit.Table("w0", fmt::format("[{}]", c.initial_law_state.size()), c.initial_law_state);
  }
  TemplateData chain;
  chain.set("rnea", law.rnea);
  chain.set("inverse_dynamics", law.inverse_dynamics);
  chain.set("coulomb", coulomb);
  chain.set("coulomb_function", law.slotine_li || coulomb);
  chain.set("slotine_li", law.slotine_li);
  c.functions = unit.Render("tracking/chain.c", chain) + unit.Render(law.law_template, law.data);
  // The torque that holds the target: the model's gravity there.
  control::ModelTorques model(on.arm);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(on.target.size());
  model.InverseDynamics(on.target, zero, zero, c.operating_torque);
  c.provenance = law.provenance;
  c.provenance += fmt::format(
      "The arm's dynamics are generated into the unit (Newton-Euler on its {} joints{}), and\n"
      "the law follows the desired motion {}_set_desired gives (the target q* = [{}] at rest\n"
      "until then).\n",
      on.target.size(), coulomb ? ", with the model's Coulomb friction F tanh(qd / v)" : "",
      unit.name(), fmt::join(on.target, ", "));
  if (c.initial_law_state.size() > 0) {
    c.provenance += fmt::format(
        "Its own state w ({} entries: {})\nis integrated by forward Euler at the "
        "sample time, w_k = w_(k-1) + T w'(t_(k-1)), from w0 = [{}].\n",
        c.initial_law_state.size(), c.law_state_doc, fmt::join(c.initial_law_state, ", "));
  }
  c.provenance += PolesText(d, "of its linearisation at q*, its own state included");
  return c;
}

}  // namespace armctl::codegen::kinds
