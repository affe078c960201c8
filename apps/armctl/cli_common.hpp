#pragma once

// Shared pieces of the armctl command-line program: the scenario option, exit codes, and the
// plain-text formatting of matrices. The commands themselves are thin: they call the library
// and print.

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "armctl/cluster/cluster.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"

namespace armctl::cli {

/// Exit codes of every command.
enum ExitCode : int {
  kOk = 0,
  kInternalError = 1,    ///< a bug: please report
  kBadInput = 2,         ///< bad command line or scenario file; nothing written
  kNumericalRefusal = 3  ///< the request is well-formed but has no valid answer
};

/// A well-formed request without a valid answer (uncontrollable, no stabilising solution, ...).
/// main() prints what() on one line and exits with kNumericalRefusal.
class NumericalRefusal : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The one mapping of a design's status to the command's outcome: a design that did not
/// succeed (whatever the algorithm's status: not stabilisable, infeasible LMIs, ...) is a
/// numerical refusal, exit 3, with the design's own one-line message.
template <typename Design>
void RequireDesigned(const Design& d) {
  constexpr bool controller = std::is_same_v<Design, study::ControllerDesign>;
  if (!d.ok()) {
    throw NumericalRefusal(fmt::format("{} '{}': {} ({})", controller ? "controller" : "observer",
                                       d.name, d.message(), study::ToString(d.status())));
  }
}

/// Runs `body`, and where the library refuses one of its options by the option's name ("samples:
/// must be ..."), names the command-line flag that gave it instead ("--samples: must be ...").
/// `flags` pairs each field with its flag, for the flags given on the command line.
template <typename Body>
auto NamingFlags(const std::vector<std::pair<std::string, std::string>>& flags, Body&& body)
    -> decltype(body()) {
  try {
    return body();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    for (const auto& [field, flag] : flags) {
      if (what.rfind(field + ":", 0) == 0) {
        throw std::invalid_argument(flag + what.substr(field.size()));
      }
    }
    throw;
  }
}

/// What this armctl was built from (apps/armctl/build_info.cpp).
struct BuildInfo {
  std::string version;  ///< armctl's, as project() gives it
  std::string
      git_commit;  ///< 12 hex digits, "-dirty" after them for a changed tree; "" outside git
  std::string csdp_version, dsdp_version;  ///< the Debian packages' versions
};
const BuildInfo& TheBuildInfo();

/// "armctl 0.1.0 (git 0123456789ab)", or without the commit outside a git checkout.
std::string ArmctlVersionText();

/// Options every command shares.
struct GlobalOptions {
  std::string scenario_path;  ///< empty: the embedded thesis scenario
  /// The MPI job a distributed command (robustness, roa, sweep) runs in, set by main() when a
  /// launcher started the process; null: this process alone.
  const cluster::Cluster* cluster = nullptr;
};

/// The ranks a command's study is shared over: the MPI job, or this process alone.
const cluster::Cluster& ClusterOf(const GlobalOptions& options);

/// The --threads help of the commands that run studies.
inline constexpr const char* kThreadsHelp =
    "worker threads per process (default: the cores, shared among the MPI ranks of a node)";

/// Adds `--threads` to `cmd`: 0 (the default: the cores) to study::kMaxThreads; beyond that,
/// or not a number, the parse fails naming the flag (exit 2).
CLI::Option* AddThreadsOption(CLI::App* cmd, unsigned* threads, const std::string& help);

/// The optional --out FOLDER of a command (none given: nothing written); an empty name is
/// refused as bad input, not taken for "none".
CLI::Option* AddOutOption(CLI::App* cmd, std::string* out, const std::string& help);

/// Adds the seed option `name` to `cmd`: a decimal integer in [0, 2^64 - 1] exactly, without
/// sign; anything else (-1, 2^64, 1e3) fails the parse naming the flag (exit 2). `seed` is set
/// only when the option is given.
CLI::Option* AddSeedOption(CLI::App* cmd, const std::string& name,
                           std::optional<std::uint64_t>* seed, const std::string& help);

/// A seed as AddSeedOption reads it, or nullopt.
std::optional<std::uint64_t> ParseSeed(std::string_view text);

/// A whole string as a finite number, or nullopt.
std::optional<double> ParseFiniteNumber(std::string_view text);

/// The library's message "field: reason" with the field named as the command-line flag that
/// sets it ("sample_time" -> "--sample-time"), for the fields in `flags`; others unchanged.
std::string WithFlagName(std::string_view message, const std::vector<std::string_view>& flags);

/// Progress lines on stderr for work that may take long: a line is printed only once
/// `quiet_seconds` have passed since construction, so that quick runs stay silent.
class ProgressLines {
 public:
  explicit ProgressLines(std::string command, double quiet_seconds = 2.0);
  /// Prints "armctl COMMAND: line" when the quiet time is over.
  void operator()(const std::string& line) const;

