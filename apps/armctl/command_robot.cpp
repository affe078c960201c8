// armctl robot FILE: a serial arm read from its URDF or MJCF (issue 37), described, and
// linearised about a configuration held at rest: what a scenario's [robot] table will load.

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "armctl/ident/chain_base_parameters.hpp"
#include "armctl/io/json.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/analysis.hpp"
#include "armctl/linear/chain_linearization.hpp"
#include "armctl/model/chain_dynamics.hpp"
#include "armctl/mujoco/mujoco_chain.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

namespace {

struct RobotArgs {
  std::string file;
  std::vector<double> at;  // empty: q = 0
  bool json = false;
  std::optional<double> mjcf;  // print the arm as MJCF at this physics step instead
};

nlohmann::json Optional(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

std::string Range(const model::JointLimits& l) {
  return l.lower && l.upper ? fmt::format("[{:.4g}, {:.4g}]", *l.lower, *l.upper) : "-";
}

// The holding torques against the efforts: "" when every joint holds, else the first that cannot.
std::string HoldingShortfall(const model::SerialChain& chain, const Eigen::VectorXd& u0) {
  for (int i = 0; i < chain.dof(); ++i) {
    const auto& effort = chain.joints[i].limits.effort;
    if (effort && std::abs(u0(i)) > *effort) {
      return fmt::format("joint '{}' needs {:.4g} N m to hold q0, above its effort {:.4g}",
                         chain.joints[i].name, std::abs(u0(i)), *effort);
    }
  }
  return "";
}

int RunRobot(const RobotArgs& args) {
  const model::SerialChain chain = mujoco::LoadArmFile(args.file);
  if (args.mjcf) {
    if (!(*args.mjcf >= 1e-6 && *args.mjcf <= 1e-2)) {
      throw std::invalid_argument(
          fmt::format("--mjcf: a physics step in [1e-6, 1e-2] s (got {})", *args.mjcf));
    }
    fmt::print("{}", mujoco::ChainMjcf(chain, *args.mjcf));
    return kOk;
  }
  const int n = chain.dof();
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(n);
  if (!args.at.empty()) {
    if (static_cast<int>(args.at.size()) != n) {
      throw std::invalid_argument(
          fmt::format("--at: expected {} angles (the arm's joints), got {}", n, args.at.size()));
    }
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(args.at[static_cast<size_t>(i)])) {
        throw std::invalid_argument(fmt::format("--at: entry {} is not finite", i + 1));
      }
      q0(i) = args.at[static_cast<size_t>(i)];
    }
  }
  // The arm at q0: holding torques, inertia, the linearisation and its structure.
  model::ChainDynamics dynamics(chain);
  linear::ChainLinearization lin;
  try {
    lin = linear::LinearizeChain(dynamics, q0);
  } catch (const std::domain_error& e) {  // M(q0) singular to working precision
    throw NumericalRefusal(fmt::format("--at: {}", e.what()));
  }
  Eigen::MatrixXd M;
  dynamics.MassMatrix(q0, M);
  const Eigen::VectorXd inertia_eig = M.selfadjointView<Eigen::Lower>().eigenvalues();
  const Eigen::VectorXcd eig = lin.sys.A.eigenvalues();
  const linear::StructuralTest ctrb = linear::AnalyzeControllability(lin.sys.A, lin.sys.B);
  const linear::StructuralTest obsv = linear::AnalyzeObservability(lin.sys.A, lin.sys.C);
  const ident::ChainBaseParameters base = ident::FindBaseParameters(dynamics);
  double mass = 0.0;
  for (const auto& j : chain.joints) mass += j.inertia.mass;
  const std::string shortfall = HoldingShortfall(chain, lin.u0);

