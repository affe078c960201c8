// Behaviour unchanged: the designs (gains, poles, certificates) and the simulations (statuses,
// final states, metrics) of the thesis scenario equal a reference stored before a refactoring
// (tests/data/reference/thesis_design_simulate.json, from `design --json` and `simulate --json`
// at commit a451a8d), timings aside. Regenerate it only for a deliberate change of results, and
// say so in the commit.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "support/test_support.hpp"

namespace armctl {
namespace {

using nlohmann::json;

// Timings and output paths are not results.
json Strip(const json& j) {
  if (j.is_object()) {
    json out = json::object();
    for (const auto& [k, v] : j.items()) {
      if (k != "solve_time_s" && k != "csv") out[k] = Strip(v);
    }
    return out;
  }
  if (j.is_array()) {
    json out = json::array();
    for (const auto& v : j) out.push_back(Strip(v));
    return out;
  }
  return j;
}

// Numbers to 1e-9 relative (plus 1e-9 absolute near zero), everything else exactly; reports
// the first difference with its path.
void ExpectSame(const json& got, const json& want, const std::string& path, int* failures) {
  if (*failures > 20) return;
  const auto fail = [&](const std::string& why) {
    ++*failures;
    ADD_FAILURE() << path << ": " << why << " (got " << got.dump().substr(0, 200) << ", want "
                  << want.dump().substr(0, 200) << ")";
  };
  if (want.is_number() && got.is_number()) {
    const double a = got.get<double>(), b = want.get<double>();
    if (!(std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)) + 1e-9)) fail("differs");
    return;
  }
  if (got.type() != want.type()) return fail("different type");
  if (want.is_object()) {
    for (const auto& [k, v] : want.items()) {
      if (!got.contains(k)) {
        fail("missing key " + k);
        continue;
      }
      ExpectSame(got[k], v, path + "." + k, failures);
    }
    for (const auto& [k, v] : got.items()) {
      if (!want.contains(k)) fail("new key " + k);
    }
    return;
  }
  if (want.is_array()) {
    if (got.size() != want.size()) return fail("different length");
    for (size_t i = 0; i < want.size(); ++i) {
      ExpectSame(got[i], want[i], path + "[" + std::to_string(i) + "]", failures);
    }
    return;
  }
  if (got != want) fail("differs");
}

// The reference was made with OpenBLAS's Haswell kernels (its choice on the AMD EPYC of the
// time). Another CPU's kernels (SkylakeX on an AVX-512 Xeon) round differently: the LQR gains
// move in the 16th digit, which changes the integrator's step choices and so its counts, and
// the LMI solutions move by up to 18 % in a gain (the feasible set of an LMI is a set; CSDP's
// point in it depends on rounding), every certificate holding either way. The kernels are fixed
// here so that the comparison to 1e-9 tests armctl's code, not the machine's BLAS.
constexpr const char* kReferenceKernels = "OPENBLAS_CORETYPE=Haswell";

TEST(BehaviourReferenceTest, ThesisDesignsAndRunsAreUnchanged) {
  const json want = json::parse(testing::ReadText(
      testing::SourceDir() + "/tests/data/reference/thesis_design_simulate.json"));
  const auto dir = testing::MakeTempDir("behaviour");
  const auto design = testing::RunCliArgs({"design", "--json"}, dir, {kReferenceKernels});
  const auto simulate = testing::RunCliArgs({"simulate", "--json"}, dir, {kReferenceKernels});
  std::filesystem::remove_all(dir);
  ASSERT_EQ(design.exit_code, 0) << design.err;
  ASSERT_EQ(simulate.exit_code, 0) << simulate.err;
  int failures = 0;
  ExpectSame(Strip(json::parse(design.out)), want["design"], "design", &failures);
  ExpectSame(Strip(json::parse(simulate.out)), want["simulate"], "simulate", &failures);
  EXPECT_EQ(failures, 0);
}

}  // namespace
}  // namespace armctl
