#include "armctl/study/roa.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>

#include "armctl/study/closed_loop.hpp"

namespace armctl::study {

namespace {

using model::Vector4d;

// The box of a linear design's samples and certificate: the thesis's TS box.
const Vector4d kLinearBox(0.5, 0.5, 3.5, 3.5);
constexpr int kMaxSamples = 1'000'000;
constexpr int kMaxGrid = 1001;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::vector<const scenario::ControllerSpec*> Selected(const scenario::Scenario& s,
                                                      const RoaOptions& o) {
  for (const auto& name : o.only) {
    if (s.FindController(name) == nullptr) {
      throw std::invalid_argument(fmt::format("no controller named '{}'", name));
    }
  }
  std::vector<const scenario::ControllerSpec*> out;
  for (const auto& c : s.controllers) {
    if (o.only.empty() || std::find(o.only.begin(), o.only.end(), c.name) != o.only.end()) {
      out.push_back(&c);
    }
  }
  return out;
}

void RequireOptions(const RoaOptions& o) {
  if (!(o.samples >= 0 && o.samples <= kMaxSamples)) {
    throw std::invalid_argument(
        fmt::format("samples: must be in [0, {}] (got {})", kMaxSamples, o.samples));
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

// The limits a controller runs under: those of the first simulation that runs it.
const scenario::SimulationSpec* FirstRun(const scenario::Scenario& s, const std::string& name) {
  for (const auto& sim : s.simulations) {
    if (sim.controller == name) return &sim;
  }
  return nullptr;
}

// Stage 1: the certified set of one controller (or why there is none).
void Certify(const model::ArmParameters& arm, const ControllerDesign& c, roa::ArmLimits limits,
             RoaEntry* e) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!c.ok()) {
    e->reason = "no design: " + c.message();
    return;
  }
  if (c.sample_time) {
    e->reason = "a direct discrete design: the certificate is of continuous-time loops";
    return;
  }
  roa::Certificate cert;
  if (const FuzzyDesignOn* f = c.fuzzy()) {
    e->box = f->ts_model->box();
    limits.box = e->box;
    cert = roa::CertifyPdc(*f->ts_model, f->fuzzy.F, limits, FuzzyLmiOptions());
  } else {
    e->box = limits.box;
    if (!c.linearization.x0.isZero()) {
      e->reason =
          fmt::format("designed at q = [{:g}, {:g}]: regions are certified about upright only",
                      c.linearization.x0(0), c.linearization.x0(1));
      return;
    }
    cert = roa::CertifyStateFeedback(arm, *c.K(), limits, {});
    if (const auto* lqr = std::get_if<control::LqrResult>(&c.result)) {
      roa::Certificate level = roa::CertifyLevel(arm, *c.K(), lqr->P, limits);
      if (level.ok()) e->riccati_level = std::move(level);
    }
  }
  if (cert.ok()) {
    e->certified = std::move(cert);
  } else {
    e->reason = cert.message;
  }
  e->certify_seconds = Seconds(t0);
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
bool KeptCertificate(const sim::SimulationResult& r, const roa::Ellipsoid& E) {
  if (!r.ok() || r.t.size() < 2) return false;
  const auto V = [&](Eigen::Index k) {
    const Vector4d x = r.x.row(k).transpose();
    return x.dot(E.P * x);
  };
  const double v0 = V(0), slack = 1e-9 * std::max(v0, E.level) + 1e-15;
  for (Eigen::Index k = 1; k < r.t.size(); ++k) {
    if (V(k) > v0 + slack) return false;
  }
  return v0 <= slack || V(r.t.size() - 1) < v0;
}

// Where a finished run ended, and when ||x - center|| last entered the radius.
void Classify(const sim::SimulationResult& r, const Vector4d& center, double radius, RoaSample* s) {
  if (!r.ok() || r.t.size() < 2) {
    s->outcome = RoaOutcome::kDiverged;
    return;
  }
  Eigen::Index last_outside = -1;
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    if ((r.x.row(k).transpose() - center).norm() > radius) last_outside = k;
  }
  if (last_outside + 1 >= r.t.size()) {
    s->outcome = RoaOutcome::kNotConverged;
    return;
  }
  s->outcome = RoaOutcome::kConverged;
  s->time_to_converge = last_outside < 0 ? 0.0 : r.t(last_outside + 1);
}

// Stage 2: every sample simulated (one shared loop on the analytic plant; MuJoCo's plant has
// state, so one loop per sample there).
void Sample(const scenario::Scenario& s, const ControllerDesign& c,
            const scenario::SimulationSpec* first, const RoaOptions& o, RoaEntry* e) {
  const auto t0 = std::chrono::steady_clock::now();
  // The design's operating point: upright for the TS kinds, its linearisation point else.
  const Vector4d center = c.fuzzy() != nullptr ? Vector4d::Zero() : c.linearization.x0;
  e->samples = InitialStates(center, e->box, o);
  sim::SimulationOptions so;
  so.t_end = o.t_end;
  so.output_dt = o.t_end / 300.0;
  if (first != nullptr) {
    so.velocity_limit = first->options.velocity_limit;
    so.torque_limit = first->options.torque_limit;
  }
  const LoopRequest request{o.plant, 1e-4, &c, nullptr};
  MujocoModelCache mujoco;
  std::optional<BuiltLoop> shared;
  if (o.plant == scenario::PlantKind::kNonlinear) shared = BuildLoop(s.plant, request, &mujoco);
  ParallelFor(e->samples.size(), o.threads, [&](size_t i) {
    RoaSample& sample = e->samples[i];
    const auto run = [&](const BuiltLoop& loop) {
      const sim::SimulationResult r = sim::Simulate(loop.View(sample.x0, Vector4d::Zero()), so);
      Classify(r, center, o.converged_radius, &sample);
      if (e->certified) {
        const roa::Ellipsoid& E = *e->certified->region;
        sample.inside_certified = sample.x0.dot(E.P * sample.x0) <= E.level;
        if (sample.inside_certified) sample.kept_certificate = KeptCertificate(r, E);
      }
    };
    if (shared) {
      run(*shared);
    } else {
      run(BuildLoop(s.plant, request, &mujoco));
    }
  });
  for (const RoaSample& sample : e->samples) {
    e->converged += sample.outcome == RoaOutcome::kConverged;
    e->certified_violations += !sample.kept_certificate;
  }
  e->sample_seconds = Seconds(t0);
}

}  // namespace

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

std::vector<RoaEntry> AnalyseRegions(const scenario::Scenario& s, const RoaOptions& o,
                                     DesignSet* designs) {
  RequireOptions(o);
  const std::vector<const scenario::ControllerSpec*> selected = Selected(s, o);
  designs->controllers.resize(selected.size());
  ParallelFor(selected.size(), o.threads,
              [&](size_t i) { designs->controllers[i] = DesignController(s.plant, *selected[i]); });
  std::vector<RoaEntry> entries(selected.size());
  for (size_t i = 0; i < selected.size(); ++i) {
    const ControllerDesign& c = designs->controllers[i];
    RoaEntry& e = entries[i];
    e.controller = c.name;
    const scenario::SimulationSpec* first = FirstRun(s, c.name);
    roa::ArmLimits limits;
    limits.box = kLinearBox;
    if (first != nullptr) {
      limits.torque_limit = first->options.torque_limit;
      limits.velocity_limit = first->options.velocity_limit;
    }
    Certify(s.plant, c, limits, &e);
    if (e.box.isZero()) e.box = c.fuzzy() ? c.fuzzy()->ts_model->box() : kLinearBox;
    if (c.ok()) Sample(s, c, first, o, &e);
  }
  return entries;
}

std::string RoaCsv(const std::vector<RoaEntry>& entries) {
  std::string out =
      "controller,q1,q2,dq1,dq2,grid,outcome,time_to_converge,inside_certified,kept_certificate\n";
  for (const RoaEntry& e : entries) {
    for (const RoaSample& s : e.samples) {
      fmt::format_to(std::back_inserter(out), "{},{},{},{},{},{},{},{},{},{}\n", e.controller,
                     s.x0(0), s.x0(1), s.x0(2), s.x0(3), s.on_grid ? 1 : 0, ToString(s.outcome),
                     s.time_to_converge ? fmt::format("{}", *s.time_to_converge) : "",
                     s.inside_certified ? 1 : 0, s.kept_certificate ? 1 : 0);
    }
  }
  return out;
}

}  // namespace armctl::study