  if (args.json) {
    nlohmann::json joints = nlohmann::json::array();
    for (const auto& j : chain.joints) {
      joints.push_back({{"name", j.name},
                        {"type", j.type == model::JointType::kRevolute ? "revolute" : "prismatic"},
                        {"link", j.link},
                        {"mass", j.inertia.mass},
                        {"com", io::VectorToJson(j.inertia.com)},
                        {"inertia", io::MatrixToJson(j.inertia.inertia)},
                        {"damping", j.damping},
                        {"friction", j.friction},
                        {"effort", Optional(j.limits.effort)},
                        {"velocity", Optional(j.limits.velocity)},
                        {"lower", Optional(j.limits.lower)},
                        {"upper", Optional(j.limits.upper)}});
    }
    const nlohmann::json out = {
        {"robot", chain.name},
        {"nq", n},
        {"gravity", io::VectorToJson(chain.gravity)},
        {"joints", joints},
        {"q0", io::VectorToJson(q0)},
        {"u0", io::VectorToJson(lin.u0)},
        {"holds", shortfall.empty()},
        {"M", io::MatrixToJson(M)},
        {"A", io::MatrixToJson(lin.sys.A)},
        {"B", io::MatrixToJson(lin.sys.B)},
        {"C", io::MatrixToJson(lin.sys.C)},
        {"eigenvalues", io::ComplexVectorToJson(eig)},
        {"controllable", ctrb.pbh_passes},
        {"observable", obsv.pbh_passes},
        {"base_parameters", {{"count", base.rank}, {"names", base.names}}},
    };
    fmt::print("{}\n", out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace));
    return kOk;
  }

  std::string text = fmt::format(
      "Arm '{}': {} joints, {:.4g} kg moving, gravity [{:g}, {:g}, {:g}] m/s^2\n",
      Printable(chain.name), n, mass, chain.gravity(0), chain.gravity(1), chain.gravity(2));
  text += fmt::format("{:<18} {:<9} {:<16} {:>8} {:>9} {:>9} {:>9}  {}\n", "joint", "type", "link",
                      "mass kg", "damping", "effort", "velocity", "travel");
  for (const auto& j : chain.joints) {
    text += fmt::format(
        "{:<18} {:<9} {:<16} {:>8.4g} {:>9.4g} {:>9} {:>9}  {}\n", Printable(j.name),
        j.type == model::JointType::kRevolute ? "revolute" : "prismatic", Printable(j.link),
        j.inertia.mass, j.damping, j.limits.effort ? fmt::format("{:.4g}", *j.limits.effort) : "-",
        j.limits.velocity ? fmt::format("{:.4g}", *j.limits.velocity) : "-", Range(j.limits));
  }
  text += fmt::format("\nAt q0 = [{:.4g}]:\n", fmt::join(q0, ", "));
  text += fmt::format("  holding torques G(q0) = [{:.4g}] N m: {}\n", fmt::join(lin.u0, ", "),
                      shortfall.empty() ? "within the efforts" : shortfall);
  text += fmt::format("  M(q0): eigenvalues from {:.4g} to {:.4g} (condition {:.3g})\n",
                      inertia_eig.minCoeff(), inertia_eig.maxCoeff(),
                      inertia_eig.maxCoeff() / inertia_eig.minCoeff());
  text += fmt::format("  linearisation ({} states): eigenvalues of A {}\n", 2 * n,
                      linear::FormatComplexList(eig));
  text += fmt::format("  controllable: {}; observable from the joint positions: {}\n",
                      ctrb.pbh_passes ? "yes" : "no", obsv.pbh_passes ? "yes" : "no");
  text += fmt::format(
      "Base parameters: {} of the {} (10 per link and the dampings) act on the joint torques, "
      "and only they can be identified from motion\n",
      base.rank, base.names.size() + base.dependent.size());
  fmt::print("{}", text);
  return kOk;
}

}  // namespace

void RegisterRobotCommands(CLI::App& app, const GlobalOptions&,
                           std::vector<std::pair<CLI::App*, CommandBody>>& commands) {
  auto args = std::make_shared<RobotArgs>();
  CLI::App* robot = app.add_subcommand(
      "robot", "a serial arm from its URDF or MJCF: its joints, and its linearisation about q0");
  robot->add_option("file", args->file, "the arm: .urdf, or .xml/.mjcf (MuJoCo)")->required();
  robot->add_option("--at", args->at, "configuration q1,...,qn in rad (m) (default: all 0)")
      ->delimiter(',');
  robot->add_flag("--json", args->json, "one JSON object on stdout");
  robot
      ->add_option("--mjcf", args->mjcf,
                   "print the arm as a MuJoCo MJCF model at this physics step (s) instead: "
                   "the model armctl's MuJoCo runs of a [robot] use")
      ->excludes("--json")
      ->excludes("--at");
  commands.emplace_back(robot, [args] { return RunRobot(*args); });
}

}  // namespace armctl::cli
