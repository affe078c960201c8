#include "thesis_comparison.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <map>
#include <type_traits>

#include "armctl/io/json.hpp"
#include "armctl/linear/analysis.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/mujoco/mujoco_plant.hpp"
#include "armctl/study/closed_loop.hpp"
#include "thesis_reference.hpp"

namespace armctl::report::internal {

namespace {

// Two linear specs ask for the same design (the fuzzy kinds never compare with printed gains).
template <typename Spec>
bool SameLinearSpec(const Spec& a, const Spec& b) {
  if (a.at != b.at || a.kind.index() != b.kind.index()) return false;
  if (const auto* l = std::get_if<scenario::LqrSpec>(&a.kind)) {
    const auto& m = std::get<scenario::LqrSpec>(b.kind);
    return l->Q == m.Q && l->R == m.R && l->N.has_value() == m.N.has_value() &&
           (!l->N || *l->N == *m.N);
  }
  if (const auto* p = std::get_if<scenario::PlaceSpec>(&a.kind)) {
    return p->poles == std::get<scenario::PlaceSpec>(b.kind).poles;
  }
  return false;
}

// The gain of a design the scenario specifies exactly as the thesis does, or empty.
Eigen::MatrixXd ComparableGain(const scenario::Scenario& s, const study::DesignSet& designs,
                               const std::string& name) {
  static const scenario::Scenario thesis = scenario::ThesisScenario();
  if (const auto* spec = s.FindController(name)) {
    const auto* theirs = thesis.FindController(name);
    const auto* d = designs.FindController(name);
    if (theirs && SameLinearSpec(*spec, *theirs) && d && d->ok() && d->K()) return *d->K();
  }
  if (const auto* spec = s.FindObserver(name)) {
    const auto* theirs = thesis.FindObserver(name);
    const auto* d = designs.FindObserver(name);
    if (theirs && SameLinearSpec(*spec, *theirs) && d && d->ok() && d->luenberger()) {
      return d->luenberger()->L;
    }
  }
  return {};
}

std::string Eigenvalues(const Eigen::VectorXcd& e) {
  std::string out;
  for (Eigen::Index i = 0; i < e.size(); ++i) {
    out += i ? ", " : "";
    out += e(i).imag() == 0.0 ? fmt::format("{:.4f}", e(i).real())
                              : fmt::format("{:.4f}{:+.4f}j", e(i).real(), e(i).imag());
  }
  return out;
}

}  // namespace

bool HasThesisArm(const scenario::Scenario& s) {
  const model::ArmParameters table22;
  for (const model::ParameterField& f : model::ArmParameterFields()) {
    if (s.plant.*f.member != table22.*f.member) return false;
  }
  return true;
}

bool IsThesisScenario(const scenario::Scenario& s) { return s.name == "thesis" && HasThesisArm(s); }

Panel PanelOf(const scenario::Scenario& s, const scenario::SimulationSpec& spec) {
  static const std::map<std::string, std::string> kCaptions = {
      {"fig2_5", "Figure 2.5: Simulation of the system given by (2.22) and (2.23)"},
      {"fig3_2", "Figure 3.2: Trajectories of the closed-loop system without observer using LQR"},
      {"fig3_3",
       "Figure 3.3: Trajectories of the closed-loop system without observer using pole placement"},
      {"fig3_4", "Figure 3.4: Trajectories of the closed-loop system with observer using LQR"},
      {"fig3_5",
       "Figure 3.5: Trajectories of the closed-loop system with observer using pole placement"},
      {"fig3_6", "Figure 3.6: Trajectories of the closed-loop system without observer using LQR"},
      {"fig3_7",
       "Figure 3.7: Trajectories of the closed-loop system without observer using pole placement"},
      {"fig3_8", "Figure 3.8: Trajectories of the closed-loop system with observer using LQR"},
      {"fig3_9",
       "Figure 3.9: Trajectories of the closed-loop system with observer using pole placement"},
      {"fig4_3", "Figure 4.3: Trajectories of the closed-loop system"},
      {"fig5_2", "Figure 5.2: Trajectories of the closed-loop system without observer using LQR"},
      {"fig5_3", "Figure 5.3: Trajectories of the closed-loop system with observer using LQR"},
      {"fig5_4",
       "Figure 5.4: Trajectories of the closed-loop system without observer using pole placement"},
      {"fig5_5",
       "Figure 5.5: Trajectories of the closed-loop system with observer using pole placement"},
      {"fig5_6",
       "Figure 5.6: Trajectories of the closed-loop system without and with observer using TS "
       "fuzzy control"}};
  const std::string what =
      spec.controller ? fmt::format("controller {}", *spec.controller) : std::string("no input");
  const std::string loop = fmt::format("{}{}{}, {} plant", what, spec.observer ? ", observer " : "",
                                       spec.observer.value_or(""), scenario::ToString(spec.plant));
  const auto it = IsThesisScenario(s) ? kCaptions.find(spec.name.substr(0, 6)) : kCaptions.end();
  if (it == kCaptions.end()) return {fmt::format("Run {}: {}", spec.name, loop), loop};
  const char letter = spec.name.size() > 6 ? spec.name[6] : ' ';
  const std::string label = fmt::format("({}) {}", letter, loop);
  return {it->second + " " + label, label};
}

void AddModelSection(Document& doc, const scenario::Scenario& s) {
  const linear::ArmLinearization lin =
      linear::LinearizeAtConfiguration(s.plant, study::UprightConfiguration());
  const bool thesis = HasThesisArm(s);
  doc.Section(thesis ? "Model and linearisation (thesis 2.2, 3.1)" : "Model and linearisation");
  std::vector<std::vector<std::string>> rows;
  const Eigen::MatrixXd Ap = PrintedA(), Bp = PrintedB();
  for (int i = 2; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      rows.push_back(
          {fmt::format("A({},{})", i + 1, j + 1), fmt::format("{:.4f}", lin.sys.A(i, j))});
      if (thesis) rows.back().push_back(fmt::format("{}", Ap(i, j)));
    }
    for (int j = 0; j < 2; ++j) {
      rows.push_back(
          {fmt::format("B({},{})", i + 1, j + 1), fmt::format("{:.4f}", lin.sys.B(i, j))});
      if (thesis) rows.back().push_back(fmt::format("{}", Bp(i, j)));
    }
  }
  doc.Paragraph(thesis ? "The linearisation at the upright equilibrium (gravity included), next "
                         "to the thesis's (3.5), (3.6):"
                       : "The linearisation at the upright equilibrium (gravity included):");
  doc.Table(thesis ? std::vector<std::string>{"entry", "armctl", "thesis"}
                   : std::vector<std::string>{"entry", "armctl"},
            rows);
  const auto ctrb = linear::AnalyzeControllability(lin.sys.A, lin.sys.B);
  const auto obsv = linear::AnalyzeObservability(lin.sys.A, lin.sys.C);
  doc.Paragraph(fmt::format(
      "Eigenvalues of A: {}. Controllability and observability matrices have rank {} and {} of "
      "{} (smallest singular values {:.3g} and {:.3g}); the PBH test {} for controllability and "
      "{} for observability.",
      Eigenvalues(lin.sys.A.eigenvalues()), ctrb.rank.rank, obsv.rank.rank, lin.sys.states(),
      ctrb.rank.singular_values(ctrb.rank.singular_values.size() - 1),
      obsv.rank.singular_values(obsv.rank.singular_values.size() - 1),
      ctrb.pbh_passes ? "passes at every eigenvalue" : "fails at some eigenvalue",
      obsv.pbh_passes ? "passes at every eigenvalue" : "fails at some eigenvalue"));
}

