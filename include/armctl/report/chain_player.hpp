#pragma once

// The arm animation of a [robot]'s report (issue 37): the arm drawn in 3-D at the angles of any
// of its runs, each link a segment between its joint frames' origins (the last one to its
// centre of mass), by an orthographic projection into SVG that the reader turns by dragging
// (or by the view buttons), with the 2-link player's time controls (play/pause, speed, a time
// slider) and each run's joint-angle trace. Self-contained: the frames are computed here by
// forward kinematics and embedded; the page makes no request. The container has
// id="chain-player"; every joint's circle carries its world position (data-x, data-y, data-z,
// metres, z up) so that a script can check what is drawn against the kinematics: exact at the
// embedded frames, interpolated linearly between them (which shortens a turning link by
// O(angle step ^ 2): 1e-6 m at 600 frames of the Panda's runs).

#include <string>
#include <vector>

#include "armctl/model/serial_chain.hpp"
#include "armctl/report/arm_player.hpp"

namespace armctl::report {

/// At most this many frames are embedded per run (evenly strided over its output grid, the
/// last one kept): a 7-axis run of 3 s at 1 kHz would otherwise embed 24,000 points.
inline constexpr int kMaxPlayerFrames = 600;

/// The player's HTML fragment for Document::Embed; `runs` as for the 2-link player, their
/// states of 2 dof() columns. Positions are embedded to 1e-6 m.
std::string ChainPlayerHtml(const model::SerialChain& chain, const std::vector<PlayerRun>& runs);

}  // namespace armctl::report
