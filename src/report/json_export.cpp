#include "armctl/report/json_export.hpp"

#include <cmath>

#include "armctl/io/json.hpp"
#include "armctl/report/brief_report.hpp"

namespace armctl::report {

namespace {

// A number, or null where it is not finite (an unexcited parameter's deviation).
nlohmann::json Finite(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

}  // namespace

nlohmann::json ToJson(const study::ControllerDesign& d) { return ToJson(study::Brief(d)); }

nlohmann::json ToJson(const study::ObserverDesign& d) { return ToJson(study::Brief(d)); }

namespace {

nlohmann::json Optional(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json ToJson(const sim::RunMetrics& m) {
  nlohmann::json settling = nlohmann::json::array(), iae = nlohmann::json::array(),
                 ise = nlohmann::json::array(), overshoot = nlohmann::json::array();
  // Every state (2n), the overshoot of the n positions.
  const size_t joints = static_cast<size_t>(m.peak_torque.size());
  for (size_t i = 0; i < m.states.size(); ++i) {
    settling.push_back(Optional(m.states[i].settling_time));
    iae.push_back(m.states[i].iae);
    ise.push_back(m.states[i].ise);
    if (i < joints) overshoot.push_back(Optional(m.states[i].overshoot_percent));
  }
  return {{"position_settling_time", Optional(m.position_settling_time)},
          {"position_band", io::VectorToJson(m.position_band)},
          {"final_position_error", io::VectorToJson(m.final_position_error)},
          {"settling_time", settling},
          {"overshoot_percent", overshoot},
          {"iae", iae},
          {"ise", ise},
          {"norm_settling_time", Optional(m.norm_settling_time)},
          {"control_energy", m.control_energy},
          {"peak_torque", io::VectorToJson(m.peak_torque)},
          {"peak_velocity", io::VectorToJson(m.peak_velocity)},
          {"time_at_velocity_limit", io::VectorToJson(m.time_at_velocity_limit)},
          {"estimation_settling_time", Optional(m.estimation_settling_time)},
          {"final_error_norm", m.final_error_norm},
          {"left_box_time", Optional(m.left_box_time)},
          {"rms_tracking_error", io::VectorToJson(m.rms_tracking_error)},
          {"peak_tracking_error", io::VectorToJson(m.peak_tracking_error)},
          {"saturation_fraction", m.saturation_fraction},
          {"torque_variation", io::VectorToJson(m.torque_variation)}};
}

nlohmann::json ToJson(const study::SimulationRun& run) {
  const sim::SimulationResult& r = run.result;
  nlohmann::json j = {{"status", study::ToString(study::StatusOf(run))},
                      {"status_text", study::StatusText(run)},
                      {"message", run.skipped ? *run.skipped : r.message},
                      {"end_time", r.end_time},
                      {"plant", scenario::ToString(run.spec->plant)},
                      {"controller", run.spec->controller.value_or("none")},
                      {"observer", run.spec->observer ? nlohmann::json(*run.spec->observer)
                                                      : nlohmann::json(nullptr)},
                      {"steps", r.steps},
                      {"rhs_evaluations", r.rhs_evaluations},
                      {"velocity_limit_switches", r.velocity_limit_switches},
                      {"final_state", nullptr},
                      {"metrics", nullptr}};
  // The limits the run had: its own or [actuators]'s (null: none).
  const sim::SimulationOptions& o = run.spec->options;
  const auto limit = [](const std::optional<Eigen::Vector2d>& v) {
    return v ? io::VectorToJson(*v) : nlohmann::json(nullptr);
  };
  // On a [robot] null per free joint (a joint its file gives no effort).
  const auto torque = run.spec->joint_torque_limit ? io::LimitToJson(run.spec->joint_torque_limit)
                                                   : limit(o.torque_limit);
  if (run.robot) {
    j["reference"] = run.spec->reference ? nlohmann::json(control::ToString(*run.spec->reference))
                                         : nlohmann::json(nullptr);
    j["left_travel"] = run.left_travel ? nlohmann::json{{"joint", run.left_travel->first},
                                                        {"time", run.left_travel->second}}
                                       : nlohmann::json(nullptr);
  }
  // An optimising controller's solver over the run (an MPC's QP per sample).
  if (const std::optional<sim::SolverReport>& q = r.solver) {
    j["solver"] = {{"steps", q->steps},
                   {"max_iterations", q->max_iterations},
                   {"max_solve_seconds", q->max_solve_seconds},
                   {"steps_at_iteration_limit", q->steps_at_iteration_limit},
                   {"steps_softened", q->steps_softened},
                   {"steps_stalled", q->steps_stalled},
                   {"steps_late", q->steps_late}};
  }
  j["limits"] = {{"torque_limit", torque},
                 {"velocity_limit", limit(o.velocity_limit)},
                 {"rate_limit", limit(o.rate_limit)}};
  if (study::Finished(run) && r.x.rows() > 0) {
    j["final_state"] = io::VectorToJson(r.x.bottomRows(1).transpose());
    if (run.metrics) j["metrics"] = ToJson(*run.metrics);
  }
  return j;
}

nlohmann::json ToJson(const study::SamplingEntry& e) {
  nlohmann::json scan = nlohmann::json::array();
  std::optional<double> t_max;
  std::string method = e.skipped ? "not analysed: " + *e.skipped : std::string();
  bool stable_over_scan = false;
  if (e.analysis) {
    for (const auto& [T, rho] : e.analysis->scan) scan.push_back({T, rho});
    for (const auto& [T, certified] : e.certified_scan) scan.push_back({T, certified});
    t_max = e.analysis->max_stable_sample_time;
    method = e.analysis->method;
    stable_over_scan = e.analysis->stable_over_scan;
  }
  return {{"controller", e.controller},
          {"observer", e.observer ? nlohmann::json(*e.observer) : nlohmann::json(nullptr)},
          {"max_stable_sample_time", Optional(t_max)},
          {"stable_over_scan", stable_over_scan},
          {"method", method},
          {"simulation", e.simulation ? nlohmann::json(*e.simulation) : nlohmann::json(nullptr)},
          {"continuous_settling_time", Optional(e.continuous_settling_time)},
          {"degraded_10pct_sample_time", Optional(e.degraded_10pct_sample_time)},
          {"design_sample_time", Optional(e.design_sample_time)},
          {"scan", scan}};
}

nlohmann::json ToJson(const study::PeriodStudy& st) {
  const auto run = [](const study::PeriodRun& r) -> nlohmann::json {
    return {{"sample_time", Optional(r.sample_time)},
            {"status", study::ToString(r.status)},
            {"settling_time", Optional(r.settling_time)},
            {"peak_torque", r.peak_torque}};
  };
  nlohmann::json sampled = nlohmann::json::array();
  for (const auto& r : st.sampled) sampled.push_back(run(r));
  return {{"simulation", st.simulation},
          {"plant", scenario::ToString(st.plant)},
          {"continuous", run(st.continuous)},
          {"sampled", sampled}};
}

namespace {

// An ellipsoid {x' P x <= level}, or an energy sublevel set (P null, level null when it is
// every state); "region" says which.
nlohmann::json CertifiedJson(const roa::Certificate& c, const model::Vector4d& box) {
  const double level = c.Level();
  nlohmann::json j = {
      {"region", c.region ? "ellipsoid" : "energy"},
      {"P", c.region ? io::MatrixToJson(c.region->P) : nlohmann::json(nullptr)},
      {"level", std::isfinite(level) ? nlohmann::json(level) : nlohmann::json(nullptr)},
      {"box", io::VectorToJson(box)},
      {"volume", c.Volume()},
      {"method", c.method},
      {"certificate", {{"min_eigenvalue", c.min_eigenvalue}, {"solves", c.solves}}}};
  if (c.energy) {
    j["whole_box"] = c.energy->whole_box;
    j["kp"] = io::VectorToJson(c.energy->V.kp);
  }
  return j;
}

// A linear MPC's terminal-set argument, of its prediction model (null: none; a level, bound and
// limit of null: nothing limits the DARE's law, every state certified).
nlohmann::json TerminalSetJson(const std::optional<control::MpcTerminalSet>& terminal_set,
                               int certified, int not_converged) {
  if (!terminal_set) return nullptr;
  const control::MpcTerminalSet& t = *terminal_set;
  const auto finite = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  };
  const bool unbounded = std::isinf(t.level);
  return {{"of", "the prediction model"},
          {"level", finite(t.level)},
          {"limited_by", unbounded ? nlohmann::json() : nlohmann::json(t.limited_by)},
          {"stage_bound", unbounded ? nlohmann::json() : finite(t.stage_bound)},
          {"certified_cost", finite(t.certified_cost)},
          {"samples_certified", certified},
          {"certified_not_converged", not_converged}};
}

}  // namespace

nlohmann::json ToJson(const study::RoaEntry& e, const study::RoaOptions& o) {
  const int n = static_cast<int>(e.samples.size());
  const auto certified = [&](const std::optional<roa::Certificate>& c) {
    return c ? CertifiedJson(*c, e.certified_box) : nlohmann::json(nullptr);
  };
  return {{"controller", e.controller},
          {"observer", e.observer ? nlohmann::json(*e.observer) : nlohmann::json(nullptr)},
          {"center", io::VectorToJson(e.center)},
          {"certified", certified(e.certified)},
          {"reason", e.certified ? nlohmann::json(nullptr) : nlohmann::json(e.reason)},
          {"riccati_level", certified(e.riccati_level)},
          {"terminal_set",
           TerminalSetJson(e.terminal_set, e.model_certified, e.model_certified_unconverged)},
          {"sampled",
           {{"samples", n},
            {"grid", o.grid},
            {"converged", e.converged},
            {"fraction", n > 0 ? nlohmann::json(static_cast<double>(e.converged) / n)
                               : nlohmann::json(nullptr)},
            {"seed", o.seed},
            {"t_end", o.t_end},
            {"plant", scenario::ToString(o.plant)},
            {"box", io::VectorToJson(e.box)}}},
          {"certified_violations", e.certified_violations},
          {"certify_seconds", e.certify_seconds},
          {"sample_seconds", e.sample_seconds}};
}

nlohmann::json ToJson(const study::RobotRegion& r, const study::RoaOptions& o) {
  const int n = static_cast<int>(r.samples.size());
  return {{"controller", r.controller},
          {"observer", r.observer ? nlohmann::json(*r.observer) : nlohmann::json()},
          {"center", io::VectorToJson(r.center)},
          {"certified", nullptr},
          {"reason", r.certified_reason},
          {"riccati_level", nullptr},
          {"terminal_set",
           TerminalSetJson(r.terminal_set, r.model_certified, r.model_certified_unconverged)},
          {"sampled",
           {{"samples", n},
            {"grid", 0},
            {"converged", r.converged},
            {"fraction", n > 0 ? nlohmann::json(static_cast<double>(r.converged) / n)
                               : nlohmann::json(nullptr)},
            {"seed", o.seed},
            {"t_end", o.t_end},
            {"plant", scenario::ToString(o.plant)},
            {"box", io::VectorToJson(r.box)}}},
          {"certified_violations", 0},
          {"certify_seconds", 0.0},
          {"sample_seconds", r.sample_seconds}};
}

nlohmann::json ToJson(const study::RobustnessStudy& study) {
  const auto optional = [](const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  const auto summary = [](const study::MetricSummary& m) -> nlohmann::json {
    if (m.count == 0)
      return {{"count", 0}, {"median", nullptr}, {"p95", nullptr}, {"max", nullptr}};
    return {{"count", m.count}, {"median", m.median}, {"p95", m.p95}, {"max", m.max}};
  };
  nlohmann::json out = nlohmann::json::object();
  for (const study::RobustnessEntry& e : study.entries) {
    const int n = static_cast<int>(e.samples.size());
    nlohmann::json worst = nullptr;
    if (e.worst >= 0) {
      const study::RobustnessSample& w = e.samples[static_cast<size_t>(e.worst)];
      nlohmann::json parameters = nlohmann::json::object();
      for (size_t k = 0; k < study.spec->parameters.size(); ++k) {
        parameters[study.spec->parameters[k].name] =
            study.parameters[static_cast<size_t>(e.worst)][k];
      }
      worst = {{"sample", w.index},
               {"parameters", std::move(parameters)},
               {"status", study::ToString(w.status)},
               {"settling_time", optional(w.settling_time)},
               {"final_error_norm", optional(w.final_error_norm)}};
    }
    out[e.simulation] = {
        {"samples", n},
        {"succeeded", e.succeeded},
        {"success_rate", n > 0 ? static_cast<double>(e.succeeded) / n : 0.0},
        {"runs_not_optimal", e.runs_not_optimal},
        {"seed", study.seed},
        {"skipped", e.skipped ? nlohmann::json(*e.skipped) : nlohmann::json(nullptr)},
        {"metrics",
         {{"settling_time", summary(e.settling_time)},
          {"iae", summary(e.iae)},
          {"peak_torque", summary(e.peak_torque)},
          {"tracking_error",
           e.tracking_error.count > 0 ? summary(e.tracking_error) : nlohmann::json()}}},
        {"worst", std::move(worst)},
        {"worst_case", nullptr},
        {"certified_robust", nullptr},
        {"certificate", nullptr},
        {"certificate_reason", nullptr},
        {"certificate_seconds", nullptr}};
    if (const auto& c = e.certificate) {
      nlohmann::json& j = out[e.simulation];
      if (c->analysed) {
        j["certified_robust"] = c->certified;
        j["certificate_seconds"] = c->seconds;
      }
      if (c->found) {
        j["certificate"] = CertifiedJson(*c->found, c->box);
      } else {
        j["certificate_reason"] = c->reason;
      }
    }
    if (const auto& w = e.worst_case) {
      nlohmann::json parameters = nlohmann::json::object();
      for (size_t k = 0; k < study.spec->parameters.size(); ++k) {
        parameters[study.spec->parameters[k].name] = w->parameters[k];
      }
      out[e.simulation]["worst_case"] = {{"parameters", std::move(parameters)},
                                         {"status", study::ToString(w->status)},
                                         {"success", w->success},
                                         {"settling_time", optional(w->settling_time)},
                                         {"final_error_norm", optional(w->final_error_norm)},
                                         {"runs", w->runs},
                                         {"method", "compass search from the 3 worst samples"}};
    }
  }
  return out;
}

nlohmann::json ToJson(const ident::Identification& id) {
  nlohmann::json base = nlohmann::json::object();
  for (size_t i = 0; i < id.names.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    base[id.names[i]] = {{"value", id.value(k)}, {"std", Finite(id.std(k))}};
  }
  const auto joints = static_cast<double>(std::max<Eigen::Index>(1, id.residual_rms.size()));
  return {{"identification",
           {{"base_parameters", base},
            {"condition_number", Finite(id.condition_number)},
            {"residual_rms", std::sqrt(id.residual_rms.squaredNorm() / joints)},
            {"residual_rms_per_joint", io::VectorToJson(id.residual_rms)},
            {"samples", id.samples},
            {"half_window", id.half_windows.empty() ? 0 : id.half_windows.front()},
            {"ill_conditioned", id.ill_conditioned},
            {"flags", id.flags}}}};
}

nlohmann::json ToJson(const ident::Identification& id, const model::ArmParameters& like) {
  nlohmann::json out = ToJson(id);
  nlohmann::json& j = out["identification"];
  nlohmann::json plant = nlohmann::json::object();
  for (int i = 0; i < model::kBaseParameterCount; ++i) {
    const auto& info = model::BaseParameterInfos()[static_cast<size_t>(i)];
    j["base_parameters"][std::string(info.name)]["unit"] = info.unit;
    plant[std::string(info.name)] = id.value(i);
  }
  plant["l2"] = like.l2;
  plant["g"] = like.g;
  nlohmann::json arm = nullptr;
  if (id.arm) {
    arm = nlohmann::json::object();
    for (const auto& f : model::ArmParameterFields())
      arm[std::string(f.name)] = (*id.arm).*f.member;
  }
  j["plant"] = plant;
  j["arm"] = arm;
  return out;
}

nlohmann::json ToJson(const study::IdentificationStudy& st) {
  nlohmann::json truth = nlohmann::json::object(), z = nlohmann::json::object();
  bool within = true;
  for (int i = 0; i < model::kBaseParameterCount; ++i) {
    const std::string name(model::BaseParameterInfos()[static_cast<size_t>(i)].name);
    truth[name] = st.truth(i);
    z[name] = Finite(st.error_in_std(i));
    within = within && std::abs(st.error_in_std(i)) <= 3.0;
  }
  nlohmann::json arm = nlohmann::json::object();
  for (const auto& f : model::ArmParameterFields())
    arm[std::string(f.name)] = st.true_arm.*f.member;
  nlohmann::json runs = nlohmann::json::object();
  const auto run = [](const study::SimulationRun& r) {
    nlohmann::json j = ToJson(r);
    j["succeeded"] = study::RunSucceeded(r);
    return j;
  };
  for (const auto& c : st.runs) {
    runs[c.simulation] = {
        {"nominal", run(c.nominal)}, {"identified", run(c.identified)}, {"truth", run(c.truth)}};
  }
  return {{"true_arm", arm},
          {"truth", truth},
          {"error_in_std", z},
          {"within_3_std", within},
          {"tracking_error", {st.tracking_error(0), st.tracking_error(1)}},
          {"samples", st.data.t.size()},
          {"excitation",
           {{"condition_number", st.excitation.condition_number},
            {"duration", st.excitation.duration},
            {"periods", st.spec->periods},
            {"harmonics", st.excitation.trajectory.a.cols()},
            {"sample_time", st.excitation.sample_time}}},
          {"skipped", st.skipped ? nlohmann::json(*st.skipped) : nlohmann::json(nullptr)},
          {"simulations", runs}};
}

}  // namespace armctl::report
