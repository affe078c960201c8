#include "comparison_section.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>

#include "armctl/report/arm_player.hpp"
#include "armctl/report/figures.hpp"

namespace armctl::report::internal {

namespace {

std::string AxisHeader(const Axis& a) {
  return a.unit.empty() ? a.name : fmt::format("{} [{}]", a.name, a.unit);
}

// The scores table: a row per strategy, a column per axis; the best marked.
std::vector<std::vector<std::string>> ScoreRows(const Verdict& v) {
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < v.strategies.size(); ++i) {
    const StrategyScore& s = v.strategies[i];
    std::vector<std::string> row = {s.strategy.name, s.strategy.controller,
                                    s.strategy.observer.value_or("-")};
    for (size_t k = 0; k < v.axes.size(); ++k) {
      const bool best = std::find(v.best[k].begin(), v.best[k].end(), i) != v.best[k].end();
      row.push_back(FormatValue(s.values[k]) + (best ? " (best)" : ""));
    }
    row.push_back(fmt::format("{} of {}", s.settled_starts, v.initial_states.size()));
    row.push_back(s.excluded ? "not compared" : s.pareto ? "yes" : "no");
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<std::string> BestItems(const Verdict& v) {
  std::vector<std::string> items;
  for (size_t k = 0; k < v.axes.size(); ++k) {
    const Axis& a = v.axes[k];
    if (v.best[k].empty()) {
      items.push_back(fmt::format("{}: none (no strategy has a finite value)", a.name));
      continue;
    }
    std::vector<std::string> names;
    for (size_t i : v.best[k]) names.push_back(v.strategies[i].strategy.name);
    items.push_back(fmt::format(
        "{} ({} is better): {} ({}{}){}", a.name, a.higher_is_better ? "higher" : "lower",
        fmt::join(names, ", "), FormatValue(v.strategies[v.best[k].front()].values[k]),
        a.unit.empty() ? "" : " " + a.unit, a.in_pareto ? "" : "; not part of the Pareto set"));
  }
  return items;
}

}  // namespace

void AddRecommendation(Document& doc, const Verdict& v) {
  const Recommendation& r = v.recommendation;
  doc.Section("Recommendation", "recommendation");
  doc.Paragraph(r.sentence);
  const scenario::ComparisonSpec& c = r.applied;
  std::vector<std::string> constraints;
  if (c.peak_torque) {
    constraints.push_back(
        fmt::format("peak torque at most [{:g}] N m", fmt::join(*c.peak_torque, ", ")));
  }
  if (c.sample_time) {
    constraints.push_back(fmt::format("stable on a board running at {:.3g} ms (T* at least that)",
                                      1e3 * *c.sample_time));
  }
  if (c.min_success_rate) {
    constraints.push_back(
        fmt::format("success rate over [uncertainty] at least {:g} %", *c.min_success_rate));
  }
  if (c.min_region_fraction) {
    constraints.push_back(
        fmt::format("measured region fraction at least {:g} %", *c.min_region_fraction));
  }
  const std::string source =
      r.from_scenario
          ? (r.defaulted.empty() ? std::string("the scenario's [comparison] table")
                                 : fmt::format("the scenario's [comparison] table, with the "
                                               "defaults for {}",
                                               fmt::join(r.defaulted, ", ")))
          : std::string("the defaults (the scenario has no [comparison] table)");
  doc.Paragraph(fmt::format(
      "How it is chosen, from {}: of the strategies that work (the comparison below), those "
      "that meet {}; ranked {}. The common runs' limits: {}.",
      source,
      constraints.empty() ? std::string("every constraint (none is set)")
                          : fmt::format("every constraint: {}", fmt::join(constraints, "; ")),
      r.rule, v.limits));
  std::vector<std::string> excluded;
  for (const auto& e : r.excluded) {
    excluded.push_back(fmt::format("{}: {}", v.strategies[e.strategy].strategy.name, e.reason));
  }
  if (!excluded.empty()) {
    doc.Paragraph("Left out, and why:");
    doc.List(excluded);
  }
  if (!r.notes.empty()) {
    doc.Paragraph("Not applied:");
    doc.List(r.notes);
  }
  if (v.tracking_recommendation) {
    // The tracking task's: the same constraints, ranked by the tracking axes.
    const Recommendation& t = *v.tracking_recommendation;
    doc.Paragraph(t.sentence);
    doc.Paragraph(fmt::format(
        "How it is chosen: of the strategies run on every tracking task (the runs that follow a "
        "reference), those that meet the same constraints; ranked {}.",
        t.rule));
  }
}

void AddComparison(Document& doc, const Verdict& v,
                   const std::optional<Document::FigureRef>& pareto) {
  doc.Section("Comparison: which strategy is better, for what, and by how much", "comparison");
  std::vector<std::string> starts;
  for (const auto& x0 : v.initial_states) starts.push_back(StateText(x0));
  std::vector<std::string> pareto_names;
  for (const auto& s : v.strategies) {
    if (s.pareto) pareto_names.push_back(s.strategy.name);
  }
  if (v.strategies.empty()) {
    doc.Paragraph("The scenario runs no controller, so there is nothing to compare.");
    return;
  }
  doc.Paragraph(fmt::format(
      "{} strategies (a controller, with the observer a simulation pairs it with), each run from "
      "the same {} initial state{} ({}) on the nonlinear model of the scenario's arm for {:g} s, "
      "with the sampling and observer start of its first simulation, under {}: the "
      "scenario's own runs start each strategy where its figure does, which does not compare "
      "them. The other axes come from the studies of the sections below; an axis the scenario "
      "did not compute is absent, and '-' marks a strategy a study did not cover. "
      "Only the strategies that work compete: one that does not settle from a common start, "
      "leaves its model's box, is held at its torque limit when its run ends (it saturates: a "
      "transient at the limit is allowed), or is started outside the box its "
      "model holds in ('outside its model', not a failure of the others) is listed with the "
      "reason and left out of the best and the Pareto set. Pareto-optimal: no other working "
      "strategy is at least as good on every compared axis and better on one (values within "
      "1e-9 relative are ties); wall times are shown but not compared, since they change from "
      "run to run.",
      v.strategies.size(), v.initial_states.size(), v.initial_states.size() == 1 ? "" : "s",
      fmt::join(starts, ", "), v.t_end, v.limits));
  std::vector<std::vector<std::string>> axes;
  for (const Axis& a : v.axes) {
    axes.push_back({a.name, a.group, a.unit.empty() ? "-" : a.unit,
                    a.higher_is_better ? "higher" : "lower", a.definition});
  }
  doc.Table({"axis", "group", "unit", "better", "definition"}, axes);
  std::vector<std::string> header = {"strategy", "controller", "observer"};
  for (const Axis& a : v.axes) header.push_back(AxisHeader(a));
  header.push_back("settles from");
  header.push_back("Pareto-optimal");
  doc.Table(header, ScoreRows(v));
  doc.Paragraph("The best on each axis:");
  doc.List(BestItems(v));
  doc.Paragraph(pareto_names.empty()
                    ? std::string("No strategy is Pareto-optimal (every design failed).")
                    : fmt::format("Pareto-optimal: {}.", fmt::join(pareto_names, ", ")));
  std::vector<std::string> sentences;
  for (const auto& s : v.strategies) sentences.push_back(s.summary);
  doc.List(sentences);
  if (pareto) doc.Figure(pareto->path, pareto->caption, pareto->png);
}

nlohmann::json ClaimsJson(const std::vector<Claim>& claims) {
  nlohmann::json j = nlohmann::json::array();
  for (const Claim& c : claims) {
    j.push_back(
        {{"where", c.where},
         {"words", c.words},
         {"test", c.test},
         {"verdict", ToString(c.verdict)},
         {"verdict_on_norm_settling",
          c.verdict_on_norm ? nlohmann::json(ToString(*c.verdict_on_norm)) : nlohmann::json()},
         {"numbers_on_norm_settling", c.numbers_on_norm},
         {"note", c.note},
         {"numbers", c.numbers}});
  }
  return j;
}

void AddClaims(Document& doc, const std::vector<Claim>& claims) {
  if (claims.empty()) return;
  int count[3] = {0, 0, 0};
  int changed = 0;
  std::vector<std::vector<std::string>> rows;
  for (const Claim& c : claims) {
    ++count[static_cast<int>(c.verdict)];
    changed += c.verdict_on_norm.has_value();
    std::string verdict = ToString(c.verdict);
    if (!c.note.empty()) verdict += fmt::format(" ({})", c.note);
    std::string numbers = c.numbers;
    if (c.verdict_on_norm) {
      numbers += fmt::format(". On the thesis's lsiminfo settling of ||x|| it would be {}: {}",
                             ToString(*c.verdict_on_norm), c.numbers_on_norm);
    }
    rows.push_back({c.where, c.words, c.test, verdict, numbers});
  }
  doc.Section("The thesis's claims, checked", "claims");
  doc.Paragraph(fmt::format(
      "Each comparison the thesis draws in chapters 3-5 and its conclusions, checked against "
      "armctl's runs of the same figures. Settling: of the joint positions, the report's one "
      "definition (each |q_i - q_i*| stays within 2 % of its initial error, at least 1e-3 rad); "
      "where neither run of a pair settles, their final position errors ||q(t_end) - q*|| are "
      "compared instead (the decay over the same horizon). 'Much faster': a ratio of at least "
      "1.5; 'slightly': between 1 and 1.5; 'similar' or 'not remarkable': within 20 %. One pair "
      "against the words contradicts the claim. {} reproduced, {} contradicted, {} not "
      "reproducible. Each claim is also checked on the thesis's own settling, lsiminfo's 2 % of "
      "the peak of ||x|| (counted when the run ends within 2 % of its initial error): {} "
      "verdict{} differ{} on it, and the row says how. ||x|| adds rad to rad/s, so its band is "
      "2 % of a peak that the velocities set, and a run can be inside it while a joint is still "
      "several times its own 2 % away (or outside it while the joints are in theirs).",
      count[0], count[1], count[2], changed, changed == 1 ? "" : "s", changed == 1 ? "s" : ""));
  doc.Table({"where", "the thesis says", "armctl checks", "verdict", "armctl's numbers"}, rows);
}

std::string RunCsvPath(const study::SimulationRun& run, bool common) {
  return fmt::format("runs/{}{}.csv", common ? "common/" : "", run.spec->name);
}

void AddArmPlayer(Document& doc, const scenario::Scenario& s,
                  const std::vector<study::SimulationRun>& runs,
                  const study::CommonStartRuns& starts) {
  // The page holds every sample of the runs it animates (about 25 bytes each): beyond this
  // many in all, the longer runs stay in their CSVs only.
  constexpr Eigen::Index kMaxSamples = 1'000'000;
  Eigen::Index samples = 0;
  std::vector<PlayerRun> offered;
  std::vector<std::string> left_out;
  const auto offer = [&](const study::SimulationRun& run, const std::string& label, bool common,
                         bool selected) {
    if (run.skipped || run.result.t.size() < 2) return;
    const std::string name = (common ? "common/" : "") + run.spec->name;
    if (samples + run.result.t.size() > kMaxSamples) {
      left_out.push_back(name);
      return;
    }
    samples += run.result.t.size();
    offered.push_back({name, label, &run.result, selected});
  };
  for (size_t i = 0; i < starts.strategies.size(); ++i) {
    for (size_t k = 0; k < starts.initial_states.size(); ++k) {
      offer(
          starts.At(i, k),
          fmt::format("{} from {}", starts.strategies[i].name, StateText(starts.initial_states[k])),
          true, k == 0);
    }
  }
  for (const auto& run : runs) offer(run, PanelOf(s, *run.spec).caption, false, false);
  if (offered.empty()) return;
  doc.Section("The arm, animated", "animation");
  doc.Paragraph(fmt::format(
      "Both links to scale (l1 = {:g} m, l2 = {:g} m; q from the upright, counter-clockwise "
      "positive), at the angles of the runs' output samples, linearly interpolated; the trace "
      "beside each arm is q1, q2 over the run. Shown first: every strategy from the first "
      "common initial state; the list holds every run of the report. Each run's samples are in "
      "runs/NAME.csv (runs/common/ for the comparison's runs).{}",
      s.plant.l1, s.plant.l2,
      left_out.empty()
          ? std::string()
          : fmt::format(" Not animated (the page would hold more than {} samples): {}.",
                        kMaxSamples, fmt::join(left_out, ", "))));
  doc.Embed(ArmPlayerHtml(s.plant, offered),
            "The animation of the arm is in report.html (it needs JavaScript).");
}

}  // namespace armctl::report::internal