void AddGainComparison(Document& doc, const scenario::Scenario& s, const study::DesignSet& designs,
                       nlohmann::json* summary) {
  if (!HasThesisArm(s)) return;
  std::vector<std::vector<std::string>> rows;
  nlohmann::json cmp = nlohmann::json::object();
  for (const auto& g : PrintedGains()) {
    const Eigen::MatrixXd ours = ComparableGain(s, designs, g.name);
    if (ours.size() != g.value.size()) continue;
    const double worst_abs = (ours - g.value).cwiseAbs().maxCoeff();
    const double rel = (ours - g.value).norm() / g.value.norm();
    std::string vals;
    for (Eigen::Index i = 0; i < ours.size(); ++i) {
      vals += fmt::format("{}{:.6g}", i ? " " : "", ours(i % ours.rows(), i / ours.rows()));
    }
    rows.push_back({g.label, fmt::format("{:.3g}", rel), fmt::format("{:.3g}", worst_abs), vals});
    cmp[g.label] = {{"relative_difference", rel},
                    {"largest_entry_difference", worst_abs},
                    {"printed", io::MatrixToJson(g.value)}};
  }
  if (rows.empty()) return;
  (*summary)["thesis_gain_comparison"] = cmp;
  doc.Section("Gains next to the thesis's printed ones (3.5)");
  doc.Paragraph(
      "Relative difference ||ours - printed||_F / ||printed||_F; the printed values have 2 "
      "decimals, some truncated, so differences up to 0.01 per entry are printing.");
  doc.Table({"gain", "relative difference", "largest entry difference", "armctl (column-major)"},
            rows);
}

