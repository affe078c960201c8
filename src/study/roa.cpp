#include "armctl/study/roa.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>

#include "armctl/cluster/archive.hpp"
#include "armctl/overloaded.hpp"
#include "armctl/study/closed_loop.hpp"
#include "armctl/study/strategies.hpp"
#include "messages.hpp"

namespace armctl::study {

namespace {

using model::Vector4d;

// The box of a linear design's samples and certificate: the thesis's TS box.
const Vector4d kLinearBox(0.5, 0.5, 3.5, 3.5);
constexpr int kMaxRegionSamples = 1'000'000;
constexpr int kMaxGrid = 1001;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// One entry to analyse: a controller alone, or a pair a simulation runs.
struct RoaCandidate {
  std::string name;
  const scenario::ControllerSpec* controller = nullptr;
  const scenario::ObserverSpec* observer = nullptr;  ///< null: feedback of the true state
  StrategyMotors motors;  ///< what its samples and certificate run under (MotorsOf)
};

// The strategies of RegionStrategies, with their specs.
std::vector<RoaCandidate> Candidates(const scenario::Scenario& s, const RoaOptions& o) {
  std::vector<RoaCandidate> out;
  for (const Strategy& st : RegionStrategies(s, o.only)) {
    out.push_back({st.name, s.FindController(st.controller),
                   st.observer ? s.FindObserver(*st.observer) : nullptr, MotorsOf(s, st)});
  }
  return out;
}

// Each controller and observer the strategies use, designed once (over the ranks: each rank
// its share, then every rank all of them).
void DesignStrategies(const scenario::Scenario& s, const std::vector<RoaCandidate>& strategies,
                      unsigned threads, const cluster::Cluster& cluster, DesignSet* designs) {
  std::vector<const scenario::ControllerSpec*> controllers;
  std::vector<const scenario::ObserverSpec*> observers;
  for (const RoaCandidate& st : strategies) {
    if (std::find(controllers.begin(), controllers.end(), st.controller) == controllers.end()) {
      controllers.push_back(st.controller);
    }
    if (st.observer != nullptr &&
        std::find(observers.begin(), observers.end(), st.observer) == observers.end()) {
      observers.push_back(st.observer);
    }
  }
  designs->controllers.resize(controllers.size());
  designs->observers.resize(observers.size());
  const std::vector<size_t> mine = cluster::JobsOf(controllers.size() + observers.size(), cluster);
  cluster::Phase(cluster, [&] {
    ParallelFor(mine.size(), threads, [&](size_t j) {
      const size_t i = mine[j];
      if (i < controllers.size()) {
        designs->controllers[i] =
            DesignController(s.plant, *controllers[i], s.uncertainty ? &*s.uncertainty : nullptr);
      } else {
        const size_t k = i - controllers.size();
        designs->observers[k] = DesignObserver(s.plant, *observers[k]);
      }
    });
  });
  ShareDesigns(cluster, designs);
}

void RequireOptions(const RoaOptions& o) {
  if (!(o.samples >= 0 && o.samples <= kMaxRegionSamples)) {
    throw std::invalid_argument(
        fmt::format("samples: must be in [0, {}] (got {})", kMaxRegionSamples, o.samples));
  }
  if (!(o.grid == 0 || (o.grid >= 2 && o.grid <= kMaxGrid))) {
    throw std::invalid_argument(
        fmt::format("grid: must be 0 or in [2, {}] (got {})", kMaxGrid, o.grid));
  }
  if (o.samples == 0 && o.grid == 0) throw std::invalid_argument("samples, grid: both are 0");
  if (!(o.t_end > 0.0 && o.t_end <= 100.0)) {
    throw std::invalid_argument(fmt::format("t_end: must be in (0, 100] s (got {})", o.t_end));
  }
  if (o.plant != scenario::PlantKind::kNonlinear && o.plant != scenario::PlantKind::kMujoco) {
    throw std::invalid_argument("plant: \"nonlinear\" or \"mujoco\"");
  }
}

// Stage 1: the certified set of one controller's state-feedback loop (or why there is none).
void Certify(const model::ArmParameters& arm, const ControllerDesign& c, roa::ArmLimits limits,
             RoaEntry* e) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!c.ok()) {
    e->reason = "no design: " + c.message();
    return;
  }
  const ControlLaw law = c.law();
  // An MPC is discrete by nature: its argument is the terminal set's (in the visit below).
  if (c.sample_time && !std::holds_alternative<MpcLaw>(law)) {
    e->reason = "a direct discrete design: the certificate is of continuous-time loops";
    return;
  }
  limits.box = e->certified_box;
  // The certificate each law has: vertex LMIs of a PDC or of linear feedback on the arm's
  // polytope (with the Riccati level set when there is a Riccati P), the energy function of PD
  // plus gravity.
  const std::optional<roa::Certificate> found = std::visit(
      Overloaded{[&](const AffineLaw& l) -> std::optional<roa::Certificate> {
                   if (!l.x0.isZero()) {
                     e->reason = fmt::format(
                         "designed at q = [{:g}, {:g}]: regions are certified about upright only",
                         l.x0(0), l.x0(1));
                     return std::nullopt;
                   }
                   if (const Eigen::MatrixXd* P = c.riccati_P()) {
                     roa::Certificate level = roa::CertifyLevel(arm, *l.K, *P, limits);
                     if (level.ok()) e->riccati_level = std::move(level);
                   }
                   return roa::CertifyStateFeedback(arm, *l.K, limits, {});
                 },
                 [&](const PdGravityLaw& l) -> std::optional<roa::Certificate> {
                   const control::PdGravityResult& pd = l.design->pd;
                   return roa::CertifyPdGravity(l.design->arm, pd.gains.kp, pd.gains.kd, pd.target,
                                                limits);
                 },
                 [&](const PdcLaw& l) -> std::optional<roa::Certificate> {
                   return roa::CertifyPdc(*l.design->ts_model, l.design->fuzzy.F, limits,
                                          FuzzyLmiOptions());
                 },
                 [&](const TrackingLawOf&) -> std::optional<roa::Certificate> {
                   e->reason =
                       "a model-based tracking law: no certified region (its region is "
                       "sampled)";
                   return std::nullopt;
                 },
                 [&](const MpcLaw& l) -> std::optional<roa::Certificate> {
                   e->reason =
                       l.linear != nullptr
                           ? "an MPC: the terminal-set argument certifies its prediction model, "
                             "not the arm (terminal_set); its region on the arm is sampled"
                           : "an NMPC: no certified region (the terminal-set argument is the "
                             "linear MPC's); its region is sampled";
                   if (l.linear != nullptr) e->terminal_set = control::TerminalSetOf(*l.linear);
                   return std::nullopt;
                 }},
      law);
  e->certify_seconds = Seconds(t0);
  if (!found) return;
  roa::Certificate cert = *found;
  if (cert.ok()) {
    e->certified = std::move(cert);
  } else {
    e->reason = cert.message;
  }
}

