#include "armctl/report/figures.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "armctl/io/output_folder.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/model/base_parameters.hpp"

extern char** environ;

namespace armctl::report {

namespace {

namespace fs = std::filesystem;

constexpr const char* kSize = "size 900,600";
constexpr const char* kFont = "font 'Sans,11'";

// The common head of every script: nothing inherited from an earlier script in a batch.
std::string Head(const std::string& name, const std::string& data_file,
                 const std::vector<std::string>& title, const std::string& xlabel,
                 const std::string& ylabel) {
  // Lines joined by gnuplot's string concatenation: 'a'."\n".'b'.
  std::string t;
  for (size_t i = 0; i < title.size(); ++i) {
    if (i > 0) t.append(".\"\\n\".");
    t.append(GnuplotString(title[i]));
  }
  return fmt::format(
      "# Draws {0}.png and {0}.svg from {1}; run `gnuplot {0}.gp` in this folder to redraw.\n"
      "reset session\n"
      "set encoding utf8\n"
      "set terminal pngcairo {2} noenhanced {3}\n"
      "set output '{0}.png'\n"
      "set title {4}\n"
      "set xlabel {5}\n"
      "set ylabel {6}\n"
      "set grid\n"
      "set key top right\n",
      name, data_file, kSize, kFont, t, GnuplotString(xlabel), GnuplotString(ylabel));
}

std::string Tail(const std::string& name) {
  return fmt::format(
      "set terminal svg {} noenhanced {}\nset output '{}.svg'\nreplot\nunset output\n", kSize,
      kFont, name);
}

// The axes of a plot over a run's time: the run's span, y from the data with 5% padding.
std::string TimeAxes(double t_end) {
  return fmt::format(
      "set xrange [0:{}]\nset autoscale y\nset offsets 0, 0, graph 0.05, graph 0.05\n", t_end);
}

// The symmetric logarithm y = sgn(x) log10(1 + |x|) and its inverse.
double SymLog(double x) { return std::copysign(std::log10(1.0 + std::abs(x)), x); }
double SymExp(double y) { return std::copysign(std::pow(10.0, std::abs(y)) - 1.0, y); }

// [lo, hi] widened by `fraction` of its span on each side (by 1 when it is a point).
std::pair<double, double> Padded(double lo, double hi, double fraction) {
  const double span = hi > lo ? hi - lo : std::max(1.0, std::abs(lo));
  return {lo - fraction * span, hi + fraction * span};
}

}  // namespace

std::string StateText(const Eigen::VectorXd& x) {
  std::vector<std::string> entries;
  for (Eigen::Index i = 0; i < x.size(); ++i) entries.push_back(fmt::format("{:.4g}", x(i)));
  return fmt::format("[{}]", fmt::join(entries, ", "));
}

namespace {

// The plot clauses of `columns` curves of one data file, the first from column `first`:
// "'FILE' u 1:2 w l lw 2 t 'TITLE1', '' u 1:3 ...", each title from its index (1-based).
template <typename Title>
std::string Curves(const std::string& file, int first, int columns, Title title) {
  std::vector<std::string> clauses;
  clauses.reserve(static_cast<size_t>(columns));
  for (int i = 0; i < columns; ++i) {
    clauses.push_back(fmt::format("{} u 1:{} w l lw 2 t {}", i == 0 ? "'" + file + "'" : "''",
                                  first + i, GnuplotString(title(i + 1))));
  }
  return "plot " + fmt::format("{}", fmt::join(clauses, ", ")) + "\n";
}

}  // namespace

std::string GnuplotString(std::string_view text) {
  std::string out = "'";
  for (const char c : text) {
    if (c == '\'') {
      out += "''";
    } else if (c == '`' || c == '@' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      out += '?';
    } else {
      out += c;
    }
  }
  return out + "'";
}

Figure StateFigure(const scenario::SimulationSpec& spec, const sim::SimulationResult& r,
                   const std::string& caption, const std::string& label,
                   std::optional<double> left_box_time) {
  Figure f;
  f.name = spec.name;
  f.caption = caption;
  f.data_file = spec.name + ".dat";
  const Eigen::Index n = r.u.cols();
  if (n == 2) {
    f.data = "# t q1 q2 dq1 dq2 u1 u2  (s, rad, rad, rad/s, rad/s, N m, N m)\n";
  } else {
    f.data = fmt::format("# t q1..q{0} dq1..dq{0} u1..u{0}  (s, rad, rad/s, N m)\n", n);
  }
  // A run that follows a reference: its desired angles after the torques, drawn dashed in
  // their joint's colour.
  const bool reference = r.reference.rows() == r.t.size() && r.reference.cols() == n;
  if (reference) {
    f.data.pop_back();
    f.data += fmt::format("; then the reference q1_d..q{}_d (rad)\n", n);
  }
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    fmt::format_to(std::back_inserter(f.data), "{}", r.t(k));
    for (Eigen::Index i = 0; i < 2 * n; ++i)
      fmt::format_to(std::back_inserter(f.data), " {}", r.x(k, i));
    for (Eigen::Index i = 0; i < n; ++i)
      fmt::format_to(std::back_inserter(f.data), " {}", r.u(k, i));
    if (reference) {
      for (Eigen::Index i = 0; i < n; ++i)
        fmt::format_to(std::back_inserter(f.data), " {}", r.reference(k, i));
    }
    f.data += '\n';
  }
  // What disturbs the run, in its subtitle.
  std::string events;
  for (const sim::JointDisturbance& d : spec.disturbances) {
    events +=
        std::isfinite(d.duration)
            ? fmt::format(", {:g} N m on joint {} at {:g}-{:g} s", d.torque, d.joint + 1, d.start,
                          d.start + d.duration)
            : fmt::format(", {:g} N m on joint {} from {:g} s", d.torque, d.joint + 1, d.start);
  }
  if (spec.payload) {
    events += fmt::format(", {:g} kg payload from {:g} s", spec.payload->mass, spec.payload->start);
  }
  f.script =
      Head(f.name, f.data_file,
           {fmt::format("{}: initial state {}", spec.name, StateText(spec.x0)), label + events},
           "time [s]", n == 2 ? "angle [rad], angular velocity [rad/s]" : "angle [rad]");
  if (n != 2) f.script += "set key outside right top\n";
  f.script += TimeAxes(spec.options.t_end);
  if (left_box_time) {
    f.script += fmt::format(
        "set arrow 1 from {0}, graph 0 to {0}, graph 1 nohead dashtype 2 lw 2 lc rgb 'red'\n"
        "set label 1 {1} at {0}, graph 0.95 offset 0.5, 0 textcolor rgb 'red'\n",
        *left_box_time,
        GnuplotString(fmt::format("leaves the TS model's box at t = {:.3g} s", *left_box_time)));
  }
  if (n == 2) {
    f.script += fmt::format(
        "plot '{0}' u 1:2 w l lw 2 t 'q1 [rad]', '' u 1:3 w l lw 2 t 'q2 [rad]', "
        "'' u 1:4 w l lw 2 t 'dq1/dt [rad/s]', '' u 1:5 w l lw 2 t 'dq2/dt [rad/s]'\n",
        f.data_file);
  } else {
    // An arm of n joints: the angles (its velocities are in the data and the run's CSV).
    f.script += Curves(f.data_file, 2, static_cast<int>(n),
                       [](int i) { return fmt::format("q{} [rad]", i); });
  }
  if (reference) {
    f.script.pop_back();  // the plot line's newline: the reference's curves join it
    for (Eigen::Index i = 0; i < n; ++i) {
      fmt::format_to(std::back_inserter(f.script),
                     ", '' u 1:{} w l lw 1.5 dt 2 lt {} t 'q{}_d [rad]'", 3 * n + 2 + i, i + 1,
                     i + 1);
    }
    f.script += '\n';
  }
  f.script += Tail(f.name);
  return f;
}

