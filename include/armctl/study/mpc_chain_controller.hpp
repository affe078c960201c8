#pragma once

// An MPC (control/mpc.hpp) or an NMPC (control/nmpc.hpp) as a chain simulator's controller
// (sim::ChainController): one QP at each sample. Regulating, it runs its design as the 2-link
// loop does. Following a run's reference, the cost weighs the plan against the reference
// sampled at the horizon's instants t + j T (j = 0..N), with the feed-forward torques of the
// arm's inverse dynamics there (its Coulomb friction left out, as the prediction leaves it out):
// - a linear MPC is then linearised along the reference at each sample (the time-varying
//   linearisations of tracking, control::AlongTheReference), not about its operating point;
// - an NMPC keeps its real-time iteration along its own plan, against the reference's cost.
// The design's terminal cost P (the DARE's at the target) weighs the last state's deviation from
// the reference's.

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "armctl/control/mpc.hpp"
#include "armctl/control/nmpc.hpp"
#include "armctl/control/reference.hpp"
#include "armctl/control/tracking_law.hpp"
#include "armctl/model/serial_chain.hpp"
#include "armctl/sim/chain_simulator.hpp"

namespace armctl::study {

class MpcChainController final : public sim::ChainController {
 public:
  /// A linear MPC designed on the chain `arm` at the period `sample_time` (s), following
  /// `reference` or regulating without one.
  MpcChainController(const control::MpcResult& design, const model::SerialChain& arm,
                     double sample_time, std::optional<control::JointReference> reference);
  /// An NMPC designed on a chain (a contract: not the 2-link [plant]'s), following `reference`
  /// or regulating without one.
  MpcChainController(const control::NmpcResult& design,
                     std::optional<control::JointReference> reference);

  void Torque(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
              Eigen::VectorXd& u) override;
  std::optional<sim::SolverReport> solver_report() const override;
  std::optional<double> last_solve_seconds() const override;

 private:
  // The desired states and feed-forward torques over the horizon from t.
  void Sample(double t);

  double sample_time_;
  std::optional<control::JointReference> reference_;
  // A linear MPC regulating: its own controller; following a reference, or an NMPC: the
  // shooting controller, on `along_` for a linear MPC.
  std::unique_ptr<control::MpcController> linear_;
  std::unique_ptr<control::NmpcResult> along_;
  std::unique_ptr<control::NmpcController> shooting_;
  std::unique_ptr<control::ModelTorques> model_;
  control::HorizonReference horizon_;
};

}  // namespace armctl::study