// Why a pair has no certificate of its own, or why it cannot run at all.
std::string PairReason(const RoaCandidate& st, const ObserverDesign& o) {
  if (!o.ok()) return fmt::format("no observer design: {}", o.message());
  return fmt::format(
      "observer-based loop: only the state-feedback loop is certified (entry '{}'); the "
      "estimation error x - xhat is not part of any certificate",
      st.controller->name);
}

// The initial states about the operating point `center`: the (q1, q2) grid at zero velocity,
// then seeded uniform states in the box.
std::vector<RoaSample> InitialStates(const Vector4d& center, const Vector4d& box,
                                     const RoaOptions& o) {
  std::vector<RoaSample> out;
  for (int i = 0; i < o.grid; ++i) {
    for (int j = 0; j < o.grid; ++j) {
      RoaSample s;
      s.x0 = center;
      s.x0(0) += box(0) * (-1.0 + 2.0 * i / (o.grid - 1));
      s.x0(1) += box(1) * (-1.0 + 2.0 * j / (o.grid - 1));
      s.on_grid = true;
      out.push_back(s);
    }
  }
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int n = 0; n < o.samples; ++n) {
    RoaSample s;
    for (int k = 0; k < 4; ++k) s.x0(k) = center(k) + box(k) * unit(rng);
    out.push_back(s);
  }
  return out;
}

