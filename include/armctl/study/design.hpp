#pragma once

// Designs every controller and observer of a scenario (thesis sections 3.2-3.5, 4.3-4.5). Each
// result mirrors its spec: the variant alternative of a result is the algorithm that made it,
// with that algorithm's own result struct and status.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "armctl/cluster/cluster.hpp"
#include "armctl/control/lqr.hpp"
#include "armctl/control/observer_design.hpp"
#include "armctl/control/pole_placement.hpp"
#include "armctl/fuzzy/pdc_design.hpp"
#include "armctl/fuzzy/ts_model.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/scenario/scenario.hpp"

namespace armctl::study {

/// The status of a design, as the algorithm that made it reports it.
using DesignStatus = std::variant<control::LqrStatus, control::PlacementStatus, lmi::LmiStatus>;

/// True for LqrStatus::kSuccess, PlacementStatus::kSuccess and LmiStatus::kFeasible.
bool Succeeded(const DesignStatus& status);
const char* ToString(const DesignStatus& status);

/// A TS-fuzzy design: its model and the LMI design on it.
struct FuzzyDesignOn {
  std::shared_ptr<const fuzzy::TsModel> ts_model;
  fuzzy::FuzzyDesign fuzzy;
};

/// A designed controller: u = u0 - K (x - x0) about its operating point (linear kinds), or the
/// PDC u = G(q) - sum h_i F_i x (fuzzy).
struct ControllerDesign {
  std::string name;
  linear::ArmLinearization linearization;  ///< the model at `at` (the linear kinds' design model)
  using Result = std::variant<control::LqrResult, control::PlacementResult, FuzzyDesignOn>;
  Result result;
  /// s: a direct discrete design on the ZOH model at this period (its poles are then z-plane
  /// poles, eig(Ad - Bd K)); nullopt: continuous.
  std::optional<double> sample_time;
  /// Linear: every closed-loop pole in the open left half plane (inside the unit circle when
  /// discrete); fuzzy: certified by the LMIs (inside the box). An unstable placement is
  /// designed as asked, with a warning.
  bool stable = false;
  std::vector<std::string> warnings;
  double seconds = 0.0;  ///< wall time of the design (DesignAll), s

  DesignStatus status() const;
  bool ok() const { return Succeeded(status()); }
  const std::string& message() const;  ///< empty on success, else one line
  const char* type() const;            ///< "lqr", "place" or "ts-pdc"
  /// Linear kinds: the 2 x 4 gain and eig(A - B K); nullptr for the fuzzy kind.
  const Eigen::MatrixXd* K() const;
  const Eigen::VectorXcd* closed_loop_poles() const;
  const FuzzyDesignOn* fuzzy() const { return std::get_if<FuzzyDesignOn>(&result); }
};

/// A designed observer: Luenberger xhat' = A xhat + B u + L (y - C xhat) (linear kinds), or the
/// fuzzy observer.
struct ObserverDesign {
  std::string name;
  linear::ArmLinearization linearization;
  std::variant<control::ObserverDesign, FuzzyDesignOn> result;
  Eigen::VectorXcd requested_poles;                                      ///< type "place"
  fuzzy::PremiseSource premises_from = fuzzy::PremiseSource::kEstimate;  ///< type "ts"
  /// s: a direct discrete design (poles in the z-plane), in `form`; nullopt: continuous.
  std::optional<double> sample_time;
  control::DiscreteObserverForm form = control::DiscreteObserverForm::kCurrent;
  bool stable = false;  ///< the estimation error decays (every pole in the open LHP, or |z| < 1)
  std::vector<std::string> warnings;
  double seconds = 0.0;  ///< wall time of the design (DesignAll), s

  DesignStatus status() const;
  bool ok() const { return Succeeded(status()); }
  const std::string& message() const;
  const char* type() const;  ///< "lqr", "place" or "ts"
  const control::ObserverDesign* luenberger() const {
    return std::get_if<control::ObserverDesign>(&result);
  }
  const FuzzyDesignOn* fuzzy() const { return std::get_if<FuzzyDesignOn>(&result); }
};

/// A controller designed on `plant`; a robust PDC (robust = true) on every arm of
/// `uncertainty`'s box about it. @throws std::invalid_argument for a robust spec without one.
ControllerDesign DesignController(const model::ArmParameters& plant,
                                  const scenario::ControllerSpec& spec,
                                  const scenario::UncertaintySpec* uncertainty = nullptr);
ObserverDesign DesignObserver(const model::ArmParameters& plant,
                              const scenario::ObserverSpec& spec);

/// The TS model of a fuzzy spec.
std::shared_ptr<const fuzzy::TsModel> MakeTsModel(const model::ArmParameters& plant,
                                                  const scenario::TsModelSpec& spec);

/// The LMI options of the fuzzy designs: lmilab's semantics (every LMI shifted in feasp).
lmi::LmiOptions FuzzyLmiOptions();

/// The PDC options of a "ts-pdc" spec (decay 0 when it is "max": the caller bisects).
fuzzy::PdcOptions PdcOptionsFor(const scenario::TsPdcSpec& spec);

/// The PDC design a spec asks for at its decay rate (or `decay` when given): the gain-norm
/// objective, a fixed rate, or the largest rate by bisection; discrete at `sample_time`.
/// `robust`: the uncertain polytope of a robust spec (fuzzy::PdcOptions::robust).
fuzzy::FuzzyDesign DesignPdcFor(const fuzzy::TsModel& model, const scenario::TsPdcSpec& spec,
                                std::optional<double> decay = std::nullopt,
                                std::optional<double> sample_time = std::nullopt,
                                std::shared_ptr<const fuzzy::UncertainArmModel> robust = nullptr);

/// The fuzzy observer a spec asks for (at `decay` when given; discrete at `sample_time`).
fuzzy::FuzzyDesign DesignFuzzyObserverFor(const fuzzy::TsModel& model,
                                          const scenario::TsObserverSpec& spec,
                                          std::optional<double> decay = std::nullopt,
                                          std::optional<double> sample_time = std::nullopt);

/// The period a strategy's digital parts fix, if any: the controller's when it is a discrete
/// design, else its observer's (`observer` may be null). A direct discrete design runs only at
/// its own period; the scenario keeps a pair's two periods equal.
std::optional<double> DesignPeriod(const ControllerDesign& controller,
                                   const ObserverDesign* observer);

/// Every design of the scenario, in file order, each timed (`seconds`).
struct DesignSet {
  std::vector<ControllerDesign> controllers;
  std::vector<ObserverDesign> observers;

  const ControllerDesign* FindController(std::string_view name) const;
  const ObserverDesign* FindObserver(std::string_view name) const;
};

/// With a cluster of several ranks each rank designs every size()-th of them and every rank
/// returns the whole set (cluster/cluster.hpp): each design is made once.
DesignSet DesignAll(const scenario::Scenario& scenario,
                    const cluster::Cluster& cluster = cluster::LocalCluster());

}  // namespace armctl::study
