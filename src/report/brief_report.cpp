#include "armctl/report/brief_report.hpp"

#include <fmt/format.h>

#include "armctl/io/json.hpp"
#include "armctl/linear/analysis.hpp"
#include "armctl/overloaded.hpp"

namespace armctl::report {

namespace {

nlohmann::json ValueToJson(const study::BriefValue& value);

nlohmann::json RecordToJson(const study::BriefRecord& record) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& f : record) {
    if (!f.key.empty()) j[f.key] = ValueToJson(f.value);
  }
  return j;
}

nlohmann::json ValueToJson(const study::BriefValue& value) {
  return std::visit(
      Overloaded{[](std::monostate) { return nlohmann::json(nullptr); },
                 [](bool v) { return nlohmann::json(v); }, [](int v) { return nlohmann::json(v); },
                 [](double v) { return nlohmann::json(v); },
                 [](const std::string& v) { return nlohmann::json(v); },
                 [](const std::vector<std::string>& v) { return nlohmann::json(v); },
                 [](const Eigen::VectorXd& v) { return io::VectorToJson(v); },
                 [](const Eigen::VectorXcd& v) { return io::ComplexVectorToJson(v); },
                 [](const Eigen::MatrixXd& M) { return io::MatrixToJson(M); },
                 [](const std::vector<Eigen::MatrixXd>& Ms) {
                   nlohmann::json j = nlohmann::json::array();
                   for (const auto& M : Ms) j.push_back(io::MatrixToJson(M));
                   return j;
                 },
                 [](const std::vector<study::BriefRecord>& records) {
                   nlohmann::json j = nlohmann::json::array();
                   for (const auto& r : records) j.push_back(RecordToJson(r));
                   return j;
                 }},
      value);
}

// One labelled fact: "  label: value unit (note)", or a matrix's rows under "  label (r x c):";
// a fact with no value is "none", without a unit.
std::string FactText(const study::BriefFact& f) {
  const bool none = std::holds_alternative<std::monostate>(f.value);
  const std::string tail = (f.unit.empty() || none ? "" : " " + f.unit) +
                           (f.note.empty() ? "" : fmt::format(" ({})", f.note)) + "\n";
  const auto line = [&](const std::string& value) {
    return fmt::format("  {}: {}{}", f.label, value, tail);
  };
  return std::visit(
      Overloaded{[&](std::monostate) { return line("none"); },
                 [&](bool v) { return line(v ? "yes" : "no"); },
                 [&](int v) { return line(fmt::format("{}", v)); },
                 [&](double v) { return line(fmt::format("{:.{}g}", v, f.precision)); },
                 [&](const std::string& v) { return line(v); },
                 [&](const std::vector<std::string>& v) {
                   return line(fmt::format("{}", fmt::join(v, ", ")));
                 },
                 [&](const Eigen::VectorXd& v) {
                   std::string out;
                   for (Eigen::Index i = 0; i < v.size(); ++i) {
                     out += fmt::format("{}{:.{}g}", i ? ", " : "", v(i), f.precision);
                   }
                   return line("[" + out + "]");
                 },
                 [&](const Eigen::VectorXcd& v) { return line(linear::FormatComplexList(v)); },
                 [&](const Eigen::MatrixXd& M) {
                   return linear::FormatMatrix("  " + f.label, M, f.precision);
                 },
                 [&](const std::vector<Eigen::MatrixXd>& Ms) {
                   return line(fmt::format("{} matrices", Ms.size()));
                 },
                 [&](const std::vector<study::BriefRecord>& records) {
                   return line(fmt::format("{} records", records.size()));
                 }},
      f.value);
}

}  // namespace

nlohmann::json ToJson(const study::BriefReport& brief) {
  nlohmann::json j = RecordToJson(brief.facts);
  j["type"] = brief.type;
  j["warnings"] = brief.warnings;
  return j;
}

std::string ToText(const study::BriefReport& brief) {
  std::string out = fmt::format("{} '{}' ({}{}{})\n", brief.role, brief.name, brief.type,
                                brief.summary.empty() ? "" : ", ", brief.summary);
  for (const auto& f : brief.facts) {
    if (!f.label.empty()) out += FactText(f);
  }
  for (const auto& w : brief.warnings) out += fmt::format("  warning: {}\n", w);
  return out;
}

}  // namespace armctl::report