// Whether a run from inside the certified set did what the certificate promises: V = x' P x
// never above its start (to rounding) and lower at the end.
bool KeptCertificate(const sim::SimulationResult& r, const roa::Certificate& certificate,
                     const Vector4d& center) {
  if (!r.ok() || r.t.size() < 2) return false;
  const auto V = [&](Eigen::Index k) {
    return certificate.Value(Vector4d(r.x.row(k).transpose() - center));
  };
  const double level = std::isfinite(certificate.Level()) ? certificate.Level() : 0.0;
  const double v0 = V(0), slack = 1e-9 * std::max(v0, level) + 1e-15;
  for (Eigen::Index k = 1; k < r.t.size(); ++k) {
    if (V(k) > v0 + slack) return false;
  }
  return v0 <= slack || V(r.t.size() - 1) < v0;
}

void Classify(const sim::SimulationResult& r, const Vector4d& center, double radius, RoaSample* s) {
  const RunEnd end = ClassifyRun(r, center, radius);
  s->outcome = end.outcome;
  s->time_to_converge = end.time_to_converge;
}

// Stage 2: this rank's share of the samples simulated (their initial states already in
// e->samples), the observer (for a pair) started at the operating point. One shared loop on
// the analytic plant; MuJoCo's plant has state, so one loop per sample there.
void Sample(const scenario::Scenario& s, const ControllerDesign& c, const ObserverDesign* obs,
            const StrategyMotors& motors, const RoaOptions& o, const std::vector<size_t>& mine,
            RoaEntry* e) {
  const auto t0 = std::chrono::steady_clock::now();
  sim::SimulationOptions so;
  so.t_end = o.t_end;
  so.output_dt = o.t_end / 300.0;
  so.velocity_limit = motors.velocity_limit;
  so.torque_limit = motors.torque_limit;
  if (const auto T = DesignPeriod(c, obs)) {
    so.sampling = sim::Sampling{*T, 0.0, {}};
    so.rate_limit = motors.rate_limit;
  }
  const LoopRequest request{o.plant, 1e-4, &c, obs};
  MujocoModelCache mujoco;
  std::optional<BuiltLoop> shared;
  if (o.plant == scenario::PlantKind::kNonlinear) shared = BuildLoop(s.plant, request, &mujoco);
  ParallelFor(mine.size(), o.threads, [&](size_t j) {
    RoaSample& sample = e->samples[mine[j]];
    const auto run = [&](const BuiltLoop& loop) {
      const sim::SimulationResult r = sim::Simulate(loop.View(sample.x0, e->center), so);
      Classify(r, e->center, o.converged_radius, &sample);
      if (e->certified) {
        sample.inside_certified = e->certified->Contains(sample.x0 - e->center);
        if (sample.inside_certified) {
          sample.kept_certificate = KeptCertificate(r, *e->certified, e->center);
        }
      }
      if (e->terminal_set) {
        sample.model_certified = control::TerminalSetCertifies(*std::get<MpcLaw>(c.law()).linear,
                                                               *e->terminal_set, sample.x0);
      }
    };
    if (shared) {
      run(*shared);
    } else {
      run(BuildLoop(s.plant, request, &mujoco));
    }
  });
  e->sample_seconds = Seconds(t0);
}

// Stage 3: the counts of an entry's samples.
void Count(RoaEntry* e) {
  for (const RoaSample& sample : e->samples) {
    e->converged += sample.outcome == RoaOutcome::kConverged;
    e->certified_violations += !sample.kept_certificate;
    e->model_certified += sample.model_certified;
    e->model_certified_unconverged +=
        sample.model_certified && sample.outcome != RoaOutcome::kConverged;
  }
}

