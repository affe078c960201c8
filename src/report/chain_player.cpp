#include "armctl/report/chain_player.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "armctl/model/chain_dynamics.hpp"
#include "player_common.hpp"

namespace armctl::report {

namespace {

// The points drawn at q: the base's origin, each joint frame's origin, and the arm's end
// (model::TipPoint: the file's last fixed frame, else the last link's centre of mass).
std::vector<double> PointsAt(model::ChainDynamics& dynamics, const Eigen::VectorXd& q) {
  const model::ChainPoses poses = dynamics.ForwardKinematics(q);
  const model::SerialChain& chain = dynamics.chain();
  std::vector<double> out = {0.0, 0.0, 0.0};
  const auto add = [&out](const Eigen::Vector3d& p) {
    for (int i = 0; i < 3; ++i) out.push_back(internal::Rounded(p(i), 1e6));
  };
  for (const Eigen::Vector3d& origin : poses.origin) add(origin);
  add(poses.origin.back() + poses.rotation.back() * model::TipPoint(chain));
  return out;
}

nlohmann::json ChainDataOf(const model::SerialChain& chain, const std::vector<PlayerRun>& runs) {
  model::ChainDynamics dynamics(chain);
  const Eigen::Index n = dynamics.dof();
  nlohmann::json names = nlohmann::json::array();
  for (const model::ChainJoint& j : chain.joints) names.push_back(j.name);
  nlohmann::json data = {{"joints", names}, {"runs", nlohmann::json::array()}};
  double reach = 0.0;
  for (const PlayerRun& r : runs) {
    const sim::SimulationResult& res = *r.result;
    const Eigen::Index stride =
        std::max<Eigen::Index>(1, (res.t.size() + kMaxPlayerFrames - 2) / (kMaxPlayerFrames - 1));
    nlohmann::json run = internal::TimeOf(res.t, stride);
    nlohmann::json points = nlohmann::json::array(), angles = nlohmann::json::array();
    for (const Eigen::Index k : internal::StridedSamples(res.t.size(), stride)) {
      const Eigen::VectorXd q = res.x.row(k).head(n).transpose();
      std::vector<double> p = PointsAt(dynamics, q);
      for (size_t i = 0; i + 2 < p.size(); i += 3) {
        reach = std::max(reach, std::hypot(p[i], p[i + 1], p[i + 2]));
      }
      points.push_back(std::move(p));
      std::vector<double> a(static_cast<size_t>(n));
      for (Eigen::Index i = 0; i < n; ++i) a[static_cast<size_t>(i)] = internal::Rounded(q(i), 1e9);
      angles.push_back(std::move(a));
    }
    run["name"] = r.name;
    run["label"] = r.label;
    run["points"] = std::move(points);
    run["q"] = std::move(angles);
    run["selected"] = r.selected;
    data["runs"].push_back(std::move(run));
  }
  data["reach"] = reach > 0.0 ? reach : 1.0;
  return data;
}

constexpr const char* kChainPlayerScript = R"JS(
(function () {
  'use strict';
  var root = document.getElementById('chain-player');
  var data = JSON.parse(document.getElementById('chain-data').textContent);
  var SVG = 'http://www.w3.org/2000/svg';
  var reach = data.reach;
  var slider = document.getElementById('chain-time');
  var text = document.getElementById('chain-time-text');
  var playButton = document.getElementById('chain-play');
  var speed = document.getElementById('chain-speed');
  var panels = document.getElementById('chain-panels');
  var colours = ['#3366cc', '#cc6633', '#339944', '#9944aa', '#cc9900', '#22aaaa', '#aa3355',
                 '#666666'];
  var view = {azimuth: 0.6, elevation: 0.35};
  var shown = [];
  root.querySelector('.chain-controls').hidden = false;
  root.querySelector('.chain-runs').hidden = false;
  root.querySelector('.chain-views').hidden = false;

  function timeAt(run, k) { return run.t ? run.t[k] : run.t0 + k * run.dt; }
  function count(run) { return run.points.length; }
  // The frame before t and the weight of the next (linear interpolation; held after the end).
  function sampleAt(run, t) {
    var n = count(run), lo = 0, hi = n - 1;
    if (n === 1 || t <= timeAt(run, 0)) return [0, 0];
    if (t >= timeAt(run, n - 1)) return [n - 2, 1];
    while (hi - lo > 1) {
      var mid = (lo + hi) >> 1;
      if (timeAt(run, mid) <= t) lo = mid; else hi = mid;
    }
    return [lo, (t - timeAt(run, lo)) / (timeAt(run, lo + 1) - timeAt(run, lo))];
  }
  function pointsAt(run, t) {
    var s = sampleAt(run, t), a = run.points[s[0]], b = run.points[Math.min(s[0] + 1, count(run) - 1)];
    var out = [];
    for (var i = 0; i < a.length; i++) out.push(a[i] + s[1] * (b[i] - a[i]));
    return out;
  }
  // Orthographic projection: turned about z by the azimuth, the view raised by the elevation
  // (far points higher on the page as it looks down); z up.
  function project(x, y, z) {
    var ca = Math.cos(view.azimuth), sa = Math.sin(view.azimuth);
    var ce = Math.cos(view.elevation), se = Math.sin(view.elevation);
    var u = ca * x - sa * y, depth = sa * x + ca * y;
    return [u, ce * z + se * depth];
  }
  function el(name, attrs, parent) {
    var e = document.createElementNS(SVG, name);
    for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function panelFor(run) {
    var fig = document.createElement('figure');
    fig.className = 'chain-panel';
    fig.setAttribute('data-run', run.name);
    // The arm rises from its base: the view shows more above the floor than below it.
    var r = 1.1 * reach;
    var arm = el('svg', {'class': 'arm', viewBox: (-r) + ' ' + (-1.3 * r) + ' ' + 2 * r + ' ' + 2 * r,
                         width: 260, height: 260}, fig);
    arm.style.cursor = 'grab';
    arm.style.touchAction = 'none';
    var world = el('g', {transform: 'scale(1,-1)'}, arm);
    var floor = el('g', {'class': 'floor'}, world);
    var links = [], joints = [];
    var segments = run.points[0].length / 3 - 1;
    // Segment 0 is the base up to joint 1 (no joint moves it): grey; segment k is moved by
    // joint k and has q_k's colour in the trace.
    for (var i = 0; i < segments; i++) {
      links.push(el('line', {'class': 'link', 'data-link': i + 1,
                             stroke: i === 0 ? '#999999' : colours[(i - 1) % colours.length],
                             'stroke-width': reach / 40, 'stroke-linecap': 'round'}, world));
    }
    for (var j = 0; j <= segments; j++) {
      joints.push(el('circle', {'class': j === 0 ? 'base' : (j === segments ? 'tip' : 'joint'),
                                r: reach / (j === 0 ? 25 : 60), fill: j === 0 ? '#333' : '#fff',
                                stroke: '#333', 'stroke-width': reach / 250}, world));
    }
    var trace = el('svg', {'class': 'trace', viewBox: '0 0 300 200', width: 300, height: 200}, fig);
    var n = count(run), tEnd = timeAt(run, n - 1), t0 = timeAt(run, 0);
    var lo = Infinity, hi = -Infinity, dof = run.q[0].length;
    run.q.forEach(function (q) { q.forEach(function (v) { lo = Math.min(lo, v); hi = Math.max(hi, v); }); });
    if (hi - lo < 1e-9) { lo -= 1; hi += 1; }
    function px(t) { return 30 + 260 * (t - t0) / Math.max(tEnd - t0, 1e-12); }
    function py(q) { return 180 - 170 * (q - lo) / (hi - lo); }
    for (var i2 = 0; i2 < dof; i2++) {
      var pts = [];
      for (var k = 0; k < n; k++) pts.push(px(timeAt(run, k)) + ',' + py(run.q[k][i2]));
      el('polyline', {points: pts.join(' '), fill: 'none', stroke: colours[i2 % colours.length],
                      'stroke-width': 1.2}, trace);
    }
    var legend = el('text', {x: 32, y: 10, 'font-size': 9}, trace);
    legend.textContent = 'q1..q' + dof + ' (the colours of the links they move) from ' + lo.toPrecision(3) + ' to ' +
                         hi.toPrecision(3) + ' rad';
    var axis = el('text', {x: 32, y: 198, 'font-size': 9}, trace);
    axis.textContent = 't from ' + t0 + ' to ' + tEnd.toPrecision(4) + ' s';
    var cursor = el('line', {'class': 'cursor', y1: 15, y2: 185, stroke: '#999'}, trace);
    var cap = document.createElement('figcaption');
    cap.textContent = run.label;
    fig.appendChild(cap);
    panels.appendChild(fig);
    var panel = {run: run, links: links, joints: joints, floor: floor, cursor: cursor, px: px};
    dragToTurn(arm);
    return panel;
  }
  // The floor: a grid on z = 0 of the arm's reach, redrawn with the view.
  function drawFloor(floor) {
    floor.textContent = '';
    var m = reach, steps = 4;
    for (var i = -steps; i <= steps; i++) {
      var c = m * i / steps;
      [[[c, -m], [c, m]], [[-m, c], [m, c]]].forEach(function (seg) {
        var a = project(seg[0][0], seg[0][1], 0), b = project(seg[1][0], seg[1][1], 0);
        el('line', {x1: a[0], y1: a[1], x2: b[0], y2: b[1], stroke: '#e4e4e4',
                    'stroke-width': reach / 300}, floor);
      });
    }
    [[1, 0, 0, '#d33'], [0, 1, 0, '#3a3'], [0, 0, 1, '#33d']].forEach(function (axis) {
      var o = project(0, 0, 0), e = project(0.25 * m * axis[0], 0.25 * m * axis[1], 0.25 * m * axis[2]);
      el('line', {x1: o[0], y1: o[1], x2: e[0], y2: e[1], stroke: axis[3],
                  'stroke-width': reach / 200}, floor);
    });
  }
  function draw(t) {
    shown.forEach(function (p) {
      var pts = pointsAt(p.run, t), screen = [];
      for (var i = 0; i < pts.length; i += 3) screen.push(project(pts[i], pts[i + 1], pts[i + 2]));
      p.links.forEach(function (line, i) {
        line.setAttribute('x1', screen[i][0]); line.setAttribute('y1', screen[i][1]);
        line.setAttribute('x2', screen[i + 1][0]); line.setAttribute('y2', screen[i + 1][1]);
      });
      p.joints.forEach(function (c, i) {
        c.setAttribute('cx', screen[i][0]); c.setAttribute('cy', screen[i][1]);
        c.setAttribute('data-x', pts[3 * i]); c.setAttribute('data-y', pts[3 * i + 1]);
        c.setAttribute('data-z', pts[3 * i + 2]);
      });
      var n = count(p.run), x = p.px(Math.min(t, timeAt(p.run, n - 1)));
      p.cursor.setAttribute('x1', x); p.cursor.setAttribute('x2', x);
    });
    text.textContent = 't = ' + t.toFixed(3) + ' s';
  }
  function redrawView() {
    shown.forEach(function (p) { drawFloor(p.floor); });
    draw(+slider.value);
  }
  function dragToTurn(svg) {
    var from = null;
    svg.addEventListener('pointerdown', function (e) {
      from = [e.clientX, e.clientY, view.azimuth, view.elevation];
      svg.setPointerCapture(e.pointerId);
    });
    svg.addEventListener('pointermove', function (e) {
      if (!from) return;
      view.azimuth = from[2] - (e.clientX - from[0]) / 100;
      view.elevation = Math.max(-1.5, Math.min(1.5, from[3] + (e.clientY - from[1]) / 100));
      redrawView();
    });
    ['pointerup', 'pointercancel', 'lostpointercapture'].forEach(function (type) {
      svg.addEventListener(type, function () { from = null; });
    });
  }
  root.querySelectorAll('.chain-views button').forEach(function (b) {
    b.addEventListener('click', function () {
      view.azimuth = +b.getAttribute('data-azimuth');
      view.elevation = +b.getAttribute('data-elevation');
      redrawView();
    });
  });
  function rebuild() {
    panels.textContent = '';
    shown = [];
    var tMax = 0;
    root.querySelectorAll('.chain-runs input').forEach(function (box) {
      if (!box.checked) return;
      var run = data.runs[+box.value];
      shown.push(panelFor(run));
      tMax = Math.max(tMax, timeAt(run, count(run) - 1));
    });
    slider.max = tMax;
    redrawView();
  }
  var list = root.querySelector('.chain-runs div');
)JS";

}  // namespace

std::string ChainPlayerHtml(const model::SerialChain& chain, const std::vector<PlayerRun>& runs) {
  return fmt::format(
      "<div id=\"chain-player\">\n"
      "<noscript><p>The animation needs JavaScript; every run's states are in the figures and "
      "in runs/NAME.csv beside this page.</p></noscript>\n"
      "{}"
      "<div class=\"chain-views\" hidden>view: "
      "<button type=\"button\" data-azimuth=\"0.6\" data-elevation=\"0.35\">oblique</button> "
      "<button type=\"button\" data-azimuth=\"0\" data-elevation=\"0\">front (x right, z up)"
      "</button> "
      "<button type=\"button\" data-azimuth=\"-1.5707963\" data-elevation=\"0\">side (y right)"
      "</button> "
      "<button type=\"button\" data-azimuth=\"0\" data-elevation=\"1.5707963\">top</button> "
      "(or drag an arm to turn it)</div>\n"
      "<details class=\"chain-runs\" hidden><summary>runs shown ({} available)</summary>"
      "<div style=\"columns:3\"></div></details>\n"
      "<div id=\"chain-panels\" style=\"display:flex;flex-wrap:wrap;gap:8px\"></div>\n"
      "<script type=\"application/json\" id=\"chain-data\">{}</script>\n"
      "<script>{}{}</script>\n</div>",
      internal::PlayerControlsHtml("chain"), runs.size(),
      internal::ScriptSafe(ChainDataOf(chain, runs).dump()), kChainPlayerScript,
      internal::PlayerControlsScript());
}

}  // namespace armctl::report
