#pragma once

// A tracking law (control/tracking_law.hpp) as a chain simulator's controller
// (sim::ChainController): at time t it follows the run's reference (control/reference.hpp), or
// holds the law's target at rest when the run has none.

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "armctl/control/reference.hpp"
#include "armctl/control/tracking_law.hpp"
#include "armctl/sim/chain_simulator.hpp"

namespace armctl::study {

class TrackingController final : public sim::ChainController {
 public:
  /// `law` follows `reference`, or holds (target, 0) without one (target: n entries).
  TrackingController(std::unique_ptr<control::TrackingLaw> law,
                     std::optional<control::JointReference> reference,
                     const Eigen::VectorXd& target);

  Eigen::Index state_size() const override { return law_->state_size(); }
  Eigen::VectorXd InitialState() const override { return law_->InitialState(); }
  void Torque(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
              Eigen::VectorXd& u) override;
  void Rate(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
            Eigen::VectorXd& wdot) override;
  std::string state_name() const override { return law_->state_name(); }

  /// The desired motion at t.
  control::DesiredMotion DesiredAt(double t) const;
  control::TrackingLaw& law() { return *law_; }

 private:
  // The desired motion at t, evaluated once for a Torque and the Rate that follows it.
  const control::DesiredMotion& At(double t);

  std::unique_ptr<control::TrackingLaw> law_;
  std::optional<control::JointReference> reference_;
  control::DesiredMotion rest_;
  double at_t_ = 0.0;
  std::optional<control::DesiredMotion> at_;
};

}  // namespace armctl::study