// Whether an entry's loop runs at all (its designs succeeded).
bool Runs(const ControllerDesign& c, const ObserverDesign* obs) {
  return c.ok() && (obs == nullptr || obs->ok());
}

}  // namespace

RunEnd ClassifyRun(const sim::SimulationResult& r, const Eigen::VectorXd& center, double radius) {
  if (!r.ok() || r.t.size() < 2) return {RoaOutcome::kDiverged, std::nullopt};
  Eigen::Index last_outside = -1;
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    if ((r.x.row(k).transpose() - center).norm() > radius) last_outside = k;
  }
  if (last_outside + 1 >= r.t.size()) return {RoaOutcome::kNotConverged, std::nullopt};
  return {RoaOutcome::kConverged, last_outside < 0 ? 0.0 : r.t(last_outside + 1)};
}

const char* ToString(RoaOutcome outcome) {
  switch (outcome) {
    case RoaOutcome::kConverged:
      return "converged";
    case RoaOutcome::kNotConverged:
      return "not converged";
    case RoaOutcome::kDiverged:
      return "diverged";
  }
  return "?";
}

namespace {

// Rank 0 gets every rank's share of the entries' samples (their outcomes).
void GatherSamples(const cluster::Cluster& cluster, std::vector<RoaEntry>* entries) {
  cluster::GatherShares(cluster, [&](int rank, auto&& archive) {
    for (RoaEntry& e : *entries) {
      for (const size_t k : cluster::JobsOf(e.samples.size(), rank, cluster.size())) {
        archive(e.samples[k]);
      }
    }
  });
}

// An entry's designs, looked up.
struct EntryDesigns {
  const ControllerDesign* controller = nullptr;
  const ObserverDesign* observer = nullptr;  ///< null: the state-feedback loop
};

// Every entry analysed with the designs at hand: each rank certifies its share of the entries
// and every rank learns every certificate (a sample is checked against its entry's); then each
// rank runs its share of every entry's samples and rank 0 gathers them.
std::vector<RoaEntry> Analyse(const scenario::Scenario& s, const RoaOptions& o,
                              const std::vector<RoaCandidate>& strategies, const DesignSet& designs,
                              const cluster::Cluster& cluster) {
  std::vector<RoaEntry> entries(strategies.size());
  std::vector<EntryDesigns> found(strategies.size());
  std::vector<roa::ArmLimits> limits(strategies.size());
  // Stage 0: every entry's designs, centre and boxes (on every rank: cheap).
  for (size_t i = 0; i < strategies.size(); ++i) {
    const RoaCandidate& st = strategies[i];
    found[i].controller = designs.FindController(st.controller->name);
    found[i].observer = st.observer != nullptr ? designs.FindObserver(st.observer->name) : nullptr;
    if (found[i].controller == nullptr ||
        (st.observer != nullptr && found[i].observer == nullptr)) {
      throw std::invalid_argument(fmt::format("{}: not designed", st.name));
    }
    const ControllerDesign& c = *found[i].controller;
    RoaEntry& e = entries[i];
    e.name = st.name;
    e.controller = c.name;
    if (found[i].observer != nullptr) e.observer = found[i].observer->name;
    // About the state the law brings the arm to, in the box where the law is valid.
    e.center = c.operating_point();
    e.box = SampledBoxCoveringStarts(s, c.validity_box(), e.center);
    e.certified_box = CertifiedBox(s, c.validity_box());
    limits[i].torque_limit = st.motors.torque_limit;
    limits[i].velocity_limit = st.motors.velocity_limit;
    if (found[i].observer != nullptr) {
      e.reason = c.ok() ? PairReason(st, *found[i].observer) : "no design: " + c.message();
    }
  }
  // Stage 1: the certificates, each entry's on one rank, then on every rank.
  const std::vector<size_t> mine = cluster::JobsOf(entries.size(), cluster);
  cluster::Phase(cluster, [&] {
    for (const size_t i : mine) {
      if (found[i].observer == nullptr)
        Certify(s.plant, *found[i].controller, limits[i], &entries[i]);
    }
  });
  cluster::AllGatherShares(cluster, [&](int rank, auto&& archive) {
    for (const size_t i : cluster::JobsOf(entries.size(), rank, cluster.size())) {
      RoaEntry& e = entries[i];
      archive(e.certified, e.reason, e.riccati_level, e.terminal_set, e.certify_seconds);
    }
  });
  // Stage 2: the samples of every loop that runs, each entry's shared over the ranks.
  for (size_t i = 0; i < entries.size(); ++i) {
    RoaEntry& e = entries[i];
    if (Runs(*found[i].controller, found[i].observer)) {
      e.samples = InitialStates(e.center, e.box, o);
    }
  }
  cluster::Phase(cluster, [&] {
    for (size_t i = 0; i < entries.size(); ++i) {
      if (entries[i].samples.empty()) continue;
      Sample(s, *found[i].controller, found[i].observer, strategies[i].motors, o,
             cluster::JobsOf(entries[i].samples.size(), cluster), &entries[i]);
    }
  });
  GatherSamples(cluster, &entries);
  // Stage 3: the counts, where every sample is.
  if (cluster.root()) {
    for (RoaEntry& e : entries) Count(&e);
  }
  return entries;
}

}  // namespace

