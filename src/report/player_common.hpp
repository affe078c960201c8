#pragma once

// What the report's two arm players share (report/arm_player.hpp, report/chain_player.hpp):
// the embedded time grid, JSON safe inside a script element, and the time controls.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

namespace armctl::report::internal {

/// x rounded to a multiple of 1 / `scale` (1e9: to 1e-9 rad; 1e6: to 1e-6 m).
double Rounded(double x, double scale);

/// The samples t(0), t(stride), ..., and the last, as {t0, dt, n} when they are uniform (the
/// simulator's output grid with the last one on it), else as the list {t: [...]}.
nlohmann::json TimeOf(const Eigen::VectorXd& t, Eigen::Index stride = 1);

/// The indices TimeOf keeps: 0, stride, 2 stride, ..., and the last.
std::vector<Eigen::Index> StridedSamples(Eigen::Index count, Eigen::Index stride);

/// JSON inside <script type="application/json">: "</" would end the element, so '<' is written
/// as \u003c (the same string to a JSON parser).
std::string ScriptSafe(const std::string& json);

/// The play button, speed selector, time slider and time text, hidden until the script shows
/// them, with ids PREFIX-play, PREFIX-speed, PREFIX-time and PREFIX-time-text.
std::string PlayerControlsHtml(const std::string& prefix);

/// The end of both players' scripts: the run list's check boxes (in the element `list`, one
/// per data.runs entry, each calling rebuild() when changed), play/pause at `speed` driving
/// `slider` and draw(t), the slider's input, the first rebuild(), and the closing of the
/// script's function. The script before it defines data, list, slider, speed, playButton,
/// draw and rebuild.
const char* PlayerControlsScript();

}  // namespace armctl::report::internal
