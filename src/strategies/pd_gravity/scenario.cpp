// The "pd-gravity" kind's keys: kp and kd (diagonal gains; on a [robot] a number or one per
// joint), or bandwidth (and damping), with the target q* its `at`.

#include "strategies/scenario.hpp"

#include "scenario/toml_text.hpp"

namespace armctl::scenario::kinds {

namespace {

// The largest PD gain, bandwidth and damping ratio a scenario may give: far beyond any arm's
// actuators, finite (a gain of 1e300 would overflow the loop's arithmetic).
constexpr double kMaxPdGain = 1e6;       // N m/rad, N m s/rad
constexpr double kMaxPdBandwidth = 1e4;  // rad/s
constexpr double kMaxPdDamping = 100.0;

std::optional<Eigen::Vector2d> ReadPdGain(TableReader& reader, const char* key) {
  const auto v = reader.NumberList(key, 2);
  if (!v) return std::nullopt;
  for (const double k : *v) {
    if (!(k > 0.0 && k <= kMaxPdGain)) {
      reader.Fail(key, fmt::format("each gain must be in (0, {:g}] (got {})", kMaxPdGain, k));
    }
  }
  return Eigen::Vector2d((*v)[0], (*v)[1]);
}

// A [robot]'s gains: a number (every joint) or one per joint.
std::optional<Eigen::VectorXd> ReadChainPdGain(TableReader& reader, const char* key,
                                               Eigen::Index n) {
  auto v = reader.NumberOrList(key, n, "one per joint");
  if (!v) return std::nullopt;
  for (const double k : *v) {
    if (!(k > 0.0 && k <= kMaxPdGain)) {
      reader.Fail(key, fmt::format("each gain must be in (0, {:g}] (got {})", kMaxPdGain, k));
    }
  }
  return v;
}

}  // namespace

KindRules Rules(Tag<PdGravitySpec>, Role /*role*/) {
  KindRules r{"pd-gravity", {"at", "kp", "kd", "bandwidth", "damping"}};
  r.any_arm = true;
  return r;
}

PdGravitySpec Read(TableReader& reader, Tag<PdGravitySpec>, const ReadContext& context) {
  if (context.discrete) {
    reader.Fail("sample_time",
                "\"pd-gravity\" is a continuous law: a simulation's sample_time runs it "
                "digitally");
  }
  PdGravitySpec spec;
  std::optional<Eigen::VectorXd> kp, kd;
  if (context.robot != nullptr) {
    kp = ReadChainPdGain(reader, "kp", context.joints);
    kd = ReadChainPdGain(reader, "kd", context.joints);
  } else {
    if (const auto g = ReadPdGain(reader, "kp")) kp = *g;
    if (const auto g = ReadPdGain(reader, "kd")) kd = *g;
  }
  const auto bandwidth = reader.Number("bandwidth");
  if (bandwidth && (kp || kd)) reader.Fail("bandwidth", "give kp and kd, or bandwidth, not both");
  if (bandwidth) {
    if (!(*bandwidth > 0.0 && *bandwidth <= kMaxPdBandwidth)) {
      reader.Fail("bandwidth",
                  fmt::format("must be in (0, {:g}] rad/s (got {})", kMaxPdBandwidth, *bandwidth));
    }
    spec.bandwidth = *bandwidth;
    if (const auto zeta = reader.Number("damping")) {
      if (!(*zeta > 0.0 && *zeta <= kMaxPdDamping)) {
        reader.Fail("damping", fmt::format("must be in (0, {:g}] (got {})", kMaxPdDamping, *zeta));
      }
      spec.damping = *zeta;
    }
    return spec;
  }
  if (!kp || !kd) {
    reader.Fail(kp ? "kd" : "kp", "required for type \"pd-gravity\" (or bandwidth)");
  }
  reader.Forbid("damping", "kp and kd (it goes with bandwidth)");
  if (context.robot != nullptr) {
    spec.chain_gains = control::ChainPdGains{*kp, *kd};
  } else {
    spec.gains = control::PdGains{Eigen::Vector2d(*kp), Eigen::Vector2d(*kd)};
  }
  return spec;
}

std::string ToToml(const PdGravitySpec& spec) {
  using internal::TomlValue;
  using internal::VectorToToml;
  if (spec.gains) {
    return fmt::format("kp = {}  # N m/rad\nkd = {}  # N m s/rad\n", VectorToToml(spec.gains->kp),
                       VectorToToml(spec.gains->kd));
  }
  if (spec.chain_gains) {
    return PerJointToml("kp", spec.chain_gains->kp, "N m/rad") +
           PerJointToml("kd", spec.chain_gains->kd, "N m s/rad");
  }
  return fmt::format("bandwidth = {}  # rad/s\ndamping = {}\n", TomlValue(spec.bandwidth),
                     TomlValue(spec.damping));
}

}  // namespace armctl::scenario::kinds
