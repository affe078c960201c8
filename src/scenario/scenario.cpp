#include "armctl/scenario/scenario.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <fstream>
#include <sstream>

#include "table_reader.hpp"

namespace armctl::scenario {

namespace {

using internal::TableReader;

constexpr std::string_view kThesisSourceName = "scenarios/thesis.toml (embedded)";

// The [plant] table: every ArmParameters field, each optional, each range-checked.
model::ArmParameters ReadPlant(const toml::table& table, const std::string& file) {
  TableReader reader(table, "plant", file);
  model::ArmParameters p;
  for (const model::ParameterField& field : model::ArmParameterFields()) {
    if (auto value = reader.Number(field.name)) {
      if (auto reason = model::CheckParameterValue(field, *value)) reader.Fail(field.name, *reason);
      p.*field.member = *value;
    }
  }
  reader.RejectUnknownKeys();
  return p;
}

// A sub-table that must be a table; refuses e.g. `plant = 3` or `[[plant]]`.
const toml::table& RequireTable(TableReader& reader, std::string_view key, const toml::node& node) {
  const toml::table* t = node.as_table();
  if (t == nullptr) {
    reader.Fail(key, fmt::format("expected a table, got {}", internal::TypeName(node)));
  }
  return *t;
}

// A string as a TOML literal, quoted and escaped by toml++.
std::string TomlValue(const std::string& value) {
  std::ostringstream out;
  out << toml::value<std::string>(value);
  return out.str();
}

// A float as TOML in its shortest form that reads back to the same double (fmt's default),
// always with a decimal point or exponent so it stays a TOML float.
std::string TomlValue(double value) {
  std::string s = fmt::format("{}", value);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

Scenario ParseScenario(std::string_view text, std::string_view source_name) {
  const std::string file(source_name);
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw ScenarioError(file, static_cast<int>(e.source().begin.line), "",
                        fmt::format("TOML syntax error: {}", e.description()));
  }

  Scenario scenario;
  scenario.source = file;
  TableReader reader(root, "", file);
  if (auto name = reader.String("name")) {
    if (name->empty()) reader.Fail("name", "must not be empty");
    scenario.name = *name;
  }
  if (auto description = reader.String("description")) scenario.description = *description;
  if (const toml::node* plant = reader.Get("plant")) {
    scenario.plant = ReadPlant(RequireTable(reader, "plant", *plant), file);
  }
  reader.RejectUnknownKeys();
  return scenario;
}

Scenario LoadScenarioFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path.string(), 0, "", "cannot open the file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw ScenarioError(path.string(), 0, "", "error while reading the file");
  return ParseScenario(buffer.str(), path.string());
}

Scenario ThesisScenario() { return ParseScenario(ThesisScenarioText(), kThesisSourceName); }

std::string ToToml(const Scenario& scenario) {
  std::string out;
  out += fmt::format("# armctl scenario, resolved (every default filled in)\n");
  out += fmt::format("name = {}\n", TomlValue(scenario.name));
  out += fmt::format("description = {}\n", TomlValue(scenario.description));
  out += "\n[plant]\n";
  for (const model::ParameterField& field : model::ArmParameterFields()) {
    out += fmt::format("{} = {}  # {}, {}\n", field.name, TomlValue(scenario.plant.*field.member),
                       field.unit, field.description);
  }
  return out;
}

}  // namespace armctl::scenario
