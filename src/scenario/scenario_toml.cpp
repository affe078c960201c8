// The resolved scenario as TOML (`armctl scenario`): every default filled in, every string an
// escaped basic string, so that ParseScenario reads the text back to the same scenario.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <type_traits>
#include <variant>

#include "armctl/overloaded.hpp"
#include "armctl/scenario/scenario.hpp"
#include "strategies/scenario.hpp"
#include "toml_text.hpp"

namespace armctl::scenario {

namespace internal {
// A string as a TOML basic string: quotes, backslashes and every control character escaped,
// so no content can end the string or start a table (toml++ prints some strings as ''' literals,
// which a ''' inside ends).
std::string TomlValue(const std::string& value) {
  std::string out = "\"";
  for (const char ch : value) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (c < 0x20 || c == 0x7f) {
          out += fmt::format("\\u{:04X}", c);
        } else {
          out += ch;  // UTF-8 passes through: the parser has validated it
        }
    }
  }
  return out + "\"";
}

// A float as TOML in its shortest form that reads back to the same double (fmt's default),
// always with a decimal point or exponent so it stays a TOML float.
std::string TomlValue(double value) {
  std::string s = fmt::format("{}", value);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string VectorToToml(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + TomlValue(v(i));
  return out + "]";
}

// A matrix as TOML: its diagonal when it is diagonal, else rows.
std::string MatrixToToml(const Eigen::MatrixXd& M) {
  const bool diagonal = M.rows() == M.cols() && M.isDiagonal(0.0);
  std::string out = "[";
  if (diagonal) {
    for (Eigen::Index i = 0; i < M.rows(); ++i) out += (i ? ", " : "") + TomlValue(M(i, i));
  } else {
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      out += i ? ", [" : "[";
      for (Eigen::Index j = 0; j < M.cols(); ++j) out += (j ? ", " : "") + TomlValue(M(i, j));
      out += "]";
    }
  }
  return out + "]";
}

std::string PolesToToml(const Eigen::VectorXcd& poles) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    out += i ? ", " : "";
    out += poles(i).imag() == 0.0 ? TomlValue(poles(i).real())
                                  : fmt::format("\"{}{}{}j\"", poles(i).real(),
                                                poles(i).imag() < 0 ? "" : "+", poles(i).imag());
  }
  return out + "]";
}

}  // namespace internal