Figure TorqueFigure(const scenario::SimulationSpec& spec, const std::string& label) {
  Figure f;
  f.name = spec.name + "_torque";
  f.caption = "Control torques of " + spec.name;
  f.data_file = spec.name + ".dat";
  f.script = Head(f.name, f.data_file, {fmt::format("Control torques, {}", spec.name), label},
                  "time [s]", "torque [N m]");
  if (spec.x0.size() != 4) f.script += "set key outside right top\n";
  f.script += TimeAxes(spec.options.t_end);
  const int n = static_cast<int>(spec.x0.size() / 2);
  if (n == 2) {
    f.script += fmt::format(
        "plot '{}' u 1:6 w l lw 2 t 'tau1 [N m]', '' u 1:7 w l lw 2 t 'tau2 [N m]'\n", f.data_file);
  } else {
    f.script +=
        Curves(f.data_file, 2 + 2 * n, n, [](int i) { return fmt::format("tau{} [N m]", i); });
  }
  f.script += Tail(f.name);
  return f;
}

Figure ErrorFigure(const scenario::SimulationSpec& spec, const sim::SimulationResult& r) {
  Figure f;
  f.name = spec.name + "_error";
  f.caption = "Estimation error of " + spec.name;
  f.data_file = f.name + ".dat";
  const Eigen::Index states = r.x.cols();
  f.data = states == 4 ? "# t e1 e2 e3 e4  (x - xhat: rad, rad, rad/s, rad/s)\n"
                       : fmt::format("# t e1..e{}  (x - xhat: rad, then rad/s)\n", states);
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    fmt::format_to(std::back_inserter(f.data), "{}", r.t(k));
    for (Eigen::Index i = 0; i < states; ++i) {
      fmt::format_to(std::back_inserter(f.data), " {}", r.x(k, i) - r.xhat(k, i));
    }
    f.data += '\n';
  }
  f.script = Head(f.name, f.data_file, {fmt::format("Estimation error x - xhat, {}", spec.name)},
                  "time [s]", states == 4 ? "error [rad], [rad/s]" : "error [rad]");
  f.script += TimeAxes(spec.options.t_end);
  if (states == 4) {
    f.script += fmt::format(
        "plot '{}' u 1:2 w l lw 2 t 'q1 - qh1 [rad]', '' u 1:3 w l lw 2 t 'q2 - qh2 [rad]', "
        "'' u 1:4 w l lw 2 t 'dq1 - dqh1 [rad/s]', '' u 1:5 w l lw 2 t 'dq2 - dqh2 [rad/s]'\n",
        f.data_file);
  } else {
    // An arm of n joints: the angles' errors (the velocities' are in the data).
    f.script += Curves(f.data_file, 2, static_cast<int>(states / 2),
                       [](int i) { return fmt::format("q{0} - qh{0} [rad]", i); });
  }
  f.script += Tail(f.name);
  return f;
}

