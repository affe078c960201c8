#include "thesis_comparison.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <type_traits>

#include "armctl/io/json.hpp"
#include "armctl/linalg/decompositions.hpp"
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
  if (it == kCaptions.end()) {
    const std::string caption = fmt::format("Run {}: {}", spec.name, loop);
    return {caption, loop, caption};
  }
  const char letter = spec.name.size() > 6 ? spec.name[6] : ' ';
  const std::string label = fmt::format("({}) {}", letter, loop);
  return {it->second + " " + label, label, it->second};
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

std::vector<GainComparison> CompareGains(const scenario::Scenario& s,
                                         const study::DesignSet& designs) {
  std::vector<GainComparison> out;
  if (!HasThesisArm(s)) return out;
  for (const auto& g : PrintedGains()) {
    const Eigen::MatrixXd ours = ComparableGain(s, designs, g.name);
    if (ours.size() != g.value.size()) continue;
    out.push_back({g.label, g.value, ours, (ours - g.value).norm() / g.value.norm(),
                   (ours - g.value).cwiseAbs().maxCoeff()});
  }
  return out;
}

nlohmann::json GainComparisonJson(const std::vector<GainComparison>& gains) {
  nlohmann::json cmp = nlohmann::json::object();
  for (const GainComparison& g : gains) {
    cmp[g.label] = {{"relative_difference", g.relative_difference},
                    {"largest_entry_difference", g.largest_entry_difference},
                    {"printed", io::MatrixToJson(g.printed)}};
  }
  return cmp;
}