namespace {

using internal::MatrixToToml;
using internal::TomlValue;
using internal::VectorToToml;

// A [robot] run's torque limit as it is read: "none", or an entry per joint ("none" for +inf).
std::string JointLimitToToml(const std::optional<Eigen::VectorXd>& limit) {
  if (!limit) return TomlValue(std::string("none"));
  std::string out = "[";
  for (Eigen::Index i = 0; i < limit->size(); ++i) {
    const double v = (*limit)(i);
    out += (i ? ", " : "") + (std::isinf(v) ? TomlValue(std::string("none")) : TomlValue(v));
  }
  return out + "]";
}

template <typename Spec>
std::string SpecToToml(std::string_view table, const Spec& spec) {
  constexpr kinds::Role role =
      std::is_same_v<Spec, ControllerSpec> ? kinds::Role::kController : kinds::Role::kObserver;
  std::string out = fmt::format("\n[[{}]]\nname = {}\ntype = {}\n", table, TomlValue(spec.name),
                                TomlValue(spec.type()));
  // A kind designed at a configuration has `at` among its keys (its rules); the TS kinds are
  // designed on their model's box.
  const kinds::KindRules rules = std::visit(
      [](const auto& k) { return kinds::Rules(kinds::Tag<std::decay_t<decltype(k)>>{}, role); },
      spec.kind);
  if (std::find(rules.keys.begin(), rules.keys.end(), "at") != rules.keys.end()) {
    out += fmt::format("at = {}  # rad\n", VectorToToml(spec.at));
  }
  if (spec.sample_time) {
    out += fmt::format("sample_time = {}  # s: a direct discrete design\n",
                       TomlValue(*spec.sample_time));
    if constexpr (std::is_same_v<Spec, ObserverSpec>) {
      out += fmt::format("form = {}\n", TomlValue(linear::ToString(spec.form)));
    }
  }
  return out + std::visit([](const auto& k) { return kinds::ToToml(k); }, spec.kind);
}

// A digital controller's keys, after the simulation's own (the sensor table closes it).
std::string SensorToToml(const sim::SensorModel& m, std::string_view table) {
  return fmt::format(
      "[{}.sensor]\nq_resolution = {}  # rad\nnoise_std = {}\nseed = {}\nvelocity = {}\n", table,
      TomlValue(m.q_resolution), VectorToToml(m.noise_std), m.seed,
      TomlValue(std::string(sim::ToString(m.velocity))));
}

std::string SamplingToToml(const sim::Sampling& s) {
  return fmt::format("sample_time = {}  # s\ndelay = {}\n", TomlValue(s.sample_time),
                     s.delay_is_solve_time ? std::string("\"solve\"  # each sample's solve time")
                                           : TomlValue(s.delay) + "  # s") +
         SensorToToml(s.sensor, "simulation");
}

// Every field of an arm, one key per line with its unit.
std::string ParametersToToml(const model::ArmParameters& p) {
  std::string out;
  for (const model::ParameterField& field : model::ArmParameterFields()) {
    out += fmt::format("{} = {}  # {}, {}\n", field.name, TomlValue(p.*field.member), field.unit,
                       field.description);
  }
  return out;
}

// A run's limits as it has them: its values, or "none" where [actuators] gives one it does not
// have (its way out of the table).
std::string LimitsToToml(const sim::SimulationOptions& o, const std::optional<ActuatorSpec>& a) {
  std::string out;
  const auto limit = [&](const char* key, const std::optional<Eigen::Vector2d>& value,
                         bool inherited, const char* unit) {
    if (value) {
      out += fmt::format("{} = {}  # {}\n", key, VectorToToml(*value), unit);
    } else if (inherited) {
      out += fmt::format("{} = \"none\"\n", key);
    }
  };
  limit("torque_limit", o.torque_limit, a.has_value(), "N m");
  limit("velocity_limit", o.velocity_limit, a && a->velocity_limit, "rad/s");
  limit("rate_limit", o.rate_limit, a && a->rate_limit, "N m/s");
  return out;
}

// A file by its full path, so that the text read back from anywhere finds it.
std::string FullPath(const std::filesystem::path& path) {
  std::error_code error;
  std::filesystem::path full = std::filesystem::absolute(path, error);
  if (error) full = path;
  return full.lexically_normal().string();
}

// reference = { type = "quintic", to = [...], duration = T } (its start is x0's angles),
// { type = "sinusoid", ... } with its offset, or { type = "csv", file = "..." }.
std::string ReferenceToToml(const control::JointReference& reference) {
  return std::visit(
      Overloaded{
          [](const control::QuinticReference& r) {
            return fmt::format("reference = {{ type = \"quintic\", to = {}, duration = {} }}\n",
                               VectorToToml(r.to), TomlValue(r.duration));
          },
          [](const control::SinusoidReference& r) {
            return fmt::format(
                "reference = {{ type = \"sinusoid\", amplitude = {}, frequency = {}, "
                "offset = {} }}\n",
                VectorToToml(r.amplitude), VectorToToml(r.frequency), VectorToToml(r.offset));
          },
          [](const control::SplineReference& r) {
            return fmt::format("reference = {{ type = \"csv\", file = {} }}\n",
                               TomlValue(FullPath(r.source)));
          }},
      reference);
}

// disturbance = [{ joint = 1, start = S, duration = S, torque = T }, ...] (joint 1-based; a
// step has no duration), payload = { mass = M, start = S }.
std::string EventsToToml(const SimulationSpec& spec) {
  std::string out;
  if (!spec.disturbances.empty()) {
    std::string items;
    for (const sim::JointDisturbance& d : spec.disturbances) {
      items += fmt::format("{}{{ joint = {}, start = {}, {}torque = {} }}",
                           items.empty() ? "" : ", ", d.joint + 1, TomlValue(d.start),
                           std::isfinite(d.duration)
                               ? fmt::format("duration = {}, ", TomlValue(d.duration))
                               : std::string(),
                           TomlValue(d.torque));
    }
    out += fmt::format("disturbance = [{}]\n", items);
  }
  if (spec.payload) {
    out += fmt::format("payload = {{ mass = {}, start = {} }}\n", TomlValue(spec.payload->mass),
                       TomlValue(spec.payload->start));
  }
  return out;
}

std::string SimulationToToml(const SimulationSpec& spec, const std::optional<ActuatorSpec>& a,
                             bool robot) {
  const sim::SimulationOptions& o = spec.options;
  std::string out = fmt::format("\n[[simulation]]\nname = {}\nplant = {}\ncontroller = {}\n",
                                TomlValue(spec.name), TomlValue(ToString(spec.plant)),
                                TomlValue(spec.controller.value_or("none")));
  if (spec.observer) out += fmt::format("observer = {}\n", TomlValue(*spec.observer));
  if (spec.plant == PlantKind::kMujoco)
    out += fmt::format("mujoco_timestep = {}  # s\n", TomlValue(spec.mujoco_timestep));
  out += fmt::format("x0 = {}\n", VectorToToml(spec.x0));
  if (spec.observer) out += fmt::format("xhat0 = {}\n", VectorToToml(spec.xhat0));
  out += fmt::format("t_end = {}  # s\noutput_dt = {}  # s\n", TomlValue(o.t_end),
                     TomlValue(o.output_dt));
  if (robot) {
    out += fmt::format("rel_tol = {}\nabs_tol = {}\ntorque_limit = {}\n", TomlValue(o.rel_tol),
                       TomlValue(o.abs_tol), JointLimitToToml(spec.joint_torque_limit));
    if (spec.reference) out += ReferenceToToml(*spec.reference);
    out += EventsToToml(spec);
    if (o.sampling) out += SamplingToToml(*o.sampling);  // its sensor table closes the run
    return out;
  }
  if (o.integrator == sim::Integrator::kDopri5) {
    out += fmt::format(
        "integrator = \"dopri5\"\nrel_tol = {}\nabs_tol = {}\nmax_step = {}  # s, 0: "
        "none\n",
        TomlValue(o.rel_tol), TomlValue(o.abs_tol), TomlValue(o.max_step));
  } else {
    out += fmt::format("integrator = \"rk4\"\ndt = {}  # s\n", TomlValue(o.dt));
  }
  out += LimitsToToml(o, a);
  if (o.sampling) out += SamplingToToml(*o.sampling);
  if (spec.arm) out += "[simulation.arm]\n" + ParametersToToml(*spec.arm);
  return out;
}

std::string IdentificationToToml(const IdentificationSpec& id) {
  const ident::ExcitationLimits& l = id.limits;
  std::vector<std::string> limits;
  limits.reserve(3 * static_cast<size_t>(l.joints()));
  for (int j = 0; j < l.joints(); ++j) {
    limits.push_back(
        fmt::format("q{} = [{}, {}]", j + 1, TomlValue(l.q_min(j)), TomlValue(l.q_max(j))));
  }
  for (int j = 0; j < l.joints(); ++j) {
    limits.push_back(fmt::format("dq{} = {}", j + 1, TomlValue(l.qd_max(j))));
  }
  for (int j = 0; j < l.joints(); ++j) {
    limits.push_back(fmt::format("u{} = {}", j + 1, TomlValue(l.u_max(j))));
  }
  std::string out = fmt::format(
      "\n[identification]\nplant = {}\nmujoco_timestep = {}  # s\nduration = {}  # s\n"
      "harmonics = {}\nperiods = {}\nstarts = {}\nevaluations = {}\nsample_time = {}  # s\n"
      "tracking_bandwidth = {}  # rad/s\nlimits = {{ {} }}\n",
      TomlValue(ToString(id.plant)), TomlValue(id.mujoco_timestep), TomlValue(id.duration),
      id.harmonics, id.periods, id.starts, id.evaluations, TomlValue(id.sampling.sample_time),
      TomlValue(id.tracking_bandwidth), fmt::join(limits, ", "));
  out += SensorToToml(id.sampling.sensor, "identification");
  if (id.arm) out += "[identification.arm]\n" + ParametersToToml(*id.arm);
  return out;
}

// The [comparison] table as it was read (its defaults are the report's, not the table's).
std::string ComparisonToToml(const ComparisonSpec& c, bool uncertainty) {
  std::string out = "\n[comparison]\n";
  if (c.peak_torque) out += fmt::format("peak_torque = {}  # N m\n", VectorToToml(*c.peak_torque));
  if (c.sample_time) out += fmt::format("sample_time = {}  # s\n", TomlValue(*c.sample_time));
  if (c.min_success_rate) {
    out += fmt::format("min_success_rate = {}  # %\n", TomlValue(*c.min_success_rate));
  } else if (uncertainty) {
    out +=
        "# min_success_rate: not given, so the report applies 90 % (the default with "
        "[uncertainty])\n";
  }
  if (c.min_region_fraction) {
    out += fmt::format("min_region_fraction = {}  # %\n", TomlValue(*c.min_region_fraction));
  }
  if (!c.priority.empty()) {
    std::vector<std::string> keys;
    for (const auto& k : c.priority) keys.push_back(TomlValue(k));
    out += fmt::format("priority = [{}]\n", fmt::join(keys, ", "));
  }
  if (c.weights.empty()) out += fmt::format("tolerance = {}\n", TomlValue(c.tolerance));
  if (!c.weights.empty()) {
    std::vector<std::string> entries;
    for (const auto& [k, w] : c.weights) entries.push_back(fmt::format("{} = {}", k, TomlValue(w)));
    out += fmt::format("weights = {{ {} }}\n", fmt::join(entries, ", "));
  }
  return out;
}

}  // namespace