std::optional<Figure> PoleMap(const std::vector<study::ControllerDesign>& designs) {
  Figure f;
  f.name = "poles";
  f.caption = "Closed-loop poles of the linear designs (symmetric-log real axis)";
  f.data_file = "poles.dat";
  f.data = "# Re(s) [1/s] Im(s) [rad/s], one block per design\n";
  std::vector<std::string> names;
  double re_lo = std::numeric_limits<double>::infinity(), re_hi = -re_lo;
  double im_lo = re_lo, im_hi = re_hi;
  for (const auto& d : designs) {
    if (!d.ok() || d.closed_loop_poles() == nullptr || d.closed_loop_poles()->size() == 0) continue;
    if (!names.empty()) f.data += "\n\n";
    f.data += fmt::format("# {}\n", d.name);
    for (Eigen::Index i = 0; i < d.closed_loop_poles()->size(); ++i) {
      const std::complex<double> p = (*d.closed_loop_poles())(i);
      // A discrete design's pole z is drawn as its continuous equivalent ln(z) / T (z = 0, a
      // deadbeat pole, has none and is left out).
      const std::complex<double> z = d.sample_time ? std::log(p) / *d.sample_time : p;
      if (!std::isfinite(z.real()) || !std::isfinite(z.imag())) continue;
      f.data += fmt::format("{} {}\n", z.real(), z.imag());
      re_lo = std::min(re_lo, z.real());
      re_hi = std::max(re_hi, z.real());
      im_lo = std::min(im_lo, z.imag());
      im_hi = std::max(im_hi, z.imag());
    }
    names.push_back(
        d.sample_time ? fmt::format("{} (discrete, T = {:g} s: ln(z) / T)", d.name, *d.sample_time)
                      : d.name);
  }
  if (names.empty() || !std::isfinite(re_lo)) return std::nullopt;
  // The real axis in symmetric-log coordinates, padded there, with a tic at every decade.
  const auto [x_lo, x_hi] = Padded(SymLog(re_lo), SymLog(re_hi), 0.05);
  const auto [y_lo, y_hi] = Padded(im_lo, im_hi, 0.08);
  std::string tics;
  for (int e = 0; e <= static_cast<int>(std::ceil(std::max(std::abs(x_lo), std::abs(x_hi)))); ++e) {
    for (const double v : {-std::pow(10.0, e), e == 0 ? 0.0 : std::pow(10.0, e)}) {
      if (SymLog(v) < x_lo || SymLog(v) > x_hi) continue;
      tics += fmt::format("{}'{:g}' {}", tics.empty() ? "" : ", ", v, v);
    }
  }
  f.script = Head(f.name, f.data_file, {"Closed-loop poles of the linear designs"},
                  "Re(s) [1/s] (symmetric log: sgn(x) log10(1 + |x|))", "Im(s) [rad/s]");
  f.script += fmt::format(
      "set nonlinear x via sgn(x)*log10(1+abs(x)) inverse sgn(x)*(10**abs(x)-1)\n"
      "set xrange [{}:{}]\nset yrange [{}:{}]\nset xtics ({})\n"
      "set arrow 1 from 0, graph 0 to 0, graph 1 nohead dashtype 2 lc rgb 'gray40'\n",
      SymExp(x_lo), SymExp(x_hi), y_lo, y_hi, tics);
  std::string plot = "plot ";
  for (size_t i = 0; i < names.size(); ++i) {
    plot += fmt::format("{}'{}' index {} w p pt {} ps 1.6 t {}", i ? ", " : "", f.data_file, i,
                        5 + 2 * static_cast<int>(i % 6), GnuplotString(names[i]));
  }
  f.script += plot + "\n" + Tail(f.name);
  return f;
}

namespace {

// One sample-period figure: a block per simulation of (T, value) for the runs `value` has a
// number for, drawn on a log T axis.
template <typename Value>
std::optional<Figure> SamplePeriodFigure(const std::vector<study::PeriodStudy>& studies,
                                         const std::vector<study::SamplingEntry>& sampling,
                                         const std::string& name, const std::string& what,
                                         const std::string& ylabel, bool log_y,
                                         const Value& value) {
  Figure f;
  f.name = name;
  f.data_file = name + ".dat";
  f.data = fmt::format(
      "# T [s] {}, one block per simulation (periods at which the run settles only)\n", ylabel);
  std::vector<std::string> names;
  double t_lo = std::numeric_limits<double>::infinity(), t_hi = 0.0;
  for (const auto& st : studies) {
    // The strategy's T*, when its analysis made one (a PDC's certified one included).
    std::optional<double> t_star;
    bool unstable_everywhere = false;
    for (const auto& e : sampling) {
      if (e.name != st.strategy || !e.analysis) continue;
      t_star = e.analysis->max_stable_sample_time;
      unstable_everywhere = !t_star;
    }
    if (unstable_everywhere) continue;  // no period it is stable at
    std::string block;
    for (const auto& run : st.sampled) {
      const std::optional<double> v = value(run);
      // A period above T*, or at which the run does not settle, is not a value.
      if (run.status != study::RunStatus::kOk || !run.settling_time || !v || !run.sample_time ||
          (t_star && *run.sample_time > *t_star)) {
        continue;
      }
      block += fmt::format("{} {}\n", *run.sample_time, *v);
      t_lo = std::min(t_lo, *run.sample_time);
      t_hi = std::max(t_hi, *run.sample_time);
    }
    if (block.empty()) continue;
    f.data += fmt::format("{}# {}\n{}", names.empty() ? "" : "\n\n", st.simulation, block);
    names.push_back(fmt::format("{} ({})", st.strategy, st.simulation));
  }
  if (names.empty()) return std::nullopt;
  f.caption = fmt::format(
      "{} against the sample period: each distinct run on its plant (MuJoCo's on the analytic "
      "model) under an ideal digital controller (ZOH, no delay or sensor error), labelled by "
      "strategy (and the simulation it is run as); a period above the strategy's T* (unstable; "
      "for a PDC, not certified) or at which the run does not settle is not drawn; continuous "
      "values in the table",
      what);
  f.script = Head(f.name, f.data_file, {what + " against the sample period"}, "sample period T [s]",
                  ylabel);
  f.script += fmt::format(
      "set key outside right top\nset logscale x{}\nset xrange [{}:{}]\nset autoscale y\n"
      "set offsets 0, 0, graph 0.05, graph 0.05\n",
      log_y ? "y" : "", t_lo / 1.5, t_hi * 1.5);
  std::string plot = "plot ";
  for (size_t i = 0; i < names.size(); ++i) {
    plot += fmt::format("{}'{}' index {} u 1:2 w lp pt {} ps 1.2 t {}", i ? ", " : "", f.data_file,
                        i, 5 + 2 * static_cast<int>(i % 6), GnuplotString(names[i]));
  }
  f.script += plot + "\n" + Tail(f.name);
  return f;
}

}  // namespace

std::optional<Figure> SamplePeriodSettling(const std::vector<study::PeriodStudy>& studies,
                                           const std::vector<study::SamplingEntry>& sampling) {
  return SamplePeriodFigure(studies, sampling, "sampling_settling",
                            "Settling time of the joint positions", "position settling time [s]",
                            false, [](const study::PeriodRun& r) { return r.settling_time; });
}

std::optional<Figure> SamplePeriodTorque(const std::vector<study::PeriodStudy>& studies,
                                         const std::vector<study::SamplingEntry>& sampling) {
  return SamplePeriodFigure(studies, sampling, "sampling_torque", "Peak torque",
                            "peak |u| [N m] (log scale)", true, [](const study::PeriodRun& r) {
                              return r.peak_torque > 0.0 ? std::optional<double>(r.peak_torque)
                                                         : std::nullopt;
                            });
}

