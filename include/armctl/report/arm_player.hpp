#pragma once

// The arm animation of report.html: both links drawn to scale from the arm's lengths, at the
// angles of any of the report's runs (linear interpolation between output samples), with
// play/pause, speed, a time slider and the state trace beside it; several runs side by side.
// The container has id="arm-player"; every line's end points are in metres (x right, y up, q
// measured from the upright, as in MuJoCo's arm), so a script can read the drawn angles back.

#include <string>
#include <vector>

#include "armctl/model/arm_parameters.hpp"
#include "armctl/sim/simulator.hpp"

namespace armctl::report {

/// A run the player offers.
struct PlayerRun {
  std::string name;                               ///< an identifier (its CSV is runs/NAME.csv)
  std::string label;                              ///< for people
  const sim::SimulationResult* result = nullptr;  ///< t and x; at least 2 samples
  bool selected = false;                          ///< shown when the page opens
};

/// The player's HTML fragment (container, inline data and script) for Document::Embed. Angles
/// are embedded to 1e-9 rad.
std::string ArmPlayerHtml(const model::ArmParameters& arm, const std::vector<PlayerRun>& runs);

}  // namespace armctl::report
