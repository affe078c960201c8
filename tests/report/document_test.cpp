// The report's two renderings: anchors, contents, collapsible sections and sortable tables in
// HTML, the same structure in Markdown, and the arm player's data kept inside its element.

#include "armctl/report/document.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "armctl/report/arm_player.hpp"

namespace armctl::report {
namespace {

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(DocumentTest, SectionsHaveUniqueAnchorsAndTheContentsLinksThem) {
  Document doc("t");
  doc.Section("Comparison", "comparison");
  doc.Table({"a", "b"}, {{"1", "x"}, {"2", "y"}});
  doc.Section("Model & linearisation (2.2)");
  doc.Paragraph("<b>not markup</b>");
  doc.Section("Model & linearisation (2.2)");
  doc.Embed("<div id=\"arm-player\"></div>", "The animation is in report.html.");
  const std::string html = doc.Html();
  const std::string md = doc.Markdown();
  for (const char* id : {"comparison", "model-linearisation-2-2", "model-linearisation-2-2-2"}) {
    EXPECT_EQ(Count(html, fmt::format("<details open class=\"section\" id=\"{}\">", id)), 1u) << id;
    EXPECT_EQ(Count(html, fmt::format("<a href=\"#{}\">", id)), 1u) << id;
    EXPECT_EQ(Count(md, fmt::format("(#{})", id)), 1u) << id;
    EXPECT_EQ(Count(md, fmt::format("<a id=\"{}\"></a>", id)), 1u) << id;
  }
  // Every section closed before the next; tables sortable with a head and a body; text escaped;
  // the embedded part verbatim in HTML and replaced in Markdown.
  EXPECT_EQ(Count(html, "<details"), Count(html, "</details>"));
  EXPECT_EQ(Count(html, "<table class=\"sortable\"><thead>"), 1u);
  EXPECT_EQ(Count(html, "</tbody></table>"), 1u);
  EXPECT_NE(html.find("&lt;b&gt;not markup&lt;/b&gt;"), std::string::npos);
  EXPECT_NE(html.find("<div id=\"arm-player\"></div>"), std::string::npos);
  EXPECT_EQ(md.find("arm-player"), std::string::npos);
  EXPECT_NE(md.find("The animation is in report.html."), std::string::npos);
  EXPECT_EQ(html.find(" src=\"http"), std::string::npos);
}

TEST(DocumentTest, FigureGroupsKeepTheirPanelsTogether) {
  Document doc("t");
  doc.Section("Figures");
  doc.FigureGroup("Figure 3.2: LQR", {{"figures/a.png", "(a) state", "PNG1"},
                                      {"figures/a_torque.png", "(a) torque", "PNG2"}});
  const std::string html = doc.Html();
  const size_t group = html.find("<div class=\"group\"><h3>Figure 3.2: LQR</h3>");
  ASSERT_NE(group, std::string::npos);
  const size_t end = html.find("</div></div>", group);
  EXPECT_EQ(Count(html.substr(group, end - group), "<figure>"), 2u);
  EXPECT_NE(html.find(Base64("PNG2")), std::string::npos);
  EXPECT_NE(doc.Markdown().find("### Figure 3.2: LQR\n\n![(a) state](figures/a.png)"),
            std::string::npos);
}

// A run's label that holds "</script>" cannot end the player's data element early: the JSON in
// the page parses back to the same label and angles.
TEST(ArmPlayerTest, DataStaysInsideItsElementAndParsesBack) {
  sim::SimulationResult r;
  r.t = Eigen::VectorXd::LinSpaced(5, 0.0, 0.4);
  r.x = Eigen::MatrixXd::Zero(5, 4);
  for (int k = 0; k < 5; ++k) r.x.row(k) << 0.1 * k + 1e-10 / 3, -0.2 * k, 0, 0;
  const model::ArmParameters arm;
  const std::string html =
      ArmPlayerHtml(arm, {{"run1", "x </script><script>alert(1)</script>", &r, true}});
  const std::string open = "<script type=\"application/json\" id=\"arm-data\">";
  const size_t from = html.find(open) + open.size();
  const size_t to = html.find("</script>", from);
  const nlohmann::json data = nlohmann::json::parse(html.substr(from, to - from));
  EXPECT_EQ(data["runs"][0]["label"], "x </script><script>alert(1)</script>");
  EXPECT_EQ(data["l1"], arm.l1);
  EXPECT_EQ(data["l2"], arm.l2);
  // A uniform grid is sent as (t0, dt, n); angles rounded to 1e-9 rad.
  EXPECT_EQ(data["runs"][0]["n"], 5);
  EXPECT_DOUBLE_EQ(data["runs"][0]["dt"].get<double>(), 0.1);
  for (int k = 0; k < 5; ++k) {
    EXPECT_NEAR(data["runs"][0]["q1"][k].get<double>(), r.x(k, 0), 5e-10);
    EXPECT_NEAR(data["runs"][0]["q2"][k].get<double>(), r.x(k, 1), 5e-10);
  }
  EXPECT_EQ(Count(html, "id=\"arm-player\""), 1u);
}

}  // namespace
}  // namespace armctl::report