std::optional<Figure> SweepHeatmap(const study::SweepResult& sweep) {
  if (sweep.observer_decays.empty() || sweep.controller_decays.empty()) return std::nullopt;
  Figure f;
  f.name = "sweep";
  f.caption = "The sweep over (alpha_cl, alpha_obs): integral of ||x|| dt (blank: no finished run)";
  f.data_file = "sweep.dat";
  f.data = "# alpha_cl [1/s] alpha_obs [1/s] integral ||x|| dt\n";
  bool any = false;
  for (const auto& run : sweep.runs) {
    if (run.observer < 0) continue;
    const bool ok = run.status == study::RunStatus::kOk;
    any = any || ok;
    f.data +=
        fmt::format("{} {} {}\n", sweep.controller_decays[static_cast<size_t>(run.controller)],
                    sweep.observer_decays[static_cast<size_t>(run.observer)],
                    ok ? fmt::format("{}", run.iae_norm) : "NaN");
    if (run.observer + 1 == static_cast<int>(sweep.observer_decays.size())) f.data += "\n";
  }
  if (!any) return std::nullopt;
  // The image's cells are centred on the grid: the axes span it with half a cell each side.
  const auto span = [](const std::vector<double>& v) {
    const double half = v.size() > 1 ? 0.5 * (v[1] - v[0]) : 0.5;
    return std::pair<double, double>(v.front() - half, v.back() + half);
  };
  const auto [x_lo, x_hi] = span(sweep.controller_decays);
  const auto [y_lo, y_hi] = span(sweep.observer_decays);
  f.script = Head(f.name, f.data_file, {"Decay-rate sweep: integral of ||x|| dt over the run"},
                  "alpha_cl [1/s]", "alpha_obs [1/s]");
  f.script += fmt::format(
      "set xrange [{}:{}]\nset yrange [{}:{}]\nset cblabel 'integral of ||x|| dt [rad s, rad]'\n"
      "set palette rgbformulae 33,13,10\n"
      "plot '{}' u 1:2:3 with image notitle\n",
      x_lo, x_hi, y_lo, y_hi, f.data_file);
  f.script += Tail(f.name);
  return f;
}

std::optional<Figure> MujocoDifference(const std::vector<study::ValidationEntry>& validation) {
  Figure f;
  f.name = "mujoco_diff";
  f.caption =
      "MuJoCo minus model under the same sampled controller: largest position difference per run "
      "(log axis; a difference below 1e-16 rad is drawn at 1e-16)";
  f.data_file = "mujoco_diff.dat";
  f.data = "# index run max|q1 diff| max|q2 diff| [rad]\n";
  int k = 0;
  for (const auto& e : validation) {
    if (!e.max_abs_diff) continue;
    f.data += fmt::format("{} {} {} {}\n", k++, e.name, std::max((*e.max_abs_diff)[0], 1e-16),
                          std::max((*e.max_abs_diff)[1], 1e-16));
  }
  if (k == 0) return std::nullopt;
  f.script =
      Head(f.name, f.data_file,
           {"MuJoCo minus model, one sampled controller: largest position difference per run"},
           "run", "max |q_mujoco - q_model| [rad]");
  f.script += fmt::format(
      "set key outside right top\nset logscale y\nset autoscale y\nset xrange [-0.5:{}]\n"
      "set xtics rotate by -45\n"
      "set offsets 0, 0, graph 0.05, graph 0.05\n"
      "plot '{}' u 1:3:xtic(2) w p pt 7 ps 1.4 t 'q1', '' u 1:4 w p pt 5 ps 1.4 t 'q2'\n",
      k - 0.5, f.data_file);
  f.script += Tail(f.name);
  return f;
}

namespace {

// The Pareto figure's y axis: peak torque, unless every strategy's peak is its torque limit
// (the motors saturate in every comparison run): then control energy, which still separates
// them.
size_t ParetoEffortAxis(const Verdict& v, size_t torque) {
  const auto energy = v.AxisIndex("control_energy");
  if (!energy) return torque;
  int drawn = 0;
  for (const auto& s : v.strategies) {
    const auto& y = s.values[torque];
    if (!y || !std::isfinite(*y)) continue;
    // The largest finite motor (a free joint, +inf, never saturates).
    const double largest =
        s.torque_limit
            ? s.torque_limit->unaryExpr([](double v) { return std::isinf(v) ? 0.0 : v; }).maxCoeff()
            : 0.0;
    if (!(largest > 0.0) || *y < largest * (1.0 - 1e-9)) return torque;
    ++drawn;
  }
  return drawn > 1 ? *energy : torque;
}

// A gnuplot range for [lo, hi]: logarithmic beyond a decade, padded by a tenth of its decades
// (a quarter decade when all points share a value), with plain numbers as tick labels; a
// shorter one linear, padded by 8 %.
bool ParetoLog(double lo, double hi) { return hi > 10.0 * lo; }

std::string ParetoRange(const char* name, double lo, double hi, bool log) {
  if (!log) {
    const auto [a, b] = Padded(lo, hi, 0.08);
    return fmt::format("set {}range [{}:{}]\n", name, std::max(a, 0.0), b);
  }
  const double a = std::log10(lo), b = std::log10(hi);
  const double pad = 0.1 * (b - a) + 0.05;
  return fmt::format("set logscale {0}\nset {0}range [{1}:{2}]\nset format {0} '%g'\n", name,
                     std::pow(10.0, a - pad), std::pow(10.0, b + pad));
}

}  // namespace

