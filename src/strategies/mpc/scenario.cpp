// The "mpc" kind's keys: sample_time (required: the MPC is digital by nature), horizon, Q and R
// (as an LQR's), an optional soft state_box with its soft_penalty, and max_iterations. Its
// torque limits are [actuators]'s, on a [robot] the file's efforts.

#include "strategies/scenario.hpp"

#include <algorithm>
#include <cmath>

#include "armctl/model/serial_chain.hpp"
#include "scenario/toml_text.hpp"

namespace armctl::scenario::kinds {

namespace {

constexpr int kMaxHorizon = 200;    // samples
constexpr int kMaxVariables = 400;  // horizon x joints: a 400 x 400 condensed Hessian
// With a soft state box (4 N n rows), about 4 (N n)^3 flops per projected Newton iteration:
// 100 variables keep a cold solve's ~100 iterations near 0.1 s, the 1000-iteration cap ~1 s.
constexpr int kMaxBoxedVariables = 100;
constexpr int kMaxQpIterations = 1000;    // per sample
constexpr int kDefaultQpIterations = 50;  // at least, without the key
constexpr double kMaxSoftPenalty = 1e12;  // a price of a squared violation, in Q's units
constexpr double kMaxBox = 1e3;           // rad, rad/s

// A whole number in [lo, hi] at `key`, or nullopt when absent.
std::optional<int> ReadCount(TableReader& reader, std::string_view key, int lo, int hi) {
  const auto v = reader.Number(key);
  if (!v) return std::nullopt;
  if (!(*v >= lo && *v <= hi && std::floor(*v) == *v)) {
    reader.Fail(key, fmt::format("must be a whole number in [{}, {}] (got {})", lo, hi, *v));
  }
  return static_cast<int>(*v);
}

}  // namespace

KindRules Rules(Tag<MpcSpec>, Role /*role*/) {
  KindRules r{"mpc", {"at", "Q", "R", "horizon", "state_box", "soft_penalty", "max_iterations"}};
  r.any_arm = true;
  return r;
}

namespace {

// The motors an MPC plans within: [actuators]'s on the 2-link [plant]; on a [robot] the file's
// efforts (as its runs take them without a torque_limit), none where no joint has one. A file
// that gives some joints an effort and not others is refused: the QP bounds every torque or
// none (its runs would clip some joints and leave the others free).
std::optional<Eigen::VectorXd> PlannedLimit(TableReader& reader, const ReadContext& context,
                                            std::string_view type) {
  if (context.robot == nullptr) {
    if (context.actuators == nullptr) return std::nullopt;
    return context.actuators->torque_limit;
  }
  Eigen::VectorXd out(context.joints);
  int without = 0, first_without = 0;
  for (int i = 0; i < context.joints; ++i) {
    const std::optional<double> effort =
        context.robot->joints[static_cast<size_t>(i)].limits.effort;
    out(i) = effort.value_or(0.0);
    if (!effort && without++ == 0) first_without = i;
  }
  if (without == context.joints) return std::nullopt;
  if (without > 0) {
    reader.Fail("type",
                fmt::format("\"{}\" plans within the robot file's efforts, and its "
                            "joint {} ('{}') has none ({} of {} joints without one): "
                            "give each joint its <limit effort> in the robot file",
                            type, first_without + 1,
                            model::PrintableText(
                                context.robot->joints[static_cast<size_t>(first_without)].name, 64),
                            without, context.joints));
  }
  return out;
}

}  // namespace

MpcSpec Read(TableReader& reader, Tag<MpcSpec>, const ReadContext& context) {
  return ReadMpcKeys(reader, context, "mpc");
}

MpcSpec ReadMpcKeys(TableReader& reader, const ReadContext& context, std::string_view type) {
  if (!context.discrete) {
    reader.Fail("sample_time",
                fmt::format("required for type \"{}\": the controller is digital, its period the "
                            "simulation's",
                            type));
  }
  MpcSpec spec;
  const auto horizon = ReadCount(reader, "horizon", 1, kMaxHorizon);
  if (!horizon) {
    reader.Fail("horizon", fmt::format("required for type \"{}\" (samples, e.g. 20)", type));
  }
  spec.horizon = *horizon;
  if (spec.horizon * context.joints > kMaxVariables) {
    reader.Fail("horizon",
                fmt::format("horizon x joints = {} x {} QP variables, more than the bound {}",
                            spec.horizon, context.joints, kMaxVariables));
  }
  auto Q = reader.SquareOrDiagonal("Q", context.states());
  if (!Q) reader.Fail("Q", fmt::format("required for type \"{}\"", type));
  RequireSymmetricDefinite(reader, "Q", *Q, false);
  auto R = reader.SquareOrDiagonal("R", context.inputs());
  if (!R) reader.Fail("R", fmt::format("required for type \"{}\"", type));
  RequireSymmetricDefinite(reader, "R", *R, true);
  spec.Q = std::move(*Q);
  spec.R = std::move(*R);
  if (const auto box = reader.NumberList("state_box", static_cast<size_t>(context.states()))) {
    for (const double b : *box) {
      if (!(b > 0.0 && b <= kMaxBox)) {
        reader.Fail("state_box",
                    fmt::format("every bound must be in (0, {:g}] (got {})", kMaxBox, b));
      }
    }
    spec.state_box = Eigen::Map<const Eigen::VectorXd>(box->data(), context.states());
    if (spec.horizon * context.joints > kMaxBoxedVariables) {
      reader.Fail("state_box",
                  fmt::format("with a soft box, horizon x joints must be at most {} (got {} x "
                              "{}): each Newton iteration of its QP costs about 4 (N n)^3 "
                              "flops, and a solve beyond it takes seconds",
                              kMaxBoxedVariables, spec.horizon, context.joints));
    }
  }
  if (const auto w = reader.Number("soft_penalty")) {
    if (!spec.state_box) reader.Fail("soft_penalty", "only with a state_box (the box it prices)");
    if (!(*w > 0.0 && *w <= kMaxSoftPenalty)) {
      reader.Fail("soft_penalty",
                  fmt::format("must be in (0, {:g}] (got {})", kMaxSoftPenalty, *w));
    }
    spec.soft_penalty = *w;
  } else if (spec.state_box) {
    reader.Fail("state_box",
                "needs soft_penalty: the price of a squared violation, in the units of Q");
  }
  // Without the key: room for a cold start, which fixes about one torque at its limit per
  // iteration of the QP (3 per variable, at least 50, at most the key's bound).
  const int variables = spec.horizon * context.joints;
  spec.max_iterations = std::clamp(3 * variables, kDefaultQpIterations, kMaxQpIterations);
  if (const auto n = ReadCount(reader, "max_iterations", 1, kMaxQpIterations)) {
    spec.max_iterations = *n;
  }
  spec.torque_limit = PlannedLimit(reader, context, type);
  if (context.actuators != nullptr) {
    spec.rate_limit_unplanned = context.actuators->rate_limit.has_value();
    spec.velocity_limit_unplanned = context.actuators->velocity_limit.has_value();
  }
  return spec;
}

std::string ToToml(const MpcSpec& spec) {
  using internal::MatrixToToml;
  using internal::VectorToToml;
  std::string out = fmt::format("horizon = {}\nQ = {}\nR = {}\nmax_iterations = {}\n", spec.horizon,
                                MatrixToToml(spec.Q), MatrixToToml(spec.R), spec.max_iterations);
  if (spec.state_box) {
    out += fmt::format("state_box = {}\nsoft_penalty = {}\n", VectorToToml(*spec.state_box),
                       internal::TomlValue(spec.soft_penalty));
  }
  return out;
}

}  // namespace armctl::scenario::kinds
