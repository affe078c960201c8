#include "armctl/report/arm_player.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "armctl/report/document.hpp"
#include "player_common.hpp"

namespace armctl::report {

namespace {

nlohmann::json DataOf(const model::ArmParameters& arm, const std::vector<PlayerRun>& runs) {
  nlohmann::json data = {{"l1", arm.l1}, {"l2", arm.l2}, {"runs", nlohmann::json::array()}};
  for (const PlayerRun& r : runs) {
    const sim::SimulationResult& res = *r.result;
    std::vector<double> q1, q2;
    for (Eigen::Index k = 0; k < res.t.size(); ++k) {
      q1.push_back(internal::Rounded(res.x(k, 0), 1e9));
      q2.push_back(internal::Rounded(res.x(k, 1), 1e9));
    }
    nlohmann::json run = internal::TimeOf(res.t);
    run["name"] = r.name;
    run["label"] = r.label;
    run["q1"] = q1;
    run["q2"] = q2;
    run["selected"] = r.selected;
    data["runs"].push_back(std::move(run));
  }
  return data;
}

constexpr const char* kPlayerScript = R"JS(
(function () {
  'use strict';
  var root = document.getElementById('arm-player');
  var data = JSON.parse(document.getElementById('arm-data').textContent);
  var SVG = 'http://www.w3.org/2000/svg';
  var reach = data.l1 + data.l2;
  var slider = document.getElementById('arm-time');
  var text = document.getElementById('arm-time-text');
  var playButton = document.getElementById('arm-play');
  var speed = document.getElementById('arm-speed');
  var panels = document.getElementById('arm-panels');
  var shown = [];
  root.querySelector('.arm-controls').hidden = false;
  root.querySelector('.arm-runs').hidden = false;

  function timeAt(run, k) { return run.t ? run.t[k] : run.t0 + k * run.dt; }
  function count(run) { return run.q1.length; }
  // The angles at time t: linear interpolation between the output samples (held after the end).
  function anglesAt(run, t) {
    var n = count(run), lo = 0, hi = n - 1;
    if (t <= timeAt(run, 0)) return [run.q1[0], run.q2[0]];
    if (t >= timeAt(run, n - 1)) return [run.q1[n - 1], run.q2[n - 1]];
    if (!run.t) {
      lo = Math.min(n - 2, Math.floor((t - run.t0) / run.dt));
      while (lo > 0 && timeAt(run, lo) > t) lo--;
      while (lo < n - 2 && timeAt(run, lo + 1) <= t) lo++;
    } else {
      while (hi - lo > 1) {
        var mid = (lo + hi) >> 1;
        if (run.t[mid] <= t) lo = mid; else hi = mid;
      }
    }
    var t0 = timeAt(run, lo), t1 = timeAt(run, lo + 1), w = (t - t0) / (t1 - t0);
    return [run.q1[lo] + w * (run.q1[lo + 1] - run.q1[lo]),
            run.q2[lo] + w * (run.q2[lo + 1] - run.q2[lo])];
  }
  function el(name, attrs, parent) {
    var e = document.createElementNS(SVG, name);
    for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  // One panel: the arm (world coordinates, y up, via a flipped group) and the trace of q1, q2.
  function panelFor(run) {
    var fig = document.createElement('figure');
    fig.className = 'arm-panel';
    fig.setAttribute('data-run', run.name);
    var r = 1.1 * reach;
    var arm = el('svg', {'class': 'arm', viewBox: (-r) + ' ' + (-r) + ' ' + 2 * r + ' ' + 2 * r,
                         width: 220, height: 220}, fig);
    var world = el('g', {transform: 'scale(1,-1)'}, arm);
    el('circle', {cx: 0, cy: 0, r: reach, fill: 'none', stroke: '#eee',
                  'stroke-width': reach / 100}, world);
    el('line', {x1: -r, y1: 0, x2: r, y2: 0, stroke: '#ddd', 'stroke-width': reach / 150}, world);
    var link1 = el('line', {'class': 'link1', stroke: '#3366cc', 'stroke-width': reach / 25,
                            'stroke-linecap': 'round'}, world);
    var link2 = el('line', {'class': 'link2', stroke: '#cc6633', 'stroke-width': reach / 35,
                            'stroke-linecap': 'round'}, world);
    el('circle', {cx: 0, cy: 0, r: reach / 30, fill: '#333'}, world);
    var trace = el('svg', {'class': 'trace', viewBox: '0 0 300 200', width: 300, height: 200}, fig);
    var n = count(run), tEnd = timeAt(run, n - 1), t0 = timeAt(run, 0);
    var lo = Infinity, hi = -Infinity;
    for (var k = 0; k < n; k++) {
      lo = Math.min(lo, run.q1[k], run.q2[k]);
      hi = Math.max(hi, run.q1[k], run.q2[k]);
    }
    if (hi - lo < 1e-9) { lo -= 1; hi += 1; }
    function px(t) { return 30 + 260 * (t - t0) / (tEnd - t0); }
    function py(q) { return 180 - 170 * (q - lo) / (hi - lo); }
    el('line', {x1: 30, y1: py(0), x2: 290, y2: py(0), stroke: '#ccc'}, trace);
    var step = Math.max(1, Math.floor(n / 600));
    [['q1', '#3366cc'], ['q2', '#cc6633']].forEach(function (c) {
      var pts = [];
      for (var k = 0; k < n; k += step) pts.push(px(timeAt(run, k)) + ',' + py(run[c[0]][k]));
      pts.push(px(tEnd) + ',' + py(run[c[0]][n - 1]));
      el('polyline', {points: pts.join(' '), fill: 'none', stroke: c[1], 'stroke-width': 1.5},
         trace);
    });
    var legend = el('text', {x: 32, y: 10, 'font-size': 9}, trace);
    legend.textContent = 'q1 (blue), q2 (orange) from ' + lo.toPrecision(3) + ' to ' +
                         hi.toPrecision(3) + ' rad';
    var axis = el('text', {x: 32, y: 198, 'font-size': 9}, trace);
    axis.textContent = 't from ' + t0 + ' to ' + tEnd.toPrecision(4) + ' s; grey: q = 0';
    var cursor = el('line', {'class': 'cursor', y1: 15, y2: 185, stroke: '#999'}, trace);
    var cap = document.createElement('figcaption');
    cap.textContent = run.label;
    fig.appendChild(cap);
    panels.appendChild(fig);
    return {run: run, link1: link1, link2: link2, cursor: cursor, px: px};
  }
  function draw(t) {
    shown.forEach(function (p) {
      var q = anglesAt(p.run, t), a = q[0], b = q[0] + q[1];
      var x1 = -data.l1 * Math.sin(a), y1 = data.l1 * Math.cos(a);
      var x2 = x1 - data.l2 * Math.sin(b), y2 = y1 + data.l2 * Math.cos(b);
      p.link1.setAttribute('x1', 0); p.link1.setAttribute('y1', 0);
      p.link1.setAttribute('x2', x1); p.link1.setAttribute('y2', y1);
      p.link2.setAttribute('x1', x1); p.link2.setAttribute('y1', y1);
      p.link2.setAttribute('x2', x2); p.link2.setAttribute('y2', y2);
      var n = count(p.run), x = p.px(Math.min(t, timeAt(p.run, n - 1)));
      p.cursor.setAttribute('x1', x); p.cursor.setAttribute('x2', x);
    });
    text.textContent = 't = ' + t.toFixed(3) + ' s';
  }
  function rebuild() {
    panels.textContent = '';
    shown = [];
    var tMax = 0;
    root.querySelectorAll('.arm-runs input').forEach(function (box) {
      if (!box.checked) return;
      var run = data.runs[+box.value];
      shown.push(panelFor(run));
      tMax = Math.max(tMax, timeAt(run, count(run) - 1));
    });
    slider.max = tMax;
    draw(+slider.value);
  }
  var list = root.querySelector('.arm-runs div');
)JS";

}  // namespace

std::string ArmPlayerHtml(const model::ArmParameters& arm, const std::vector<PlayerRun>& runs) {
  return fmt::format(
      "<div id=\"arm-player\">\n"
      "<noscript><p>The animation needs JavaScript; every run's states are in the figures and "
      "in runs/NAME.csv beside this page.</p></noscript>\n"
      "{}"
      "<details class=\"arm-runs\" hidden><summary>runs shown ({} available)</summary>"
      "<div style=\"columns:3\"></div></details>\n"
      "<div id=\"arm-panels\" style=\"display:flex;flex-wrap:wrap;gap:8px\"></div>\n"
      "<script type=\"application/json\" id=\"arm-data\">{}</script>\n"
      "<script>{}{}</script>\n</div>",
      internal::PlayerControlsHtml("arm"), runs.size(),
      internal::ScriptSafe(DataOf(arm, runs).dump()), kPlayerScript,
      internal::PlayerControlsScript());
}

}  // namespace armctl::report