std::string ToToml(const Scenario& scenario) {
  std::string out;
  out += fmt::format("# armctl scenario, resolved (every default filled in)\n");
  out += fmt::format("name = {}\n", TomlValue(scenario.name));
  out += fmt::format("description = {}\n", TomlValue(scenario.description));
  if (const auto& r = scenario.robot) {
    const Eigen::Vector3d& g = r->chain.gravity;
    out += fmt::format("\n[robot]\n{} = {}\ngravity = [{}, {}, {}]  # m/s^2\n", r->format,
                       TomlValue(FullPath(r->path)), TomlValue(g(0)), TomlValue(g(1)),
                       TomlValue(g(2)));
  } else {
    out += "\n[plant]\n" + ParametersToToml(scenario.plant);
  }
  for (const ControllerSpec& spec : scenario.controllers) out += SpecToToml("controller", spec);
  for (const ObserverSpec& spec : scenario.observers) out += SpecToToml("observer", spec);
  if (const auto& a = scenario.actuators) {
    out += fmt::format("\n[actuators]\ntorque_limit = {}  # N m\n", VectorToToml(a->torque_limit));
    if (a->velocity_limit) {
      out += fmt::format("velocity_limit = {}  # rad/s\n", VectorToToml(*a->velocity_limit));
    }
    if (a->rate_limit) {
      out += fmt::format("rate_limit = {}  # N m/s\n", VectorToToml(*a->rate_limit));
    }
  }
  for (const SimulationSpec& spec : scenario.simulations) {
    out += SimulationToToml(spec, scenario.actuators, scenario.robot.has_value());
  }
  if (const auto& sw = scenario.sweep) {
    out += fmt::format("\n[sweep]\ncontroller = {}\n", TomlValue(sw->controller));
    if (sw->observer) out += fmt::format("observer = {}\n", TomlValue(*sw->observer));
    out += fmt::format(
        "controller_decay = {}  # from, to, step\nobserver_decay = {}\nplant = {}\n"
        "x0 = {}\nxhat0 = {}\nt_end = {}\n",
        VectorToToml(sw->controller_decay), VectorToToml(sw->observer_decay),
        TomlValue(ToString(sw->plant)), VectorToToml(sw->x0), VectorToToml(sw->xhat0),
        TomlValue(sw->options.t_end));
    out += LimitsToToml(sw->options, scenario.actuators);
  }
  if (const auto& u = scenario.uncertainty) {
    out += "\n[uncertainty]\n";
    for (const UncertainParameter& p : u->parameters) {
      out += fmt::format("{} = {{ min = {}, max = {} }}\n", p.name, TomlValue(p.min),
                         TomlValue(p.max));
    }
    out += fmt::format("distribution = {}\nsamples = {}\nseed = {}\n",
                       TomlValue(ToString(u->distribution)), u->samples, u->seed);
  }
  if (const auto& id = scenario.identification) out += IdentificationToToml(*id);
  if (const auto& roa = scenario.roa) {
    out += fmt::format("\n[roa]\nbox = {}  # q1, q2 [rad], dq1, dq2 [rad/s]\n",
                       VectorToToml(roa->box));
  }
  if (const auto& c = scenario.comparison) {
    out += ComparisonToToml(*c, scenario.uncertainty.has_value());
  }
  return out;
}

}  // namespace armctl::scenario
