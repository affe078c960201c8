#include "player_common.hpp"

#include <fmt/format.h>

#include <cmath>

namespace armctl::report::internal {

double Rounded(double x, double scale) { return std::round(x * scale) / scale; }

std::vector<Eigen::Index> StridedSamples(Eigen::Index count, Eigen::Index stride) {
  std::vector<Eigen::Index> kept;
  for (Eigen::Index k = 0; k < count; k += stride) kept.push_back(k);
  if (count > 0 && kept.back() != count - 1) kept.push_back(count - 1);
  return kept;
}

nlohmann::json TimeOf(const Eigen::VectorXd& t, Eigen::Index stride) {
  const std::vector<Eigen::Index> kept = StridedSamples(t.size(), stride);
  const size_t n = kept.size();
  const double t0 = t(kept.front()), t_end = t(kept.back());
  const double dt = n > 1 ? (t_end - t0) / static_cast<double>(n - 1) : 0.0;
  bool uniform = dt > 0.0;
  for (size_t k = 0; uniform && k < n; ++k) {
    uniform = std::abs(t(kept[k]) - (t0 + static_cast<double>(k) * dt)) <= 1e-9 * std::abs(t_end);
  }
  if (uniform) return {{"t0", t0}, {"dt", dt}, {"n", n}};
  std::vector<double> samples;
  samples.reserve(kept.size());
  for (const Eigen::Index k : kept) samples.push_back(t(k));
  return {{"t", samples}};
}

std::string ScriptSafe(const std::string& json) {
  std::string out;
  for (const char c : json) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

const char* PlayerControlsScript() {
  return R"JS(  data.runs.forEach(function (run, i) {
    var label = document.createElement('label');
    var box = document.createElement('input');
    box.type = 'checkbox';
    box.value = i;
    box.checked = run.selected;
    box.addEventListener('change', rebuild);
    label.appendChild(box);
    label.style.display = 'block';
    label.title = run.label;
    label.appendChild(document.createTextNode(' ' + run.name));
    list.appendChild(label);
  });
  var playing = false, last = null;
  function frame(now) {
    if (!playing) return;
    if (last !== null) {
      var t = Math.min(+slider.max, +slider.value + (now - last) / 1000 * +speed.value);
      slider.value = t;
      draw(t);
      if (t >= +slider.max) setPlaying(false);
    }
    last = now;
    if (playing) requestAnimationFrame(frame);
  }
  function setPlaying(on) {
    playing = on;
    last = null;
    playButton.textContent = on ? 'pause' : 'play';
    if (on) {
      if (+slider.value >= +slider.max) slider.value = 0;
      requestAnimationFrame(frame);
    }
  }
  playButton.addEventListener('click', function () { setPlaying(!playing); });
  slider.addEventListener('input', function () { draw(+slider.value); });
  rebuild();
})();
)JS";
}

std::string PlayerControlsHtml(const std::string& prefix) {
  return fmt::format(
      "<div class=\"{0}-controls\" hidden><button id=\"{0}-play\" type=\"button\">play</button> "
      "<label>speed <select id=\"{0}-speed\"><option value=\"0.1\">0.1x</option>"
      "<option value=\"0.25\">0.25x</option><option value=\"0.5\">0.5x</option>"
      "<option value=\"1\" selected>1x</option><option value=\"2\">2x</option>"
      "<option value=\"4\">4x</option></select></label> "
      "<input id=\"{0}-time\" type=\"range\" min=\"0\" max=\"1\" step=\"any\" value=\"0\" "
      "aria-label=\"time\" style=\"width:50%\"> <output id=\"{0}-time-text\"></output></div>\n",
      prefix);
}

}  // namespace armctl::report::internal
