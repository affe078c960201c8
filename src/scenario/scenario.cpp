#include "armctl/scenario/scenario.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <Eigen/Eigenvalues>
#include <fstream>
#include <set>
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

constexpr int kStates = 4;   // x = [q1, q2, q1dot, q2dot]
constexpr int kInputs = 2;   // u = [tau1, tau2]
constexpr int kOutputs = 2;  // y = [q1, q2]

enum class SpecKind { kController, kObserver };

// Symmetric positive (semi)definite, checked at load time so a bad weight is a bad input.
void RequireSymmetricDefinite(TableReader& reader, std::string_view key, const Eigen::MatrixXd& M,
                              bool strictly) {
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff());
  if ((M - M.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
    reader.Fail(key, "must be symmetric");
  }
  const double lo =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M, Eigen::EigenvaluesOnly).eigenvalues()(0);
  if (strictly ? !(lo > 0.0) : lo < -1e-12 * scale) {
    reader.Fail(key, fmt::format("must be positive {}definite (smallest eigenvalue {:.3g})",
                                 strictly ? "" : "semi", lo));
  }
}

// Poles for placement: conjugate pairs, each at most `max_multiplicity` times.
void RequireAdmissiblePoles(TableReader& reader, const Eigen::VectorXcd& poles,
                            int max_multiplicity) {
  const auto same = [](std::complex<double> a, std::complex<double> b) {
    return std::abs(a - b) <= 1e-10 * std::max(1.0, std::abs(a));
  };
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    int copies = 0, conjugates = 0;
    for (Eigen::Index j = 0; j < poles.size(); ++j) {
      copies += same(poles(i), poles(j));
      conjugates += same(std::conj(poles(i)), poles(j));
    }
    const std::string pole = poles(i).imag() == 0.0
                                 ? fmt::format("{}", poles(i).real())
                                 : fmt::format("{}{:+}j", poles(i).real(), poles(i).imag());
    if (poles(i).imag() != 0.0 && copies != conjugates) {
      reader.Fail("poles", fmt::format("complex pole {} has no conjugate partner", pole));
    }
    if (copies > max_multiplicity) {
      reader.Fail("poles", fmt::format("pole {} is repeated {} times; at most {} (the number of "
                                       "{}) is possible",
                                       pole, copies, max_multiplicity,
                                       max_multiplicity == kInputs ? "inputs" : "outputs"));
    }
  }
}

// One [[controller]] or [[observer]] table of a linear type.
LinearDesignSpec ReadLinearSpec(TableReader& reader, SpecKind kind) {
  LinearDesignSpec spec;
  const auto name = reader.String("name");
  if (!name || name->empty()) reader.Fail("name", "a non-empty name is required");
  spec.name = *name;
  const auto type = reader.String("type");
  if (!type) reader.Fail("type", "required: \"lqr\" or \"place\"");
  spec.type = *type;
  if (auto at = reader.NumberList("at", 2)) spec.at = Eigen::Vector2d((*at)[0], (*at)[1]);
  const int weight_size = kind == SpecKind::kController ? kInputs : kOutputs;
  if (spec.type == "lqr") {
    auto Q = reader.SquareOrDiagonal("Q", kStates);
    if (!Q) reader.Fail("Q", "required for type \"lqr\"");
    RequireSymmetricDefinite(reader, "Q", *Q, false);
    auto R = reader.SquareOrDiagonal("R", weight_size);
    if (!R) reader.Fail("R", "required for type \"lqr\"");
    RequireSymmetricDefinite(reader, "R", *R, true);
    spec.Q = *Q;
    spec.R = *R;
    if (kind == SpecKind::kController) {
      spec.N = reader.Matrix("N", kStates, kInputs);
    } else {
      reader.Forbid("N", "observers");
    }
    reader.Forbid("poles", "type \"lqr\"");
  } else if (spec.type == "place") {
    auto poles = reader.ComplexList("poles", kStates);
    if (!poles) reader.Fail("poles", "required for type \"place\"");
    RequireAdmissiblePoles(reader, *poles, weight_size);
    spec.poles = *poles;
    for (const char* key : {"Q", "R", "N"}) reader.Forbid(key, "type \"place\"");
  } else {
    reader.Fail("type",
                fmt::format("unknown type \"{}\" (expected \"lqr\" or \"place\")", spec.type));
  }
  reader.RejectUnknownKeys();
  return spec;
}

// An array of tables ([[controller]], [[observer]]); names must be unique within it.
std::vector<LinearDesignSpec> ReadSpecs(TableReader& root, std::string_view key, SpecKind kind) {
  std::vector<LinearDesignSpec> specs;
  const toml::node* node = root.Get(key);
  if (node == nullptr) return specs;
  const toml::array* array = node->as_array();
  if (array == nullptr || !array->is_homogeneous<toml::table>()) {
    root.Fail(key, fmt::format("expected [[{}]] tables", key));
  }
  std::set<std::string> names;
  for (size_t i = 0; i < array->size(); ++i) {
    const toml::table& table = *array->get(i)->as_table();
    TableReader reader(table, fmt::format("{}[{}]", key, i + 1), root.file());
    LinearDesignSpec spec = ReadLinearSpec(reader, kind);
    spec.line = static_cast<int>(table.source().begin.line);
    if (!names.insert(spec.name).second) {
      reader.Fail("name", fmt::format("duplicate {} name \"{}\"", key, spec.name));
    }
    specs.push_back(std::move(spec));
  }
  return specs;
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

std::string SpecToToml(std::string_view kind, const LinearDesignSpec& spec) {
  std::string out = fmt::format("\n[[{}]]\nname = {}\ntype = {}\nat = [{}, {}]  # rad\n", kind,
                                TomlValue(spec.name), TomlValue(spec.type), TomlValue(spec.at(0)),
                                TomlValue(spec.at(1)));
  if (spec.type == "lqr") {
    out += fmt::format("Q = {}\nR = {}\n", MatrixToToml(spec.Q), MatrixToToml(spec.R));
    if (spec.N) out += fmt::format("N = {}\n", MatrixToToml(*spec.N));
  } else {
    out += fmt::format("poles = {}\n", PolesToToml(spec.poles));
  }
  return out;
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
  scenario.controllers = ReadSpecs(reader, "controller", SpecKind::kController);
  scenario.observers = ReadSpecs(reader, "observer", SpecKind::kObserver);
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
  for (const LinearDesignSpec& spec : scenario.controllers) out += SpecToToml("controller", spec);
  for (const LinearDesignSpec& spec : scenario.observers) out += SpecToToml("observer", spec);
  return out;
}

const LinearDesignSpec* Scenario::FindController(std::string_view wanted) const {
  for (const LinearDesignSpec& spec : controllers) {
    if (spec.name == wanted) return &spec;
  }
  return nullptr;
}

const LinearDesignSpec* Scenario::FindObserver(std::string_view wanted) const {
  for (const LinearDesignSpec& spec : observers) {
    if (spec.name == wanted) return &spec;
  }
  return nullptr;
}

}  // namespace armctl::scenario
