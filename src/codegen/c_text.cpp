#include "c_text.hpp"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "armctl/demand.hpp"

namespace armctl::codegen::internal {

std::string Literal(double v) {
  if (v == 0.0) return "0.0";                                      // and not "-0.0"
  if (std::isinf(v)) return v > 0.0 ? "HUGE_VAL" : "(-HUGE_VAL)";  // <math.h>: a joint unlimited
  std::string s = fmt::format("{:.17g}", v);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string Initializer(const Eigen::Ref<const Eigen::MatrixXd>& M, const std::string& indent) {
  const auto row = [&](Eigen::Index r) {
    std::string s = "{";
    for (Eigen::Index c = 0; c < M.cols(); ++c) s += (c ? ", " : "") + Literal(M(r, c));
    return s + "}";
  };
  if (M.cols() == 1) {
    std::string s = "{";
    for (Eigen::Index r = 0; r < M.rows(); ++r) s += (r ? ", " : "") + Literal(M(r, 0));
    return s + "}";
  }
  std::string s = "{";
  for (Eigen::Index r = 0; r < M.rows(); ++r) s += (r ? ",\n" + indent + " " : "") + row(r);
  return s + "}";
}

std::string MatrixText(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  std::string s;
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    s += "  [";
    for (Eigen::Index c = 0; c < M.cols(); ++c) {
      s += fmt::format("{}{:>13.6g}", c ? " " : "", M(r, c));
    }
    s += "]\n";
  }
  return s;
}

std::string CommentSafe(std::string_view text) {
  std::string out;
  for (char c : text) {
    const bool printable = c == '\n' || (c >= ' ' && c <= '~');
    const char kept = printable ? c : '_';
    const char last = out.empty() ? '\0' : out.back();
    if ((kept == '/' && last == '*') || (kept == '*' && last == '/') ||
        (kept == '?' && last == '?')) {
      out += ' ';
    }
    out += kept;
  }
  return out;
}

std::string CommentLines(std::string_view text) {
  std::string out;
  std::istringstream lines{CommentSafe(text)};
  for (std::string line; std::getline(lines, line);) {
    out += line.empty() ? " *\n" : " * " + line + "\n";
  }
  return out;
}

std::string UnitText::Table(const std::string& table, const std::string& dims,
                            const Eigen::Ref<const Eigen::MatrixXd>& M) const {
  return fmt::format("static const {0}_real {0}_{1}{2} = {3};\n", name_, table, dims,
                     Initializer(M, "  "));
}

std::string UnitText::DoubleTable(const std::string& table, const std::string& dims,
                                  const Eigen::Ref<const Eigen::MatrixXd>& M) const {
  return fmt::format("static const double {0}_{1}{2} = {3};\n", name_, table, dims,
                     Initializer(M, "  "));
}

std::string UnitText::RuleTable(const std::string& table,
                                const std::vector<Eigen::MatrixXd>& mats) const {
  ARMCTL_DEMAND(!mats.empty(), "RuleTable: no rules");
  std::string s = fmt::format("static const {0}_real {0}_{1}[{2}][{3}][{4}] = {{\n", name_, table,
                              mats.size(), mats[0].rows(), mats[0].cols());
  for (size_t i = 0; i < mats.size(); ++i) {
    s += "  " + Initializer(mats[i], "   ") + (i + 1 < mats.size() ? ",\n" : "\n");
  }
  return s + "};\n";
}

namespace {

// The Mustache spec's standalone lines: a line that holds only a section tag ({{#x}}, {{^x}}
// or {{/x}}) leaves no line in the output. Debian's kainjow 4.1 drops such a line only when the
// section is rendered (a false section leaves a blank line), so the templates' standalone tags
// are joined to the line after them before parsing.
std::string JoinStandaloneSectionTags(std::string_view text) {
  std::string out;
  size_t at = 0;
  while (at < text.size()) {
    size_t end = text.find('\n', at);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(at, end - at);
    const size_t first = line.find_first_not_of(" \t");
    const size_t last = line.find_last_not_of(" \t");
    const bool standalone =
        first != std::string_view::npos && line.size() >= first + 5 &&
        line.substr(first, 2) == "{{" &&
        (line[first + 2] == '#' || line[first + 2] == '^' || line[first + 2] == '/') &&
        line.substr(last - 1, 2) == "}}" && line.find("{{", first + 2) == std::string_view::npos;
    if (standalone && end < text.size()) {
      out += line.substr(first, last - first + 1);  // the tag, without its line
    } else {
      out += line;
      if (end < text.size()) out += '\n';
    }
    at = end + 1;
  }
  return out;
}

}  // namespace

std::string UnitText::Render(std::string_view template_name, TemplateData data) const {
  kainjow::mustache::mustache tmpl{JoinStandaloneSectionTags(CTemplate(template_name))};
  ARMCTL_DEMAND(tmpl.is_valid(),
                fmt::format("C template {}: {}", template_name, tmpl.error_message()));
  tmpl.set_custom_escape([](const std::string& s) { return s; });
  data.set("N", name_);
  std::string out = tmpl.render(data);
  ARMCTL_DEMAND(tmpl.is_valid(),
                fmt::format("C template {}: {}", template_name, tmpl.error_message()));
  return out;
}

}  // namespace armctl::codegen::internal