void AddGainComparison(Document& doc, const std::vector<GainComparison>& gains) {
  std::vector<std::vector<std::string>> rows;
  for (const GainComparison& g : gains) {
    std::string vals;
    for (Eigen::Index i = 0; i < g.ours.size(); ++i) {
      vals += fmt::format("{}{:.6g}", i ? " " : "", g.ours(i % g.ours.rows(), i / g.ours.rows()));
    }
    rows.push_back({g.label, fmt::format("{:.3g}", g.relative_difference),
                    fmt::format("{:.3g}", g.largest_entry_difference), vals});
  }
  if (rows.empty()) return;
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

namespace {

// The words' thresholds: "much faster" is a settling-time ratio of at least 1.5, "slightly"
// below it, "similar" (or "not remarkable") within 20 % of each other.
constexpr double kMuch = 1.5;
constexpr double kSimilar = 1.2;
// "Similar results" on two plants: positions within this much of each other over every run.
constexpr double kSamePlantRad = 0.01;

enum class Relation { kMuchFaster, kSlightlyFaster, kFaster, kSimilar };

// Which settling time a claim is checked on: the report's (the joint positions, each within
// 2 % of its initial error) or the thesis's (lsiminfo's 2 % of the peak of ||x||).
enum class SettlingOn { kPosition, kNorm };

// The thesis scenario's runs by name: settling time (+infinity when the run does not settle;
// nullopt when it is absent or did not finish), final error and peak torque.
class RunBook {
 public:
  RunBook(const std::vector<study::SimulationRun>& runs, SettlingOn settling)
      : runs_(runs), settling_(settling) {}

  std::optional<double> Settling(const std::string& name) const {
    const study::SimulationRun* run = Find(name);
    if (run == nullptr || !study::Finished(*run) || !run->metrics) return std::nullopt;
    constexpr double kNever = std::numeric_limits<double>::infinity();
    if (settling_ == SettlingOn::kPosition) {
      return run->metrics->position_settling_time.value_or(kNever);
    }
    // lsiminfo's, counted when the run also ends within 2 % of its initial error.
    constexpr double kBand = 0.02;
    const bool ends_near =
        run->metrics->final_error_norm <= kBand * (run->spec->x0 - run->target).norm();
    return run->metrics->norm_settling_time && ends_near ? *run->metrics->norm_settling_time
                                                         : kNever;
  }
  double EndTime(const std::string& name) const {
    const study::SimulationRun* run = Find(name);
    return run == nullptr ? 0.0 : run->spec->options.t_end;
  }
  // ||q(t_end) - q*|| on positions, ||x(t_end) - x*|| on lsiminfo's norm.
  std::optional<double> FinalError(const std::string& name) const {
    const study::SimulationRun* run = Find(name);
    if (run == nullptr || !run->metrics) return std::nullopt;
    return settling_ == SettlingOn::kPosition ? run->metrics->final_position_error.norm()
                                              : run->metrics->final_error_norm;
  }
  std::optional<double> Peak(const std::string& name) const {
    const study::SimulationRun* run = Find(name);
    if (run == nullptr || !run->metrics) return std::nullopt;
    return run->metrics->peak_torque.maxCoeff();
  }

 private:
  const study::SimulationRun* Find(const std::string& name) const {
    for (const auto& r : runs_) {
      if (r.spec->name == name) return &r;
    }
    return nullptr;
  }
  const std::vector<study::SimulationRun>& runs_;
  SettlingOn settling_;
};

std::string Seconds(double t) {
  return std::isinf(t) ? std::string("does not settle") : fmt::format("{:.3f} s", t);
}

// Run a relates to run b as the words say (a faster than b, or the two similar).
struct Pair {
  std::string a, b;
};

// How a's decay compares with b's: the ratio of the settling times (> 1: a is faster), or,
// when neither settles within its run, of the final errors ||x(t_end) - x*|| (the decay over
// the same horizon). nullopt when a run is absent or did not finish, or neither settles and
// their horizons differ.
struct Comparison {
  double ratio = 1.0;
  std::string numbers;
};
std::optional<Comparison> Compare(const RunBook& book, const Pair& p) {
  const auto ta = book.Settling(p.a), tb = book.Settling(p.b);
  if (!ta || !tb) return std::nullopt;
  if (std::isinf(*ta) && std::isinf(*tb)) {
    if (book.EndTime(p.a) != book.EndTime(p.b)) return std::nullopt;  // different horizons
    const double ea = *book.FinalError(p.a), eb = *book.FinalError(p.b);
    const double ratio =
        ea > 0.0 ? eb / ea : (eb > 0.0 ? std::numeric_limits<double>::infinity() : 1.0);
    return Comparison{ratio, fmt::format("neither settles; final error {} {:.3g}, {} {:.3g} "
                                         "(ratio {:.2f})",
                                         p.a, ea, p.b, eb, ratio)};
  }
  const double ratio = *tb / *ta;
  return Comparison{
      ratio, fmt::format(
                 "{} {}, {} {}{}", p.a, Seconds(*ta), p.b, Seconds(*tb),
                 std::isfinite(ratio) && ratio > 0.0 ? fmt::format(" (ratio {:.2f})", ratio) : "")};
}

bool Holds(Relation rel, double ratio) {
  switch (rel) {
    case Relation::kMuchFaster:
      return ratio >= kMuch;
    case Relation::kSlightlyFaster:
      return ratio > 1.0 && ratio < kMuch;
    case Relation::kFaster:
      return ratio > 1.0;
    case Relation::kSimilar:
      return ratio > 0.0 && std::max(ratio, 1.0 / ratio) <= kSimilar;
  }
  return false;
}

// One pair against the relation is a counterexample: contradicted. Else a pair that cannot be
// compared (a run absent or unfinished): not reproducible. Else reproduced.
std::pair<ClaimVerdict, std::string> Check(const RunBook& book, const std::vector<Pair>& pairs,
                                           Relation rel) {
  bool contradicted = false, incomparable = false;
  std::vector<std::string> numbers;
  for (const Pair& p : pairs) {
    const auto c = Compare(book, p);
    if (!c) {
      numbers.push_back(
          fmt::format("{} and {} cannot be compared (a run did not finish, or "
                      "neither settles and their durations differ)",
                      p.a, p.b));
      incomparable = true;
      continue;
    }
    numbers.push_back(c->numbers);
    contradicted = contradicted || !Holds(rel, c->ratio);
  }
  const ClaimVerdict verdict = contradicted   ? ClaimVerdict::kContradicted
                               : incomparable ? ClaimVerdict::kNotReproducible
                                              : ClaimVerdict::kReproduced;
  return {verdict, fmt::format("{}", fmt::join(numbers, "; "))};
}

Claim Checked(std::string where, std::string words, std::string test, const RunBook& book,
              const std::vector<Pair>& pairs, Relation rel) {
  auto [verdict, numbers] = Check(book, pairs, rel);
  return {std::move(where), std::move(words), std::move(test), verdict, std::move(numbers)};
}

// Figure 3.3: panel (a) faster than (b), by less than Figure 3.2's (a) over (b).
Claim LessRemarkable(const RunBook& book) {
  Claim c{"Figure 3.3",
          "We can notice a similar behavior in case of the system from Figure 3.3, however, the "
          "difference is not as remarkable as in the previous case.",
          "fig3_3a faster than fig3_3b, by a smaller ratio than fig3_2a over fig3_2b",
          ClaimVerdict::kNotReproducible, "a run did not finish"};
  const auto c2 = Compare(book, {"fig3_2a", "fig3_2b"});
  const auto c3 = Compare(book, {"fig3_3a", "fig3_3b"});
  if (!c2 || !c3) return c;
  c.verdict = c3->ratio > 1.0 && c3->ratio < c2->ratio ? ClaimVerdict::kReproduced
                                                       : ClaimVerdict::kContradicted;
  c.numbers = fmt::format("{}; against {}", c3->numbers, c2->numbers);
  return c;
}

// Section 3.5: Klqr1's effort is higher and it settles faster, with and without observer.
Claim LqrEffort(const RunBook& book) {
  auto c = Checked("Section 3.5",
                   "in case of the LQR control, when the Klqr1 gain vector is used, the control "
                   "effort is high due to high values of Klqr1, thus the system decays faster "
                   "(has smaller settling time) than in the case of the system where the Klqr2 "
                   "gain was used, in both cases (with and without observer).",
                   "peak torque of fig3_2a above fig3_2b's, and fig3_2a, fig3_4a faster than "
                   "fig3_2b, fig3_4b",
                   book, {{"fig3_2a", "fig3_2b"}, {"fig3_4a", "fig3_4b"}}, Relation::kFaster);
  const auto p1 = book.Peak("fig3_2a"), p2 = book.Peak("fig3_2b");
  if (!p1 || !p2) {
    c.verdict = ClaimVerdict::kNotReproducible;
    return c;
  }
  c.numbers += fmt::format("; peak |u| {:.4g} against {:.4g} N m", *p1, *p2);
  if (*p1 <= *p2 && c.verdict == ClaimVerdict::kReproduced) c.verdict = ClaimVerdict::kContradicted;
  return c;
}

// Chapter 5: "similar results" on the multibody plant: every validated run within kSamePlantRad.
Claim SameOnMultibody(const std::vector<study::ValidationEntry>& validation) {
  Claim c{"Chapter 5",
          "We have obtained similar results as in case of the analytically obtained models.",
          fmt::format("every run on MuJoCo within {:g} rad of the analytic model under the same "
                      "controller",
                      kSamePlantRad),
          ClaimVerdict::kNotReproducible, "no run was validated on MuJoCo"};
  double worst = 0.0;
  int runs = 0;
  for (const auto& e : validation) {
    if (!e.max_abs_diff) continue;
    ++runs;
    worst = std::max({worst, (*e.max_abs_diff)[0], (*e.max_abs_diff)[1]});
  }
  if (runs == 0) return c;
  c.verdict = worst <= kSamePlantRad ? ClaimVerdict::kReproduced : ClaimVerdict::kContradicted;
  c.numbers = fmt::format("largest position difference over {} runs: {:.3g} rad", runs, worst);
  return c;
}

}  // namespace

const char* ToString(ClaimVerdict v) {
  switch (v) {
    case ClaimVerdict::kReproduced:
      return "reproduced";
    case ClaimVerdict::kContradicted:
      return "contradicted";
    case ClaimVerdict::kNotReproducible:
      return "not reproducible";
  }
  return "not reproducible";
}

namespace {

// Every claim checked on one settling definition.
std::vector<Claim> ClaimsOn(const RunBook& book,
                            const std::vector<study::ValidationEntry>& validation) {
  const std::string much = fmt::format("settling-time ratio of at least {:g}", kMuch);
  const std::string slightly = fmt::format("settling-time ratio between 1 and {:g}", kMuch);
  const std::string similar =
      fmt::format("settling times within {:.0f} % of each other", 100.0 * (kSimilar - 1.0));
  std::vector<Claim> claims;
  claims.push_back(Checked("Figure 3.2",
                           "in case of the system from subfigure (a) [Klqr1] the decay rate is "
                           "much faster than in the case of the system from subfigure (b) [Klqr2]",
                           "fig3_2a faster than fig3_2b: " + much, book, {{"fig3_2a", "fig3_2b"}},
                           Relation::kMuchFaster));
  claims.push_back(LessRemarkable(book));
  claims.push_back(
      Checked("Figures 3.4, 3.5",
              "we can see how the observer slows the dynamics of the system [...] "
              "Figure 3.5 shows, how the observer slows the dynamics of both systems",
              "fig3_2a faster than fig3_4a (the thesis: hard to see in (b)), and fig3_3a, fig3_3b "
              "faster than fig3_5a, fig3_5b",
              book, {{"fig3_2a", "fig3_4a"}, {"fig3_3a", "fig3_5a"}, {"fig3_3b", "fig3_5b"}},
              Relation::kFaster));
  claims.push_back(LqrEffort(book));
  claims.push_back(Checked("Section 3.5",
                           "The system response in case of pole placement control is similar "
                           "using either of the two gains Kpp1 and Kpp2 when comparing alike "
                           "systems (with or without observer).",
                           "fig3_3a and fig3_3b, fig3_5a and fig3_5b: " + similar, book,
                           {{"fig3_3a", "fig3_3b"}, {"fig3_5a", "fig3_5b"}}, Relation::kSimilar));
  claims.push_back(Checked("Figure 3.6",
                           "in case of the system from subfigure (a) the decay rate is slightly "
                           "faster than in the case of the system from subfigure (b)",
                           "fig3_6a faster than fig3_6b: " + slightly, book,
                           {{"fig3_6a", "fig3_6b"}}, Relation::kSlightlyFaster));
  claims.push_back(Checked("Figure 3.8",
                           "The effect introduced by the observer is not remarkable in terms of "
                           "decay rate.",
                           "fig3_8a beside fig3_6a and fig3_8b beside fig3_6b: " + similar, book,
                           {{"fig3_6a", "fig3_8a"}, {"fig3_6b", "fig3_8b"}}, Relation::kSimilar));
  claims.push_back(Checked("Figure 3.9",
                           "figure 3.9 shows, how the observer slows the dynamics of both systems",
                           "fig3_7a faster than fig3_9a and fig3_7b faster than fig3_9b", book,
                           {{"fig3_7a", "fig3_9a"}, {"fig3_7b", "fig3_9b"}}, Relation::kFaster));
  claims.push_back(Checked("Section 3.6",
                           "Both control techniques, however, perform slightly better in terms of "
                           "decay rate on the linear system than on the nonlinear one, since they "
                           "were designed for the linear system.",
                           "each gain faster on the linear plant (fig3_2, fig3_3) than on the "
                           "nonlinear one (fig3_6, fig3_7)",
                           book,
                           {{"fig3_2a", "fig3_6a"},
                            {"fig3_2b", "fig3_6b"},
                            {"fig3_3a", "fig3_7a"},
                            {"fig3_3b", "fig3_7b"}},
                           Relation::kFaster));
  claims.push_back(Checked("Figure 4.3",
                           "the settling time of the system without observer is slightly less, "
                           "than that of with observer.",
                           "fig4_3a faster than fig4_3b: " + slightly, book,
                           {{"fig4_3a", "fig4_3b"}}, Relation::kSlightlyFaster));
  claims.push_back({"Section 4.6",
                    fmt::format("alpha_cl = {}, alpha_obs = {} gave the best settling time",
                                kThesisBestPair[0], kThesisBestPair[1]),
                    "the sweep's best pair", ClaimVerdict::kNotReproducible,
                    "the thesis's PDC LMIs have no input bound, so its gains (and any ranking "
                    "by settling time) are the ones its solver happened to return; armctl's "
                    "sweep is of a bounded design (the decay-rate sweep section)"});
  claims.push_back(Checked("Figures 5.2, 5.4",
                           "in case of the system from subfigure (a) the decay rate is much "
                           "faster compared to the system from subfigure (b)",
                           "fig5_2a faster than fig5_2b and fig5_4a faster than fig5_4b: " + much,
                           book, {{"fig5_2a", "fig5_2b"}, {"fig5_4a", "fig5_4b"}},
                           Relation::kMuchFaster));
  claims.push_back(Checked("Figure 5.3",
                           "we can see how the observer slows the dynamics of the system",
                           "fig5_2a faster than fig5_3a and fig5_2b faster than fig5_3b", book,
                           {{"fig5_2a", "fig5_3a"}, {"fig5_2b", "fig5_3b"}}, Relation::kFaster));
  claims.push_back(Checked("Figure 5.6",
                           "the effect of the observer [...] is beneficial, providing no "
                           "vibration, and smaller settling time",
                           "fig5_6b (with observer) faster than fig5_6a", book,
                           {{"fig5_6b", "fig5_6a"}}, Relation::kFaster));
  claims.push_back({"Chapter 5",
                    fmt::format("only alpha_cl = {}, alpha_obs = {} were found stable on the "
                                "multibody model",
                                kThesisMultibodyPair[0], kThesisMultibodyPair[1]),
                    "a search of the stable pairs on MuJoCo", ClaimVerdict::kNotReproducible,
                    "stability at a pair depends on the gains the unbounded LMIs return (see "
                    "Section 4.6); armctl's MuJoCo runs use bounded designs"});
  claims.push_back(SameOnMultibody(validation));
  return claims;
}

// The claims that armctl's reading of the thesis decides: which printed gain is Kpp1 (the pole
// pairing) makes the placement's panels (a) and (b).
std::string PairingNote(const std::string& where) {
  if (where == "Figure 3.3") {
    return "decided by armctl's pole pairing (docs/thesis-notes.md item 1): with the text's "
           "pairing panels (a) and (b) swap";
  }
  if (where == "Figures 5.2, 5.4") {
    return "half decided by armctl's pole pairing (docs/thesis-notes.md item 1): Figure 5.4's "
           "panels (a) and (b) swap with the text's pairing; Figure 5.2's (LQR) do not";
  }
  return "";
}

}  // namespace

std::vector<Claim> ThesisClaims(const scenario::Scenario& s,
                                const std::vector<study::SimulationRun>& runs,
                                const std::vector<study::ValidationEntry>& validation) {
  if (!IsThesisScenario(s)) return {};
  std::vector<Claim> claims = ClaimsOn(RunBook(runs, SettlingOn::kPosition), validation);
  const std::vector<Claim> on_norm = ClaimsOn(RunBook(runs, SettlingOn::kNorm), validation);
  for (size_t i = 0; i < claims.size(); ++i) {
    claims[i].note = PairingNote(claims[i].where);
    if (on_norm[i].verdict != claims[i].verdict) {
      claims[i].verdict_on_norm = on_norm[i].verdict;
      claims[i].numbers_on_norm = on_norm[i].numbers;
    }
  }
  return claims;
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
