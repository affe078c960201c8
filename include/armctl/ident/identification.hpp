#pragma once

// The base parameters of an arm (model/base_parameters.hpp) from its measured motion: joint
// velocities and accelerations by a Savitzky-Golay differentiator, then weighted least squares
// on tau = Y(q, qd, qdd) pi, with each parameter's standard deviation.
//
// The differentiator fits a polynomial of degree 4 to each window of 2m + 1 samples and takes
// its value and derivatives at the centre (m samples at each end of a file are dropped). The
// half-width m is given, or chosen from the data in two steps. First a cap: the widest window
// whose acceleration filter stays exact to 0.1 % up to twice the motion's effective frequency
// rms(qdd) / rms(qd), that frequency measured at the widest window and again at the cap until
// the cap stays (narrow windows would count their noise as motion). A wider window removes
// more noise from the accelerations and attenuates more of their signal, which the torques
// alone do not see: the fit would absorb it into biased inertias. Then, up to the cap, the m
// whose derivatives explain the measured torques best (the smallest residual of the fit below
// over a geometric ladder of m): noise-free data get the narrowest window.
//
// The equations are averaged over blocks of consecutive samples, the regressor's rows and the
// torques alike (the same linear filter on both sides keeps tau = Y pi exact), a block as long
// as the motion's effective frequency turns by 1 rad: this removes most of the torque noise a
// tracking controller puts in (its feedback on the noisy encoders, correlated with the noise in
// the accelerations, which biases a fit sample by sample) and leaves nearly independent
// equations. A torque row is taken as acting at its sample's instant: a log of torques each
// held over the period after its sample is better given as the mean of consecutive ones.
//
// The fit is two-stage: ordinary least squares gives each joint's residual variance, and the
// final fit weights each joint's equations by its inverse. The covariance of the estimate is
// sigma^2 (A' W A)^-1, the standard deviations its diagonal's roots; the condition number is
// that of the weighted regressor with its columns scaled to unit norm (so that units do not
// count). An estimate whose regressor is ill conditioned, or any of whose parameters is not
// distinguished from zero (3 std at least its value; on the thesis arm, whose seven are all
// nonzero), is reported as not identified.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "armctl/ident/motion_data.hpp"
#include "armctl/model/arm_parameters.hpp"
#include "armctl/model/base_parameters.hpp"

namespace armctl::ident {

struct IdentifyOptions {
  std::optional<int> half_window;  ///< m of the differentiator; nullopt: by cross-validation
  /// Above this condition number of the scaled regressor the data do not excite every
  /// parameter: the estimate is reported as ill conditioned.
  double max_condition = 1e3;
};

/// The velocities and accelerations of one file's interior samples (samples x n).
struct Derivatives {
  Eigen::MatrixXd q, qd, qdd, u;
  int half_window = 0;
};

/// What the fit is of: tau = Y(q, qd, qdd) pi with n torques and p base parameters.
struct RegressorModel {
  int joints = 2;                  ///< n
  std::vector<std::string> names;  ///< the base parameters' names, p of them
  /// Y (n x p) at one sample; it may keep scratch of its own (one thread at a time).
  std::function<void(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                     const Eigen::VectorXd& qdd, Eigen::MatrixXd& Y)>
      regressor;
  /// Every base parameter of a physical arm is nonzero (the thesis arm's seven): one not
  /// distinguished from zero is not identified. False for a chain's base set, in which a
  /// parameter may be zero on the arm (a centre of mass on a link's line).
  bool nonzero_parameters = false;
  int parameters() const { return static_cast<int>(names.size()); }
};

/// The thesis arm's: model::Regressor and its seven base parameters (model/base_parameters.hpp).
RegressorModel TwoLinkRegressorModel();

/// Savitzky-Golay derivatives of `data` with half-width m (see the header) at every
/// stride-th interior sample: velocities from the angles, or from the measured velocities when
/// the file has them; accelerations from the same. Precondition: 2m + 1 <= samples, m >= 3.
Derivatives Differentiate(const MotionData& data, int half_window, long stride = 1);

/// Derivatives of every file with one half-width.
std::vector<Derivatives> DifferentiateAll(const std::vector<MotionData>& data, int half_window,
                                          long stride = 1);

/// The half-width m (3 up to a quarter of the shortest file's samples, at most 200) whose
/// derivatives explain the measured torques best: the smallest residual of the least-squares
/// fit (see the header).
int ChooseHalfWindow(const std::vector<MotionData>& data);

struct Identification {
  std::vector<std::string> names;  ///< the base parameters' (RegressorModel::names)
  Eigen::VectorXd value, std;      ///< per base parameter
  Eigen::MatrixXd covariance;
  double condition_number = 0.0;
  Eigen::VectorXd residual_rms;   ///< N m, per joint
  long samples = 0;               ///< the samples fitted (all files)
  std::vector<int> half_windows;  ///< per file
  long block = 1;  ///< consecutive samples averaged into one equation (regressor and torque)
  /// The data do not determine every parameter (condition number or a parameter's std).
  bool ill_conditioned = false;
  /// One line per problem: ill conditioning, a parameter not distinguished from zero, a
  /// physically impossible value (a negative inertia or damping, no arm with these values).
  std::vector<std::string> flags;
  /// A full arm with the identified dynamics (model::Realize), like `like`; nullopt when no
  /// physical arm has them, and always from IdentifyBase (a base set alone).
  std::optional<model::ArmParameters> arm;
};

/// Identifies `model`'s base parameters from every file of `data` together (stages 1 to 4 of
/// the header; no physical realisation). @throws DataError when a file is too short for the
/// differentiator's window or has another number of joints than the model.
Identification IdentifyBase(const std::vector<MotionData>& data, const RegressorModel& model,
                            const IdentifyOptions& options = {});

/// Identifies the thesis arm's base parameters from every file of `data` together, and the
/// physical arm like `like` that has them (model::Realize), or a flag saying none does.
/// @throws DataError when a file is too short for the differentiator's window.
Identification Identify(const std::vector<MotionData>& data, const model::ArmParameters& like,
                        const IdentifyOptions& options = {});

}  // namespace armctl::ident
