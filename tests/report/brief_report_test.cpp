// A design's brief report and its two renderings: the JSON holds every keyed fact under its key
// with the value the design has (re-read from the design's own result, not from the report),
// the text one line per labelled fact; every kind of the thesis scenario and of a discrete one.

#include "armctl/report/brief_report.hpp"

#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include "armctl/io/json.hpp"
#include "armctl/report/json_export.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "support/test_support.hpp"

namespace armctl::report {
namespace {

// The lines of `text`.
std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The number of text lines a fact takes: a matrix's label line and its rows, else one.
size_t TextLines(const study::BriefFact& f) {
  if (f.label.empty()) return 0;
  if (const auto* M = std::get_if<Eigen::MatrixXd>(&f.value)) return 1 + M->rows();
  return 1;
}

void ExpectRenderingsFollowTheFacts(const study::BriefReport& b) {
  SCOPED_TRACE(b.name);
  const nlohmann::json j = ToJson(b);
  std::set<std::string> keys = {"type", "warnings"};
  for (const auto& f : b.facts) {
    if (!f.key.empty()) keys.insert(f.key);
  }
  std::set<std::string> got;
  for (const auto& [k, v] : j.items()) got.insert(k);
  EXPECT_EQ(got, keys);
  EXPECT_EQ(j["type"], b.type);

  const std::vector<std::string> lines = Lines(ToText(b));
  size_t expected = 1 + b.warnings.size();
  for (const auto& f : b.facts) expected += TextLines(f);
  EXPECT_EQ(lines.size(), expected) << ToText(b);
  EXPECT_EQ(lines[0].rfind(b.role + " '" + b.name + "' (" + b.type, 0), 0u) << lines[0];
  for (const auto& f : b.facts) {
    if (f.label.empty()) continue;
    bool found = false;
    for (const auto& l : lines) found = found || l.rfind("  " + f.label, 0) == 0;
    EXPECT_TRUE(found) << f.label;
  }
  for (const auto& l : lines) EXPECT_EQ(l.find("nan"), std::string::npos) << l;
}

void ExpectEveryDesignReported(const scenario::Scenario& s) {
  const study::DesignSet designs = study::DesignAll(s);
  for (const auto& d : designs.controllers) {
    ASSERT_TRUE(d.ok()) << d.name;
    ExpectRenderingsFollowTheFacts(study::Brief(d));
    const nlohmann::json j = ToJson(d);
    EXPECT_EQ(j["stable"], d.stable);
    EXPECT_EQ(j["pole_plane"], d.sample_time ? "z" : "s");
    // A linear gain's JSON is the gain the loop runs, to the bit.
    if (const Eigen::MatrixXd* K = d.K()) {
      EXPECT_EQ(io::MatrixFromJson(j["K"]), *K) << d.name;
      EXPECT_EQ(j["closed_loop_poles"].size(), static_cast<size_t>(d.closed_loop_poles()->size()));
    }
    if (const study::FuzzyDesignOn* f = d.pdc()) {
      EXPECT_EQ(j["F"].size(), f->fuzzy.F.size());
      EXPECT_EQ(io::MatrixFromJson(j["F"][0]), Eigen::MatrixXd(f->fuzzy.F[0]));
      EXPECT_EQ(j["rules"], f->ts_model->rules());
      EXPECT_EQ(j["gain_bound"].is_null(), !f->fuzzy.gain_bound.has_value());
    }
  }
  for (const auto& d : designs.observers) {
    ASSERT_TRUE(d.ok()) << d.name;
    ExpectRenderingsFollowTheFacts(study::Brief(d));
    const nlohmann::json j = ToJson(d);
    if (const control::ObserverDesign* l = d.luenberger()) {
      EXPECT_EQ(io::MatrixFromJson(j["L"]), l->L) << d.name;
    }
    EXPECT_EQ(j.contains("form"), d.sample_time.has_value()) << d.name;
  }
}

TEST(BriefReportTest, EveryThesisDesign) { ExpectEveryDesignReported(scenario::ThesisScenario()); }

TEST(BriefReportTest, EveryDiscreteDesign) {
  ExpectEveryDesignReported(
      scenario::LoadScenarioFile(testing::SourceDir() + "/scenarios/digital.toml"));
}

// A null fact (a bound not asked for) is JSON null and, unlabelled, not in the text, labelled
// "none" without its unit; a labelled matrix is its rows.
TEST(BriefReportTest, NullAndMatrixFacts) {
  study::BriefReport b;
  b.role = "controller";
  b.name = "c";
  b.type = "made";
  b.Add("bound", "", study::BriefValue());
  b.Add("M", "M", Eigen::MatrixXd(Eigen::MatrixXd::Identity(3, 2)), 2);
  b.Add("gain", "gain", 2.5).unit = "N m/rad";
  b.Add("limit", "torque limit", study::BriefValue()).unit = "N m";  // no value: no unit
  b.warnings = {"w"};
  const nlohmann::json j = ToJson(b);
  EXPECT_TRUE(j["bound"].is_null());
  EXPECT_EQ(io::MatrixFromJson(j["M"]), Eigen::MatrixXd::Identity(3, 2));
  EXPECT_EQ(ToText(b),
            "controller 'c' (made)\n"
            "  M (3x2):\n"
            "  1.00 0.00\n"
            "  0.00 1.00\n"
            "  0.00 0.00\n"
            "  gain: 2.5 N m/rad\n"
            "  torque limit: none\n"
            "  warning: w\n");
}

}  // namespace
}  // namespace armctl::report