std::optional<Figure> ParetoFigure(const Verdict& v) {
  const auto settling = v.AxisIndex("settling_time"), torque = v.AxisIndex("peak_torque");
  if (!settling || !torque) return std::nullopt;
  const size_t effort = ParetoEffortAxis(v, *torque);
  const Axis& y_axis = v.axes[effort];
  // The marker's measure: the certified volume where some strategy has one, else the fraction.
  std::optional<size_t> size_axis;
  std::string size_name = "equal markers";
  for (const char* key : {"certified_volume", "measured_fraction"}) {
    const auto k = v.AxisIndex(key);
    if (!k || size_axis) continue;
    double largest = 0.0;
    for (const auto& s : v.strategies) largest = std::max(largest, s.values[*k].value_or(0.0));
    if (largest > 0.0) {
      size_axis = k;
      size_name = "marker area by " + v.axes[*k].name;
    }
  }
  double largest = 0.0;
  if (size_axis) {
    for (const auto& s : v.strategies)
      largest = std::max(largest, s.values[*size_axis].value_or(0.0));
  }
  // The points: settled strategies where they are; those that do not settle in a band at the
  // right edge, at their effort; those without an effort value are listed.
  struct Point {
    const StrategyScore* s;
    double x, y;
  };
  std::vector<Point> points;
  std::vector<std::string> unplaced;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double x_lo = kInf, x_hi = -kInf, y_lo = kInf, y_hi = -kInf;
  bool unsettled = false;
  for (const auto& s : v.strategies) {
    const auto& x = s.values[*settling];
    const auto& y = s.values[effort];
    if (!x || !y || !std::isfinite(*y) || *y <= 0.0 || *x <= 0.0) {
      unplaced.push_back(s.strategy.name);
      continue;
    }
    points.push_back({&s, *x, *y});
    y_lo = std::min(y_lo, *y), y_hi = std::max(y_hi, *y);
    if (std::isinf(*x)) {
      unsettled = true;
    } else {
      x_lo = std::min(x_lo, *x), x_hi = std::max(x_hi, *x);
    }
  }
  if (points.empty()) return std::nullopt;
  if (x_lo > x_hi) x_lo = x_hi = 1.0;  // none settles: the band alone
  const bool x_log = ParetoLog(x_lo, x_hi);
  // The band: past the largest settling time by an eighth of the axis (a decade fraction on a
  // log axis), the axis extended to hold it.
  const double band_x = x_log ? x_hi * std::pow(10.0, 0.25 * std::log10(x_hi / x_lo) + 0.1)
                              : x_hi + 0.25 * std::max(x_hi - x_lo, 0.1 * x_hi);
  if (unsettled) x_hi = band_x;
  // Labels alternate above and below along the settling axis, so that neighbours do not
  // overlap.
  std::sort(points.begin(), points.end(),
            [](const Point& a, const Point& b) { return a.x != b.x ? a.x < b.x : a.y < b.y; });
  Figure f;
  f.name = "pareto";
  f.data_file = "pareto.dat";
  f.data = fmt::format(
      "# strategy settling_time[s] {}[{}] point_size class(1 Pareto-optimal, 0 dominated, 2 not "
      "compared) label_row (3, 4: in the band at settling {} s, does not settle)\n",
      y_axis.key, y_axis.unit == "" ? "-" : y_axis.unit, band_x);
  size_t band_n = 0;
  std::set<int> classes, rows;
  for (size_t n = 0; n < points.size(); ++n) {
    const Point& p = points[n];
    const StrategyScore& s = *p.s;
    // Area proportional to the measure: the point size (a length) goes with its square root.
    const double size =
        size_axis ? 0.8 + 3.2 * std::sqrt(s.values[*size_axis].value_or(0.0) / largest) : 1.8;
    const int cls = s.excluded ? 2 : s.pareto ? 1 : 0;
    const int row = std::isinf(p.x) ? 3 + static_cast<int>(band_n++ % 2) : static_cast<int>(n % 3);
    classes.insert(cls);
    rows.insert(row);
    f.data += fmt::format("\"{}\" {} {} {} {} {}\n", s.strategy.name,
                          std::isinf(p.x) ? band_x : p.x, p.y, size, cls, row);
  }
  f.caption = fmt::format(
      "Trade-off of the strategies from the common initial states: settling time of the joint "
      "positions against {} (the worst over the initial states; an axis spanning more than a "
      "decade is logarithmic), {}{}; filled: Pareto-optimal; crosses: not compared (the "
      "comparison says why){}{}{}",
      y_axis.name, size_name, size_axis ? " (smallest: none)" : "",
      unsettled ? "; in the grey band at the right edge: strategies that do not settle" : "",
      effort != *torque ? "; control energy, as every peak torque is its motors' limit" : "",
      unplaced.empty() ? std::string()
                       : fmt::format("; not drawn (no value): {}", fmt::join(unplaced, ", ")));
  const std::string y_label =
      y_axis.unit.empty() ? y_axis.name : fmt::format("{} [{}]", y_axis.name, y_axis.unit);
  f.script = Head(
      f.name, f.data_file, {"Strategies: settling time against " + y_axis.name, size_name},
      "settling time of the joint positions [s] (worst over the common initial states)", y_label);
  if (unsettled) {
    const double band_lo = x_log ? band_x / std::pow(10.0, 0.06 * std::log10(x_hi / x_lo))
                                 : band_x - 0.06 * (band_x - x_lo);
    f.script += fmt::format(
        "set object 1 rect from {0}, graph 0 to graph 1, graph 1 fc rgb '#eeeeee' fs solid "
        "noborder behind\n"
        "set label 1 'does not settle' at {1}, graph 1.03 center front tc rgb '#666666'\n",
        band_lo, x_log ? std::sqrt(band_lo * band_x) : 0.5 * (band_lo + band_x));
  }
  // Only the classes and label rows that have points: gnuplot 5.4 crashes on a labels plot
  // whose every point is undefined.
  const std::map<int, std::string> class_plot = {
      {1, "u ($5 == 1 ? $2 : NaN):3:4 w p pt 7 ps variable lc rgb '#1f5fbf' t 'Pareto-optimal'"},
      {0, "u ($5 == 0 ? $2 : NaN):3:4 w p pt 6 ps variable lw 2 lc rgb '#888888' t 'dominated'"},
      {2, "u ($5 == 2 ? $2 : NaN):3 w p pt 2 ps 1.5 lw 2 lc rgb '#c05a00' t 'not compared'"}};
  const std::map<int, std::string> label_offset = {{0, "char 1, char 0.9 left"},
                                                   {1, "char 1, char -0.9 left"},
                                                   {2, "char 1, char 1.9 left"},
                                                   {3, "char -1.2, char 0.5 right"},
                                                   {4, "char -1.2, char -0.5 right"}};
  std::vector<std::string> plots;
  for (int c : {1, 0, 2}) {
    if (classes.count(c)) plots.push_back(class_plot.at(c));
  }
  for (int r : rows) {
    plots.push_back(fmt::format("u ($6 == {} ? $2 : NaN):3:1 w labels offset {} notitle", r,
                                label_offset.at(r)));
  }
  f.script += fmt::format("{}{}set key outside right top\nplot '{}' {}\n",
                          ParetoRange("x", x_lo, x_hi, x_log),
                          ParetoRange("y", y_lo, y_hi, ParetoLog(y_lo, y_hi)), f.data_file,
                          fmt::join(plots, ", \\\n     '' "));
  f.script += Tail(f.name);
  return f;
}