 private:
  std::string command_;
  double quiet_seconds_;
  std::chrono::steady_clock::time_point start_;
};

/// Installs the LMI solves' progress hook (lmi::SetSolveProgressHook) of this process: once a
/// run has passed 2 s, a line on stderr at most every 5 s while LMIs are being solved.
void ReportLongLmiSolves();

/// `text` for a one-line message: at most 40 characters, each non-printable one as '?'.
std::string Printable(std::string_view text);

/// Loads the selected scenario. Over several ranks rank 0 reads the file and sends its text
/// (the others may not see the file), and a file it cannot read is reported by rank 0 alone.
/// @throws scenario::ScenarioError; cluster::RootFailed on the other ranks.
scenario::Scenario LoadSelectedScenario(const GlobalOptions& options);

/// LoadSelectedScenario for a command of the 2-link [plant] only (`command`: "armctl roa"):
/// a [robot] scenario is refused as bad input, naming the command.
scenario::Scenario LoadTwoLinkScenario(const GlobalOptions& options, std::string_view command);

/// Runs `stage` on rank 0 only (checking and staging the output folder, say) and tells every
/// rank how it ended: rank 0 rethrows its failure, the others throw cluster::RootFailed with
/// the exit code of that failure. Collective; on one process just stage().
void OnRoot(const cluster::Cluster& cluster, const std::function<void()>& stage);

/// How a failure ends a command: the exit code (the one table, ExitCode above), the line to
/// print, and whether it is internal (a bug or the machine, not the input).
struct Failure {
  int exit_code = kInternalError;
  std::string message;
  bool internal = true;
};
Failure FailureOf(const std::exception_ptr& error);

/// A subcommand's body, run after parsing; returns an exit code.
using CommandBody = std::function<int()>;

/// Registers the model commands: scenario, equilibria, linearize, reproduce.
void RegisterModelCommands(CLI::App& app, const GlobalOptions& global,
                           std::vector<std::pair<CLI::App*, CommandBody>>& commands);

/// Registers the design command.
void RegisterDesignCommands(CLI::App& app, const GlobalOptions& global,
                            std::vector<std::pair<CLI::App*, CommandBody>>& commands);

/// Registers the simulate command.
void RegisterSimulateCommands(CLI::App& app, const GlobalOptions& global,
                              std::vector<std::pair<CLI::App*, CommandBody>>& commands);

/// Registers the sweep command.
void RegisterSweepCommands(CLI::App& app, const GlobalOptions& global,
                           std::vector<std::pair<CLI::App*, CommandBody>>& commands);

/// Registers the sampling command.
void RegisterSamplingCommands(CLI::App& app, const GlobalOptions& global,
                              std::vector<std::pair<CLI::App*, CommandBody>>& commands);

/// Registers the robustness command.
void RegisterRobustnessCommands(CLI::App& app, const GlobalOptions& global,
                                std::vector<std::pair<CLI::App*, CommandBody>>& commands);

/// Registers the roa command.
void RegisterRoaCommands(CLI::App& app, const GlobalOptions& global,
                         std::vector<std::pair<CLI::App*, CommandBody>>& commands);

/// Registers the identify command.
void RegisterExciteCommands(CLI::App& app, const GlobalOptions& global,
                            std::vector<std::pair<CLI::App*, CommandBody>>& commands);
void RegisterIdentifyCommands(CLI::App& app, const GlobalOptions& global,
                              std::vector<std::pair<CLI::App*, CommandBody>>& commands);

/// Registers the export command.
void RegisterExportCommands(CLI::App& app, const GlobalOptions& global,
                            std::vector<std::pair<CLI::App*, CommandBody>>& commands);

/// Registers the robot command (an arm's URDF or MJCF, described and linearised).
void RegisterRobotCommands(CLI::App& app, const GlobalOptions& global,
                           std::vector<std::pair<CLI::App*, CommandBody>>& commands);

/// Registers the mjcf and validate commands.
void RegisterValidateCommands(CLI::App& app, const GlobalOptions& global,
                              std::vector<std::pair<CLI::App*, CommandBody>>& commands);

/// A progress callback (done, total) that draws a bar on stderr when stderr is a terminal,
/// and does nothing otherwise.
std::function<void(size_t, size_t)> TerminalProgressBar(std::string label);

}  // namespace armctl::cli
