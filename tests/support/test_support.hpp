#pragma once

// Helpers shared by the tests: reference data quoted from docs/thesis-notes.md, a numerical
// differentiator, a plain RK4 stepper independent of the library's integrators, and a runner
// for the CLI binary.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "armctl/model/arm_parameters.hpp"

namespace armctl::testing {

/// docs/thesis-notes.md: the linearisation at the upright position, 4 decimals.
Eigen::MatrixXd ThesisA();
Eigen::MatrixXd ThesisB();

/// A second, clearly different, valid parameter set (no symmetry with the thesis's).
model::ArmParameters OtherArm();

/// Central finite-difference Jacobian of f at x, step h per coordinate.
Eigen::MatrixXd NumericJacobian(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                const Eigen::VectorXd& x, double h = 1e-6);

/// Classic fixed-step RK4 of xdot = f(x) from x0 over [0, t_end], written here so the tests
/// do not rely on the integrators under test.
Eigen::VectorXd Rk4(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                    Eigen::VectorXd x0, double t_end, double dt);

/// The armctl source tree: ARMCTL_SOURCE_DIR from the environment when set, else the source
/// folder recorded in the CMakeCache.txt of the build this test program belongs to.
/// Found at run time, not compiled in, so that a test's object file does not depend on where
/// the clone is (the compiler cache then serves every clone). Aborts when neither says.
const std::string& SourceDir();

/// build/bin/armctl: ARMCTL_CLI from the environment when set, else `armctl` beside this test
/// program (both are in the build's bin/ folder).
const std::string& CliPath();

/// Result of running the armctl binary.
struct CliResult {
  int exit_code = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

/// Runs build/bin/armctl with `args` (a shell-quoted string) in `cwd` (default: a fresh temp
/// dir) and collects exit code, stdout and stderr.
CliResult RunCli(const std::string& args, const std::filesystem::path& cwd = {});

/// Runs build/bin/armctl with an argument vector (no shell: any byte may be in an argument) in
/// `cwd`, with `env` entries ("NAME=value") added to or replacing the environment.
CliResult RunCliArgs(const std::vector<std::string>& args, const std::filesystem::path& cwd,
                     const std::vector<std::string>& env = {});

/// A program started by StartProgram: its pid and where its stdout and stderr go.
struct StartedProgram {
  int pid = -1;
  std::filesystem::path out, err;
};

/// Starts `program` (an absolute path) with `args` in `cwd`, `env` added to the environment,
/// stdin from /dev/null; WaitProgram collects it.
StartedProgram StartProgram(const std::string& program, const std::vector<std::string>& args,
                            const std::filesystem::path& cwd,
                            const std::vector<std::string>& env = {});
CliResult WaitProgram(const StartedProgram& program);

/// A fresh empty directory under the system temp dir, removed by the caller or at exit.
std::filesystem::path MakeTempDir(const std::string& tag);

/// The whole file as a string (empty when it cannot be read).
std::string ReadText(const std::filesystem::path& path);

/// Writes text to a file (test fixtures).
void WriteText(const std::filesystem::path& path, const std::string& text);

/// `j` without its wall times (every key holding "seconds", and "solve_time_s"), at any depth:
/// what may differ between two runs of the same study.
nlohmann::json WithoutTimings(nlohmann::json j);

/// A motion file (t,q1,q2,u1,u2) of `arm` following a finite Fourier series per joint (base
/// frequency 0.2 Hz, 5 harmonics, |q| < 1 rad) for `seconds` at `rate` Hz, the torques from the
/// model's inverse dynamics, Gaussian noise of the given deviations on q and u.
std::string FourierMotionCsv(const model::ArmParameters& arm, double seconds, double rate,
                             double q_noise, double u_noise, std::uint64_t seed);

/// Number of lines in s (a final line without '\n' counts).
int CountLines(const std::string& s);

}  // namespace armctl::testing