std::string RoaFigureName(const std::string& entry) { return "roa_" + entry; }

std::vector<RoaMark> RoaMarks(const scenario::Scenario& s, const study::RoaEntry& e) {
  std::vector<RoaMark> marks;
  for (const auto& spec : s.simulations) {
    if (spec.controller != e.controller || spec.observer != e.observer) continue;
    // Runs from the same angles share one mark, their names joined.
    const auto same = std::find_if(marks.begin(), marks.end(), [&](const RoaMark& m) {
      return m.q1 == spec.x0(0) && m.q2 == spec.x0(1);
    });
    if (same != marks.end()) {
      same->label += "," + spec.name;
    } else {
      marks.push_back({spec.name, spec.x0(0), spec.x0(1)});
    }
  }
  return marks;
}

namespace {

// The span of every point drawn, widened by 5 %; both axes at the same scale (size ratio -1).
struct PlaneRange {
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  void Add(double x, double y) {
    x_lo = std::min(x_lo, x);
    x_hi = std::max(x_hi, x);
    y_lo = std::min(y_lo, y);
    y_hi = std::max(y_hi, y);
  }
  std::string Script() const {
    const auto [xl, xh] = Padded(x_lo, x_hi, 0.05);
    const auto [yl, yh] = Padded(y_lo, y_hi, 0.05);
    return fmt::format("set size ratio -1\nset xrange [{}:{}]\nset yrange [{}:{}]\n", xl, xh, yl,
                       yh);
  }
};

}  // namespace

std::optional<Figure> RoaBasinMap(const study::RoaEntry& e, const std::vector<RoaMark>& marks) {
  Figure f;
  f.name = RoaFigureName(e.name);
  f.data_file = f.name + ".dat";
  f.data = "# q1 [rad] q2 [rad]: one block per layer (named in its first line)\n";
  PlaneRange range;
  std::vector<std::string> plot;
  const auto block = [&](const std::string& what, std::string points, const std::string& style) {
    if (points.empty()) return;
    f.data += fmt::format("{}# {}\n{}", plot.empty() ? "" : "\n\n", what, points);
    plot.push_back(
        fmt::format("'{}' index {} {} t {}", f.data_file, plot.size(), style, GnuplotString(what)));
  };
  const std::pair<study::RoaOutcome, const char*> outcomes[] = {
      {study::RoaOutcome::kConverged, "pt 5 ps 1.1 lc rgb '#2ca02c'"},
      {study::RoaOutcome::kNotConverged, "pt 5 ps 1.1 lc rgb '#ff7f0e'"},
      {study::RoaOutcome::kDiverged, "pt 5 ps 1.1 lc rgb '#d62728'"}};
  for (const auto& [outcome, style] : outcomes) {
    std::string points;
    for (const study::RoaSample& sample : e.samples) {
      if (!sample.on_grid || sample.outcome != outcome) continue;
      points += fmt::format("{} {}\n", sample.x0(0), sample.x0(1));
      range.Add(sample.x0(0), sample.x0(1));
    }
    block(study::ToString(outcome), points, "w p " + std::string(style));
  }
  if (plot.empty()) return std::nullopt;
  if (e.certified) {
    std::string points;
    for (const Eigen::Vector2d& q : e.certified->SliceAtRest(120)) {
      const double q1 = q(0), q2 = q(1);
      points += fmt::format("{} {}\n", e.center(0) + q1, e.center(1) + q2);
      range.Add(e.center(0) + q1, e.center(1) + q2);
    }
    block("certified set at dq = 0", points, "w l lw 2.5 lc rgb 'black'");
  }
  std::string marked;
  for (const RoaMark& m : marks) {
    marked += fmt::format("{} {}\n", m.q1, m.q2);
    range.Add(m.q1, m.q2);
  }
  if (!marked.empty()) {
    f.data += fmt::format("\n\n# the scenario's initial states\n{}", marked);
    plot.push_back(fmt::format(
        "'{}' index {} u 1:2 w p pt 3 ps 2.5 lw 2 lc rgb '#1f77b4' t 'initial states of its runs'",
        f.data_file, plot.size()));
  }
  // Each mark named beside it, on the side towards the middle of the plot (inside the axes).
  std::string labels;
  for (size_t k = 0; k < marks.size(); ++k) {
    const bool right_half = marks[k].q1 > 0.5 * (range.x_lo + range.x_hi);
    const bool top_half = marks[k].q2 > 0.5 * (range.y_lo + range.y_hi);
    labels +=
        fmt::format("set label {} {} at {}, {} offset {}, {} {} tc rgb '#1f77b4'\n", k + 1,
                    GnuplotString(marks[k].label), marks[k].q1, marks[k].q2, right_half ? -1 : 1,
                    top_half ? -1.2 : 1.2, right_half ? "right" : "left");
  }
  const std::string strategy =
      e.observer ? fmt::format("{} with observer {}", e.controller, *e.observer) : e.controller;
  f.caption = fmt::format(
      "Region of attraction of {}: initial states at zero velocity on the (q1, q2) grid, "
      "coloured by where the run ended{}{}",
      strategy, e.certified ? "; the black ellipse bounds the certified set's slice at dq = 0" : "",
      marks.empty() ? "" : "; crosses: the initial states of the scenario's runs (their angles)");
  const std::string certified =
      e.certified  ? fmt::format("certified volume {:.3g}", e.certified->Volume())
      : e.observer ? fmt::format("not certified (only {}'s state feedback is)", e.controller)
                   : std::string("no certified set");
  const double fraction =
      e.samples.empty() ? 0.0 : 100.0 * e.converged / static_cast<double>(e.samples.size());
  f.script = Head(f.name, f.data_file,
                  {fmt::format("Region of attraction: {}", strategy),
                   fmt::format("{}; {:.1f} % of all {} sampled states converge", certified,
                               fraction, e.samples.size())},
                  "q1 [rad]", "q2 [rad]");
  f.script += "set key outside right top\n" + range.Script() + labels;
  f.script += "plot " + fmt::format("{}", fmt::join(plot, ", ")) + "\n" + Tail(f.name);
  return f;
}