std::string SweepComparison(const scenario::Scenario& s, const study::SweepResult& sweep) {
  if (!IsThesisScenario(s)) return {};
  const bool settles = sweep.best_pair && sweep.runs[*sweep.best_pair].settling_time;
  return fmt::format(
      "The thesis reports ({}, {}) as the best pair; it designed without an input bound, so its "
      "ranking rests on the gains its solver happened to return (see the TS-fuzzy designs). {}",
      kThesisBestPair[0], kThesisBestPair[1],
      settles ? "Some runs settle within the run: compare the best pair with the thesis's."
              : "No run settles within the run: a certified rate alpha below 1 guarantees only "
                "a factor e^-alpha on ||x|| per second, so the thesis's best pair is not "
                "reproduced.");
}

std::string MultibodyComparison(const scenario::Scenario& s) {
  if (!IsThesisScenario(s)) return {};
  // The TS-fuzzy designs the MuJoCo runs use, with their rates, read from the scenario.
  std::vector<std::string> used;
  for (const auto& spec : s.simulations) {
    if (spec.plant != scenario::PlantKind::kMujoco) continue;
    for (const auto& name : {spec.controller, spec.observer}) {
      if (!name) continue;
      std::optional<double> decay;
      if (const auto* c = s.FindController(*name)) {
        if (const auto* ts = std::get_if<scenario::TsPdcSpec>(&c->kind)) decay = ts->decay;
      } else if (const auto* o = s.FindObserver(*name)) {
        if (const auto* ts = std::get_if<scenario::TsObserverSpec>(&o->kind)) decay = ts->decay;
      }
      const std::string entry = fmt::format("{} (decay {:g})", *name, decay.value_or(0.0));
      if (decay && std::find(used.begin(), used.end(), entry) == used.end()) used.push_back(entry);
    }
  }
  return fmt::format(
      "The thesis found only alpha_cl = {}, alpha_obs = {} stable on its multibody model. The "
      "MuJoCo runs here use the TS-fuzzy designs {}.",
      kThesisMultibodyPair[0], kThesisMultibodyPair[1],
      used.empty() ? std::string("(none)") : fmt::format("{}", fmt::join(used, ", ")));
}

std::vector<std::string> Departures(const scenario::Scenario& s) {
  if (!IsThesisScenario(s)) return {};
  // Each departure is one paragraph split over lines: the adjacent literals are meant.
  // NOLINTBEGIN(bugprone-suspicious-missing-comma)
  return {
      "Kpp1 and Kpp2: the text pairs them with the wrong pole sets; armctl uses -5[10 10 1 1] for "
      "Kpp1 and -20[10 10 1 1] for Kpp2, as the printed gains and the appendix code require "
      "(docs/thesis-notes.md item 1).",
      fmt::format("The mass matrix uses lc2 throughout (appendix A's l2 makes M unsymmetric); "
                  "damping is d1 = {:g}, d2 = {:g} N m s/rad as in Table 2.2 (appendix C uses 10).",
                  s.plant.d1, s.plant.d2),
      "Equilibria: with q2 measured relative to link 1, only the hanging position (q1 = pi, q2 = "
      "0) is stable; the thesis's list in 3.1 calls [+-pi, +-pi] the stable one.",
      "Figure 2.5 (b): the text says x0 = [0, pi/2, 0, 0], the caption [pi/2, pi/2, 0, 0]: both "
      "are run (fig2_5b_text, fig2_5b). The figure shows the arm falling, so the natural "
      "response is of the full model with gravity, not of the compensated model (2.22).",
      "The velocity limit is a saturated integrator whose switches are located as events; "
      "smearing them changed fig3_6a by 4.5 rad/s.",
      "TS premise ranges are computed over the box; the printed ones (4.2) cannot be reproduced "
      "from the model. The thesis's 32-rule model approximates B(x); armctl also offers an exact "
      "16-rule model.",
      "The PDC LMIs without input bound leave the gains to the solver (the TS-fuzzy designs "
      "table); the report keeps that design for Figure 4.3 and uses a bounded design (input "
      "bound, initial-state condition just inside the box) for the sweep and the multibody runs. "
      "The printed initial state lies on the corner of the box, so no invariant ellipsoid "
      "inside the box contains it strictly.",
      "LMIs are solved with CSDP and checked by eigenvalues after every solve; lmilab's default "
      "accuracy is 1e-2 and it can report success on infeasible problems.",
      fmt::format("The multibody plant is MuJoCo {} instead of Simscape.",
                  mujoco::MujocoVersion())};
  // NOLINTEND(bugprone-suspicious-missing-comma)
}

}  // namespace armctl::report::internal
