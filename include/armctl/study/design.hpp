#pragma once

// Designs every controller and observer of a scenario (thesis sections 3.2-3.5): each spec is
// designed on the arm's linearisation at its configuration.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "armctl/fuzzy/pdc_design.hpp"
#include "armctl/fuzzy/ts_model.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/scenario/scenario.hpp"

namespace armctl::study {

/// A designed linear state-feedback controller u = -K (x - x0) (+ u0 about the operating point).
struct LinearControllerDesign {
  std::string name;
  std::string type;  ///< "lqr" or "place"
  bool ok = false;
  std::string message;                     ///< why not, when !ok (one line)
  linear::ArmLinearization linearization;  ///< the model it was designed on
  Eigen::MatrixXd K;                       ///< 2 x 4
  Eigen::VectorXcd closed_loop_poles;      ///< eig(A - B K)
  /// Linear: every closed-loop pole in the open left half plane; TS-fuzzy: certified by the
  /// LMIs (inside the box). An unstable placement is designed as asked, with a warning.
  bool stable = false;
  // type "lqr"
  Eigen::MatrixXd P;              ///< Riccati solution
  double riccati_residual = 0.0;  ///< relative
  // type "place"
  Eigen::VectorXcd requested_poles;
  double eigenvector_condition = 0.0;
  double max_relative_pole_error = 0.0;
  std::vector<std::string> warnings;
  // type "ts-pdc"
  std::shared_ptr<const fuzzy::TsModel> ts_model;
  fuzzy::FuzzyDesign fuzzy;
};

/// A designed Luenberger observer xhat' = A xhat + B u + L (y - C xhat).
struct LinearObserverDesign {
  std::string name;
  std::string type;
  bool ok = false;
  std::string message;
  linear::ArmLinearization linearization;
  Eigen::MatrixXd L;       ///< 4 x 2
  Eigen::VectorXcd poles;  ///< eig(A - L C)
  bool stable = false;     ///< the estimation error decays (every pole in the open LHP)
  Eigen::MatrixXd P;       ///< lqr: dual Riccati solution
  double riccati_residual = 0.0;
  Eigen::VectorXcd requested_poles;  ///< place
  double eigenvector_condition = 0.0;
  std::vector<std::string> warnings;
  // type "ts"
  std::shared_ptr<const fuzzy::TsModel> ts_model;
  fuzzy::FuzzyDesign fuzzy;
};

LinearControllerDesign DesignController(const model::ArmParameters& plant,
                                        const scenario::LinearDesignSpec& spec);
LinearObserverDesign DesignObserver(const model::ArmParameters& plant,
                                    const scenario::LinearDesignSpec& spec);

/// The TS model of a fuzzy spec.
std::shared_ptr<const fuzzy::TsModel> MakeTsModel(const model::ArmParameters& plant,
                                                  const scenario::LinearDesignSpec& spec);

/// The LMI options of the fuzzy designs: lmilab's semantics (every LMI shifted in feasp).
lmi::LmiOptions FuzzyLmiOptions();

/// The PDC options of a "ts-pdc" spec (decay 0 when it is "max": the caller bisects).
fuzzy::PdcOptions PdcOptionsFor(const scenario::LinearDesignSpec& spec);

/// Every design of the scenario, in file order.
struct DesignSet {
  std::vector<LinearControllerDesign> controllers;
  std::vector<LinearObserverDesign> observers;
};

DesignSet DesignAll(const scenario::Scenario& scenario);

}  // namespace armctl::study