std::optional<Figure> RoaCertifiedSlices(const std::vector<study::RoaEntry>& entries) {
  Figure f;
  f.name = "roa_certified";
  f.data_file = "roa_certified.dat";
  f.data = "# q1 [rad] q2 [rad]: the slice at dq = 0 of each certified set, one block each\n";
  f.caption =
      "The certified regions of attraction compared: each certified set's slice at zero velocity "
      "on the (q1, q2) plane (a larger ellipse is certified from further away)";
  PlaneRange range;
  std::vector<std::string> plot;
  for (const study::RoaEntry& e : entries) {
    if (!e.certified) continue;
    std::string points;
    for (const Eigen::Vector2d& q : e.certified->SliceAtRest(120)) {
      const double q1 = q(0), q2 = q(1);
      points += fmt::format("{} {}\n", e.center(0) + q1, e.center(1) + q2);
      range.Add(e.center(0) + q1, e.center(1) + q2);
    }
    f.data += fmt::format("{}# {}\n{}", plot.empty() ? "" : "\n\n", e.name, points);
    // Eight distinct colours (no yellow on white), then the same with dashes.
    static const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                     "#ff7f0e", "#17becf", "#8c564b", "#e377c2"};
    plot.push_back(fmt::format(
        "'{}' index {} w l lw 2 lc rgb '{}' dt {} t {}", f.data_file, plot.size(),
        kColours[plot.size() % 8], 1 + static_cast<int>(plot.size() / 8),
        GnuplotString(fmt::format("{} (volume {:.3g})", e.name, e.certified->Volume()))));
  }
  if (plot.empty()) return std::nullopt;
  f.script = Head(f.name, f.data_file, {"Certified regions of attraction at zero velocity"},
                  "q1 [rad]", "q2 [rad]");
  f.script += "set key outside right top\n" + range.Script();
  f.script += "plot " + fmt::format("{}", fmt::join(plot, ", ")) + "\n" + Tail(f.name);
  return f;
}

std::optional<Figure> RobustnessSettling(const study::RobustnessStudy& study) {
  Figure f;
  f.name = "robustness_settling";
  f.data_file = "robustness_settling.dat";
  f.data = "# settling time [s], arms succeeded by then [%]: one block per simulation\n";
  f.caption = fmt::format(
      "Settling time over {} sampled arms: the share of all arms on which each run has succeeded "
      "(settled and within 2 % of its initial error) by a given time; a curve ends at its "
      "success rate",
      study.samples);
  double t_lo = std::numeric_limits<double>::infinity(), t_hi = 0.0;
  std::vector<std::string> plot;
  for (const study::RobustnessEntry& e : study.entries) {
    std::vector<double> times;
    for (const study::RobustnessSample& r : e.samples) {
      if (r.success && r.settling_time) times.push_back(*r.settling_time);
    }
    if (times.empty()) continue;
    std::sort(times.begin(), times.end());
    std::string block;
    const double n = static_cast<double>(e.samples.size());
    for (size_t k = 0; k < times.size(); ++k) {
      block += fmt::format("{} {}\n", times[k], 100.0 * static_cast<double>(k + 1) / n);
    }
    t_lo = std::min(t_lo, times.front());
    t_hi = std::max(t_hi, times.back());
    f.data += fmt::format("{}# {}\n{}", plot.empty() ? "" : "\n\n", e.simulation, block);
    plot.push_back(fmt::format("'{}' index {} u 1:2 w steps lw 2 t {}", f.data_file, plot.size(),
                               GnuplotString(e.simulation)));
  }
  if (plot.empty()) return std::nullopt;
  const auto [x_lo, x_hi] = Padded(t_lo, t_hi, 0.05);
  f.script = Head(f.name, f.data_file, {"Settling time over the sampled arms"},
                  "settling time of ||x - target|| [s]", "arms succeeded by then [%]");
  f.script += fmt::format(
      "set key outside right top\nset xrange [{}:{}]\nset yrange [0:105]\n"
      "plot {}\n",
      x_lo, x_hi, fmt::join(plot, ", "));
  f.script += Tail(f.name);
  return f;
}

std::optional<fs::path> FindGnuplot() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return std::nullopt;
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / "gnuplot";
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
  }
  return std::nullopt;
}

namespace {

// Starts gnuplot on `scripts` in `folder` with stdout and stderr to `log`; returns its pid.
pid_t Spawn(const fs::path& gnuplot, const fs::path& folder,
            const std::vector<std::string>& scripts, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, folder.c_str());
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<std::string> args = {"gnuplot"};
  args.insert(args.end(), scripts.begin(), scripts.end());
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // The CLI blocks SIGINT and SIGTERM in its threads; gnuplot gets the default mask back.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, gnuplot.c_str(), &actions, &attributes, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  if (rc != 0) {
    throw RenderError(
        fmt::format("figures: cannot start {} ({})", gnuplot.string(), std::strerror(rc)));
  }
  return pid;
}