std::vector<RoaEntry> AnalyseRegions(const scenario::Scenario& s, const RoaOptions& o,
                                     DesignSet* designs, const cluster::Cluster& cluster) {
  scenario::RequireTwoLinkArm(s, "regions of attraction");
  RequireOptions(o);
  const std::vector<RoaCandidate> strategies = Candidates(s, o);
  DesignStrategies(s, strategies, o.threads, cluster, designs);
  return Analyse(s, o, strategies, *designs, cluster);
}

std::vector<RoaEntry> AnalyseRegions(const scenario::Scenario& s, const RoaOptions& o,
                                     const DesignSet& designs, const cluster::Cluster& cluster) {
  scenario::RequireTwoLinkArm(s, "regions of attraction");
  RequireOptions(o);
  return Analyse(s, o, Candidates(s, o), designs, cluster);
}

Vector4d SampledBox(const scenario::Scenario& s, const std::optional<Vector4d>& validity_box) {
  return s.roa ? s.roa->box : validity_box.value_or(kLinearBox);
}

Vector4d SampledBoxCoveringStarts(const scenario::Scenario& s,
                                  const std::optional<Vector4d>& validity_box,
                                  const Vector4d& center) {
  Vector4d box = SampledBox(s, validity_box);
  if (s.roa || validity_box) return box;
  for (const Eigen::VectorXd& x0 : CommonInitialStates(s)) {
    box = box.cwiseMax(1.1 * (x0 - center).cwiseAbs());
  }
  return box;
}

Vector4d CertifiedBox(const scenario::Scenario& s, const std::optional<Vector4d>& validity_box) {
  const Vector4d box = SampledBox(s, validity_box);
  return validity_box ? Vector4d(box.cwiseMin(*validity_box)) : box;
}

std::string RoaCsv(const std::vector<RoaEntry>& entries) {
  std::string out =
      "controller,q1,q2,dq1,dq2,grid,outcome,time_to_converge,inside_certified,kept_certificate,"
      "observer\n";
  for (const RoaEntry& e : entries) {
    for (const RoaSample& s : e.samples) {
      fmt::format_to(std::back_inserter(out), "{},{},{},{},{},{},{},{},{},{},{}\n", e.controller,
                     s.x0(0), s.x0(1), s.x0(2), s.x0(3), s.on_grid ? 1 : 0, ToString(s.outcome),
                     s.time_to_converge ? fmt::format("{}", *s.time_to_converge) : "",
                     s.inside_certified ? 1 : 0, s.kept_certificate ? 1 : 0,
                     e.observer.value_or(""));
    }
  }
  return out;
}

}  // namespace armctl::study
