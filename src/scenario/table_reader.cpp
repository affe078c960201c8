#include "table_reader.hpp"

#include <fmt/format.h>

#include <cmath>

namespace armctl::scenario::internal {

std::string_view TypeName(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "table";
    case toml::node_type::array:
      return "array";
    case toml::node_type::string:
      return "string";
    case toml::node_type::integer:
      return "integer";
    case toml::node_type::floating_point:
      return "float";
    case toml::node_type::boolean:
      return "boolean";
    case toml::node_type::date:
    case toml::node_type::time:
    case toml::node_type::date_time:
      return "date/time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

TableReader::TableReader(const toml::table& table, std::string prefix, std::string file)
    : table_(table), prefix_(std::move(prefix)), file_(std::move(file)) {}

std::string TableReader::Dotted(std::string_view key) const {
  if (prefix_.empty()) return std::string(key);
  return fmt::format("{}.{}", prefix_, key);
}

int TableReader::LineOf(std::string_view key) const {
  if (const toml::node* node = table_.get(key)) {
    return static_cast<int>(node->source().begin.line);
  }
  return static_cast<int>(table_.source().begin.line);
}

void TableReader::Fail(std::string_view key, const std::string& reason) const {
  throw ScenarioError(file_, LineOf(key), Dotted(key), reason);
}

const toml::node* TableReader::Get(std::string_view key) {
  known_.emplace(key);
  return table_.get(key);
}

double TableReader::FiniteNumber(std::string_view key, const toml::node& node) const {
  double value = 0.0;
  if (const auto* i = node.as_integer()) {
    value = static_cast<double>(i->get());
  } else if (const auto* f = node.as_floating_point()) {
    value = f->get();
  } else {
    Fail(key, fmt::format("expected a number, got {}", TypeName(node)));
  }
  if (!std::isfinite(value)) Fail(key, fmt::format("expected a finite number, got {}", value));
  return value;
}

std::optional<double> TableReader::Number(std::string_view key) {
  const toml::node* node = Get(key);
  if (node == nullptr) return std::nullopt;
  return FiniteNumber(key, *node);
}

std::optional<std::string> TableReader::String(std::string_view key) {
  const toml::node* node = Get(key);
  if (node == nullptr) return std::nullopt;
  const auto* s = node->as_string();
  if (s == nullptr) Fail(key, fmt::format("expected a string, got {}", TypeName(*node)));
  return s->get();
}

std::optional<bool> TableReader::Bool(std::string_view key) {
  const toml::node* node = Get(key);
  if (node == nullptr) return std::nullopt;
  const auto* b = node->as_boolean();
  if (b == nullptr) Fail(key, fmt::format("expected true or false, got {}", TypeName(*node)));
  return b->get();
}

std::optional<std::vector<double>> TableReader::NumberList(std::string_view key, size_t size) {
  const toml::node* node = Get(key);
  if (node == nullptr) return std::nullopt;
  const auto* array = node->as_array();
  if (array == nullptr) {
    Fail(key, fmt::format("expected an array of numbers, got {}", TypeName(*node)));
  }
  if (size > 0 && array->size() != size) {
    Fail(key, fmt::format("expected {} numbers, got {}", size, array->size()));
  }
  std::vector<double> values;
  values.reserve(array->size());
  for (size_t i = 0; i < array->size(); ++i) {
    const toml::node& element = *array->get(i);
    if (!element.is_number()) {
      Fail(key, fmt::format("element {} must be a number, got {}", i + 1, TypeName(element)));
    }
    const double v = element.value<double>().value_or(0.0);
    if (!std::isfinite(v)) Fail(key, fmt::format("element {} must be finite, got {}", i + 1, v));
    values.push_back(v);
  }
  return values;
}

void TableReader::RejectUnknownKeys() const {
  for (const auto& [key, node] : table_) {
    if (!known_.contains(key.str())) {
      throw ScenarioError(file_, static_cast<int>(node.source().begin.line), Dotted(key.str()),
                          "unknown key");
    }
  }
}

}  // namespace armctl::scenario::internal