// gnuplot's first error, as "NAME.gp (line N): message", from its log, whose error lines read
// `"NAME.gp" line N: message`.
std::string FirstError(const std::string& log) {
  std::istringstream lines(log);
  std::string line, first;
  while (std::getline(lines, line)) {
    if (first.empty() && !line.empty()) first = line;
    const size_t open = line.find('"');
    const size_t close = open == std::string::npos ? open : line.find("\" line ", open + 1);
    if (close == std::string::npos) continue;
    const std::string script = line.substr(open + 1, close - open - 1);
    const size_t colon = line.find(':', close);
    if (script.size() < 4 || script.substr(script.size() - 3) != ".gp" ||
        colon == std::string::npos) {
      continue;
    }
    const std::string number = line.substr(close + 7, colon - close - 7);
    const size_t text = line.find_first_not_of(' ', colon + 1);
    return fmt::format("{} (line {}): {}", script, number,
                       text == std::string::npos ? "" : line.substr(text));
  }
  return first.empty() ? "no message" : first;
}

}  // namespace

void RenderFigures(const fs::path& gnuplot, const fs::path& folder_in,
                   const std::vector<std::string>& names, unsigned processes) {
  if (names.empty()) return;
  // Absolute: the spawned process changes into the folder before it opens its log.
  const fs::path folder = fs::absolute(folder_in);
  const size_t parts = std::clamp<size_t>(processes, 1, names.size());
  std::vector<std::vector<std::string>> shares(parts);
  for (size_t i = 0; i < names.size(); ++i) shares[i % parts].push_back(names[i] + ".gp");
  std::vector<pid_t> pids;
  std::vector<fs::path> logs;
  for (size_t k = 0; k < parts; ++k) {
    logs.push_back(folder / fmt::format(".gnuplot{}.log", k));
    pids.push_back(Spawn(gnuplot, folder, shares[k], logs.back()));
  }
  std::string log, failure;
  for (size_t k = 0; k < parts; ++k) {
    int status = 0;
    while (::waitpid(pids[k], &status, 0) < 0 && errno == EINTR) {
    }
    const std::string part = io::ReadFile(logs[k]);
    log += part;
    std::error_code ec;
    fs::remove(logs[k], ec);
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!ok && failure.empty()) {
      failure = WIFEXITED(status) && WEXITSTATUS(status) == 127
                    ? fmt::format("{} could not be run", gnuplot.string())
                    : FirstError(part);
    }
  }
  if (!failure.empty()) throw RenderError(fmt::format("figures: gnuplot failed on {}", failure));
  if (!log.empty()) {  // warnings of a successful run, kept for the reader
    std::ofstream out(folder / "gnuplot.log", std::ios::binary);
    out << log;
    if (!out)
      throw RenderError(fmt::format("figures: cannot write {}", (folder / "gnuplot.log").string()));
  }
}

void WriteFigures(const std::vector<Figure>& figures, const io::OutputFolder& out,
                  const std::optional<fs::path>& gnuplot, unsigned processes) {
  std::string master = "# Redraws every figure in one gnuplot process: gnuplot all.gp\n";
  std::vector<std::string> names;
  for (const Figure& f : figures) {
    if (!f.data.empty()) out.Write(fs::path("figures") / f.data_file, f.data);
    out.Write(fs::path("figures") / (f.name + ".gp"), f.script);
    master += fmt::format("load '{}.gp'\n", f.name);
    names.push_back(f.name);
  }
  out.Write(fs::path("figures") / "all.gp", master);
  if (gnuplot) RenderFigures(*gnuplot, out.staging() / "figures", names, processes);
}

std::optional<Figure> IdentificationFit(const study::IdentificationStudy& st) {
  const ident::Identification& id = st.identification;
  if (id.half_windows.empty() || st.data.t.size() == 0) return std::nullopt;
  const ident::Derivatives d = ident::Differentiate(st.data, id.half_windows.front());
  const double first = st.data.t(0) + id.half_windows.front() * st.data.sample_time();
  Figure f;
  f.name = "identification_fit";
  f.caption = fmt::format(
      "The identification test's joint torques (measured: every 5th sample) and the identified "
      "model's Y(q, qd, qdd) pi-hat over the first period; residual of the block-averaged "
      "equations {:.3g} / {:.3g} N m rms",
      id.residual_rms(0), id.residual_rms(1));
  f.data_file = f.name + ".dat";
  f.data = "# t u1 u2 fit1 fit2  (s, N m: measured, then the identified model's)\n";
  double t_end = first;
  for (Eigen::Index k = 0; k < d.q.rows(); k += 5) {
    const double t = first + static_cast<double>(k) * st.data.sample_time();
    if (t > st.excitation.duration) break;
    const Eigen::Vector2d fit = model::Regressor(d.q.row(k).transpose(), d.qd.row(k).transpose(),
                                                 d.qdd.row(k).transpose()) *
                                id.value;
    fmt::format_to(std::back_inserter(f.data), "{} {} {} {} {}\n", t, d.u(k, 0), d.u(k, 1), fit(0),
                   fit(1));
    t_end = t;
  }
  f.script =
      Head(f.name, f.data_file,
           {"Identification test: measured torques and the identified model",
            fmt::format("{} samples, condition number {:.3g}", id.samples, id.condition_number)},
           "time [s]", "torque [N m]");
  f.script += TimeAxes(t_end);
  f.script += fmt::format(
      "plot '{0}' u 1:2 w p pt 7 ps 0.2 lc rgb '#9ecae1' t 'tau1 measured', "
      "'' u 1:4 w l lw 2 lc rgb '#08519c' t 'tau1 identified model', "
      "'' u 1:3 w p pt 7 ps 0.2 lc rgb '#fdae6b' t 'tau2 measured', "
      "'' u 1:5 w l lw 2 lc rgb '#a63603' t 'tau2 identified model'\n",
      f.data_file);
  f.script += Tail(f.name);
  return f;
}

std::optional<Document::FigureRef> DrawnFigure(const Figure& f,
                                               const std::filesystem::path& figdir) {
  const std::filesystem::path png = figdir / (f.name + ".png");
  std::error_code ec;
  if (!std::filesystem::exists(png, ec)) return std::nullopt;
  return Document::FigureRef{"figures/" + f.name + ".png", f.caption, io::ReadFile(png)};
}

}  // namespace armctl::report
