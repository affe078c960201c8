// armctl: model, design, simulate and compare controllers for a two-link robot arm.
// This file only parses the command line and maps failures to exit codes; see cli_common.hpp.

#include <fmt/format.h>

#include <cstdio>
#include <exception>
#include <stdexcept>

#include "cli_common.hpp"

int main(int argc, char** argv) {
  using namespace armctl::cli;
  CLI::App app{
      "armctl: model, design, simulate and compare controllers for a two-link robot arm.\n"
      "Every command works on the embedded thesis scenario unless --scenario names a file."};
  app.require_subcommand(0, 1);  // an unknown word is then reported by name
  app.fallthrough();
  GlobalOptions global;
  app.add_option("--scenario", global.scenario_path, "scenario TOML file (default: the thesis)");

  std::vector<std::pair<CLI::App*, CommandBody>> commands;
  RegisterModelCommands(app, global, commands);
  RegisterDesignCommands(app, global, commands);
  RegisterSimulateCommands(app, global, commands);
  RegisterSweepCommands(app, global, commands);
  RegisterValidateCommands(app, global, commands);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return kBadInput;
  }

  if (app.get_subcommands().empty()) {
    fmt::print(stderr, "error: a command is required (see armctl --help)\n");
    return kBadInput;
  }
  for (const auto& [sub, body] : commands) {
    if (!sub->parsed()) continue;
    try {
      return body();
    } catch (const std::invalid_argument& e) {
      fmt::print(stderr, "error: {}\n", e.what());
      return kBadInput;
    } catch (const NumericalRefusal& e) {
      fmt::print(stderr, "error: {}\n", e.what());
      return kNumericalRefusal;
    } catch (const std::exception& e) {
      fmt::print(stderr, "internal error: {}\n", e.what());
      return kInternalError;
    }
  }
  return kInternalError;
}
