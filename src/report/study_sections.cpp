#include "study_sections.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

namespace armctl::report::internal {

namespace {

// --quick samples at most this many arms of [uncertainty], and searches with this many runs
// for a worse arm per simulation (armctl robustness's default is 200).
constexpr int kQuickRobustnessSamples = 100;
constexpr int kQuickSearchRuns = 20;

}  // namespace

std::optional<study::RobustnessStudy> ReportRobustness(
    const scenario::Scenario& s, const study::DesignSet& designs, const ReproduceOptions& o,
    const std::string& step, const std::function<void(const std::string&)>& say,
    std::vector<std::string>* missing) {
  study::RobustnessOptions ro;
  for (const auto& spec : s.simulations) {
    if (spec.plant != scenario::PlantKind::kMujoco) ro.only.push_back(spec.name);
  }
  if (ro.only.empty()) {
    missing->push_back(s.simulations.empty()
                           ? "robustness: the scenario has no [[simulation]] to repeat"
                           : "robustness: every simulation runs on MuJoCo (see armctl "
                             "robustness)");
    return std::nullopt;
  }
  ro.samples =
      o.quick ? std::min(s.uncertainty->samples, kQuickRobustnessSamples) : s.uncertainty->samples;
  ro.threads = o.threads;
  if (o.quick) ro.worst_case_runs = kQuickSearchRuns;
  say(fmt::format("{}robustness: {} runs on {} sampled arms", step, ro.only.size(), *ro.samples));
  return study::AnalyseRobustness(s, designs, ro);
}

// The runs that follow a reference: their tracking error on the nominal arm (the report's own
// run) against its distribution over the sampled arms.
void AddTrackingDegradation(Document& doc, const study::RobustnessStudy& st,
                            const std::vector<study::SimulationRun>* nominal) {
  std::vector<std::vector<std::string>> rows;
  for (const study::RobustnessEntry& e : st.entries) {
    const study::MetricSummary& m = e.tracking_error;
    if (m.count == 0) continue;
    std::optional<double> own;
    if (nominal != nullptr) {
      for (const study::SimulationRun& r : *nominal) {
        if (r.spec->name == e.simulation && study::Finished(r) && r.metrics) {
          own = r.metrics->rms_tracking_error.maxCoeff();
        }
      }
    }
    const std::string ratio =
        own && *own > 0.0 ? fmt::format("{:.3g}x", m.p95 / *own) : std::string("-");
    rows.push_back({e.simulation, own ? fmt::format("{:.3g}", *own) : "-",
                    fmt::format("{:.3g} / {:.3g} / {:.3g}", m.median, m.p95, m.max),
                    fmt::format("{} of {}", m.count, e.samples.size()), ratio});
  }
  if (rows.empty()) return;
  doc.Paragraph(
      "Tracking under model error: the runs that follow a reference, their tracking error (the "
      "largest joint's RMS of q - q_d, rad) on the nominal arm (the run above) and its median / "
      "p95 / max over the sampled arms on which the run finished (a sinusoid never settles, so "
      "not over the successes); the degradation is p95 over nominal.");
  doc.Table({"run", "nominal [rad]", "sampled arms [rad]", "finished", "p95 / nominal"}, rows);
}

// The robustness study: per run its success rate, settling distribution and worst arm.
void AddRobustness(Document& doc, const scenario::Scenario& s, const study::RobustnessStudy& st,
                   const std::vector<study::SimulationRun>* nominal) {
  const auto summary_text = [](const study::MetricSummary& m, const char* format) {
    return m.count > 0 ? fmt::format(fmt::runtime(format), m.median, m.p95, m.max)
                       : std::string("-");
  };
  std::vector<std::vector<std::string>> rows;
  for (const study::RobustnessEntry& e : st.entries) {
    const scenario::SimulationSpec& spec = *s.FindSimulation(e.simulation);
    const auto arm = [&](const std::vector<double>& values) {
      std::vector<std::string> named;
      for (size_t k = 0; k < st.spec->parameters.size(); ++k) {
        named.push_back(fmt::format("{} = {:.4g}", st.spec->parameters[k].name, values[k]));
      }
      return fmt::format("{}", fmt::join(named, ", "));
    };
    std::string worst = "-", searched = "-";
    if (e.worst >= 0) {
      const study::RobustnessSample& w = e.samples[static_cast<size_t>(e.worst)];
      worst =
          fmt::format("#{} ({}): {}", e.worst,
                      study::OutcomeText(w.status, w.success, w.settling_time, w.final_error_norm),
                      arm(st.parameters[static_cast<size_t>(e.worst)]));
    }
    if (const auto& w = e.worst_case) {
      searched = fmt::format(
          "{} after {} runs: {}",
          study::OutcomeText(w->status, w->success, w->settling_time, w->final_error_norm), w->runs,
          arm(w->parameters));
    }
    const int n = static_cast<int>(e.samples.size());
    rows.push_back({e.simulation, spec.controller.value_or("none"), spec.observer.value_or("-"),
                    e.skipped ? "not run: " + *e.skipped
                    : spec.reference
                        ? std::string("- (follows a reference: below)")
                        : fmt::format("{:.1f} %", n > 0 ? 100.0 * e.succeeded / n : 0.0),
                    summary_text(e.settling_time, "{:.3f} / {:.3f} / {:.3f}"),
                    summary_text(e.peak_torque, "{:.4g} / {:.4g} / {:.4g}"),
                    e.certificate ? study::CertificateText(*e.certificate) : "-", worst, searched});
    if (s.robot) rows.back().erase(rows.back().begin() + 6);  // no certificate on a robot
  }
  std::vector<std::string> intervals;
  for (const auto& p : st.spec->parameters) {
    intervals.push_back(fmt::format("{} in [{:g}, {:g}]", p.name, p.min, p.max));
  }
  doc.Section("Robustness: each strategy on arms that are not quite the model");
  // What the certificate column means: the 2-link arm's polytopic model, or not made.
  const std::string certified =
      s.robot ? "Certified robust stability is of the 2-link arm's polytopic model: not made on "
                "an arm of n joints. "
              : "Certified robust stability: one Lyapunov matrix for every arm of the box at "
                "once, by LMIs on an exact polytopic embedding of the uncertain arm over the "
                "state box (sufficient conditions: 'not certified' is not 'unstable'; the region "
                "volume is in rad^2 rad^2/s^2). ";
  doc.Paragraph(fmt::format(
      "{} arms sampled ({}, seed {}) over {}; every run's controller and observer designed on "
      "the nominal arm, sample i the same arm in every run. A run succeeds when it finishes and "
      "its joint positions settle: each within 2 % of its initial error (at least 1e-3 rad) "
      "from some time to t_end; a natural response (no controller) is not sampled. Settling "
      "time [s] and peak torque [N m]: median / p95 / max over the arms on which the run "
      "succeeded. The local search is a compass search over the parameter box from "
      "the three worst samples: an arm at least as bad as each, not the proven worst. {}The "
      "figure robustness_settling draws the settling times' distributions. MuJoCo runs are not "
      "repeated here (armctl robustness runs them).",
      st.samples, scenario::ToString(st.spec->distribution), st.seed, fmt::join(intervals, ", "),
      certified));
  std::vector<std::string> header = {"run",
                                     "controller",
                                     "observer",
                                     "succeeded",
                                     "settling [s]",
                                     "peak |u| [N m]",
                                     "certified robust stability",
                                     "worst sampled arm",
                                     "worst arm of a local search"};
  if (s.robot) header.erase(header.begin() + 6);
  doc.Table(header, rows);
  AddTrackingDegradation(doc, st, nominal);
}

// The T* table: how slowly each strategy may sample.
std::vector<std::vector<std::string>> SampleTimeRows(
    const std::vector<study::SamplingEntry>& entries) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& e : entries) {
    std::string t_star, how;
    if (e.skipped) {
      t_star = "-";
      how = "not analysed: " + *e.skipped;
    } else if (e.design_sample_time) {
      t_star = fmt::format("{:g} ({})", *e.design_sample_time,
                           e.analysis->max_stable_sample_time ? "stable" : "UNSTABLE");
      how = "direct discrete design: its own period only";
    } else {
      const auto& a = *e.analysis;
      t_star = !a.max_stable_sample_time ? std::string("unstable at 1e-05")
               : a.stable_over_scan      ? fmt::format(">= {:.4g}", *a.max_stable_sample_time)
                                         : fmt::format("{:.4g}", *a.max_stable_sample_time);
      how = e.certified_scan.empty() ? "spectral radius of the exact sampled loop"
                                     : "discrete vertex LMIs (certificate)";
    }
    rows.push_back({e.name, t_star, how,
                    e.degraded_10pct_sample_time
                        ? fmt::format("{:.3g} on {}", *e.degraded_10pct_sample_time, *e.simulation)
                        : (e.simulation ? "not up to T*" : "-")});
  }
  return rows;
}

}  // namespace armctl::report::internal
