#include "table_reader.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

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

std::optional<double> ExactNumber(const toml::node& node) {
  if (const auto* i = node.as_integer()) {
    // Every integer up to 2^53 in magnitude is a double exactly; beyond, only some are.
    const int64_t v = i->get();
    constexpr int64_t kExact = int64_t{1} << 53;
    if (v > kExact || v < -kExact) return std::nullopt;
    return static_cast<double>(v);
  }
  if (const auto* f = node.as_floating_point()) return f->get();
  return std::nullopt;
}

TableReader::TableReader(const toml::table& table, std::string prefix, std::string file)
    : table_(table), prefix_(std::move(prefix)), file_(std::move(file)) {}

std::string TableReader::Dotted(std::string_view key) const {
  if (prefix_.empty()) return std::string(key);
  if (key.empty()) return prefix_;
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
  const toml::node* node = table_.get(key);
  if (KeyRecorder* recorder = KeyRecorder::Active()) recorder->Record(Dotted(key), node != nullptr);
  return node;
}

namespace {

thread_local KeyRecorder* active_recorder = nullptr;

}  // namespace

KeyRecorder::KeyRecorder() : previous_(active_recorder) { active_recorder = this; }

KeyRecorder::~KeyRecorder() { active_recorder = previous_; }

KeyRecorder* KeyRecorder::Active() { return active_recorder; }

void KeyRecorder::Record(const std::string& dotted, bool present) {
  // "controller[2].kp" -> "controller.kp": the vocabulary, not the instance.
  std::string path;
  for (size_t i = 0; i < dotted.size(); ++i) {
    if (dotted[i] == '[') {
      i = dotted.find(']', i);
      if (i == std::string::npos) break;
      continue;
    }
    path += dotted[i];
  }
  bool& seen = keys[path];
  seen = seen || present;
}

double TableReader::FiniteNumber(std::string_view key, const toml::node& node) const {
  if (!node.is_number()) Fail(key, fmt::format("expected a number, got {}", TypeName(node)));
  const std::optional<double> value = ExactNumber(node);
  if (!value) Fail(key, "integer beyond 2^53 is not exactly a double: write it as a float");
  if (!std::isfinite(*value)) Fail(key, fmt::format("expected a finite number, got {}", *value));
  return *value;
}

std::optional<std::int64_t> TableReader::Integer(std::string_view key, std::int64_t min,
                                                 std::int64_t max) {
  const toml::node* node = Get(key);
  if (node == nullptr) return std::nullopt;
  const auto* integer = node->as_integer();
  if (integer == nullptr) {
    Fail(key, fmt::format("expected an integer in [{}, {}], got {}", min, max,
                          node->is_floating_point()
                              ? fmt::format("the float {}", node->as_floating_point()->get())
                              : std::string(TypeName(*node))));
  }
  const std::int64_t v = integer->get();
  if (v < min || v > max) Fail(key, fmt::format("must be in [{}, {}] (got {})", min, max, v));
  return v;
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

std::optional<Eigen::VectorXd> TableReader::NumberOrList(std::string_view key, Eigen::Index n,
                                                         std::string_view what) {
  const toml::node* node = Get(key);
  if (node == nullptr) return std::nullopt;
  if (node->is_number()) return Eigen::VectorXd::Constant(n, *Number(key));
  if (!node->is_array()) Fail(key, fmt::format("expected a number or {} numbers ({})", n, what));
  const auto list = NumberList(key, static_cast<size_t>(n));
  return Eigen::Map<const Eigen::VectorXd>(list->data(), n);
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
    const std::optional<double> v = ExactNumber(element);
    if (!v)
      Fail(key, fmt::format("element {} is an integer beyond 2^53: write it as a float", i + 1));
    if (!std::isfinite(*v)) Fail(key, fmt::format("element {} must be finite, got {}", i + 1, *v));
    values.push_back(*v);
  }
  return values;
}

std::optional<Eigen::MatrixXd> TableReader::SquareOrDiagonal(std::string_view key, int n) {
  const toml::node* node = Get(key);
  if (node == nullptr) return std::nullopt;
  const auto* array = node->as_array();
  const std::string expected =
      fmt::format("expected {} numbers (the diagonal) or {} rows of {} numbers", n, n, n);
  if (array == nullptr) Fail(key, fmt::format("{}, got {}", expected, TypeName(*node)));
  if (!array->empty() && array->get(0)->is_array()) return Matrix(key, n, n);
  const auto diagonal = NumberList(key, static_cast<size_t>(n));
  if (!diagonal) Fail(key, expected);
  return Eigen::Map<const Eigen::VectorXd>(diagonal->data(), n).asDiagonal().toDenseMatrix();
}

std::optional<Eigen::MatrixXd> TableReader::Matrix(std::string_view key, int rows, int cols) {
  const toml::node* node = Get(key);
  if (node == nullptr) return std::nullopt;
  const auto* array = node->as_array();
  const std::string expected = fmt::format("expected {} rows of {} numbers", rows, cols);
  if (array == nullptr || array->size() != static_cast<size_t>(rows)) {
    Fail(key,
         fmt::format("{}, got {}", expected,
                     array ? fmt::format("{} rows", array->size()) : std::string(TypeName(*node))));
  }
  Eigen::MatrixXd M(rows, cols);
  for (int i = 0; i < rows; ++i) {
    const auto* row = array->get(static_cast<size_t>(i))->as_array();
    if (row == nullptr || row->size() != static_cast<size_t>(cols)) {
      Fail(key, fmt::format("{}: row {} is not a list of {} numbers", expected, i + 1, cols));
    }
    for (int j = 0; j < cols; ++j) {
      const toml::node& element = *row->get(static_cast<size_t>(j));
      if (!element.is_number()) {
        Fail(key, fmt::format("row {}, column {} must be a number, got {}", i + 1, j + 1,
                              TypeName(element)));
      }
      const std::optional<double> v = ExactNumber(element);
      if (!v) {
        Fail(key, fmt::format("row {}, column {} is an integer beyond 2^53: write it as a float",
                              i + 1, j + 1));
      }
      M(i, j) = *v;
      if (!std::isfinite(M(i, j))) {
        Fail(key, fmt::format("row {}, column {} must be finite, got {}", i + 1, j + 1, M(i, j)));
      }
    }
  }
  return M;
}

std::optional<Eigen::VectorXcd> TableReader::ComplexList(std::string_view key, size_t size) {
  const toml::node* node = Get(key);
  if (node == nullptr) return std::nullopt;
  const auto* array = node->as_array();
  if (array == nullptr)
    Fail(key, fmt::format("expected a list of {} poles, got {}", size, TypeName(*node)));
  if (array->size() != size) {
    Fail(key, fmt::format("expected {} poles, got {}", size, array->size()));
  }
  Eigen::VectorXcd values(static_cast<Eigen::Index>(size));
  for (size_t i = 0; i < size; ++i) {
    const toml::node& element = *array->get(i);
    std::optional<std::complex<double>> z;
    if (element.is_number()) {
      if (const std::optional<double> v = ExactNumber(element)) z = std::complex<double>(*v, 0.0);
    } else if (const auto* str = element.as_string()) {
      z = ParseComplex(str->get());
    }
    if (!z || !std::isfinite(z->real()) || !std::isfinite(z->imag())) {
      Fail(key,
           fmt::format("element {} must be a finite number or a string like \"-3+2j\"", i + 1));
    }
    values(static_cast<Eigen::Index>(i)) = *z;
  }
  return values;
}

void TableReader::Forbid(std::string_view key, std::string_view why) {
  // Not Get: a forbidden key is not part of this table's vocabulary (KeyRecorder).
  known_.emplace(key);
  if (table_.get(key) != nullptr) Fail(key, fmt::format("not used by {}", why));
}

std::optional<std::complex<double>> ParseComplex(std::string_view text) {
  std::string s;
  for (char c : text) {
    if (c != ' ') s += c;
  }
  if (s.empty()) return std::nullopt;
  // Reads a whole real number; nullopt unless every character is used.
  const auto real_number = [](const std::string& t) -> std::optional<double> {
    if (t.empty()) return std::nullopt;
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size()) return std::nullopt;
    return v;
  };
  const char last = s.back();
  if (last != 'j' && last != 'i') {
    if (auto re = real_number(s)) return std::complex<double>(*re, 0.0);
    return std::nullopt;
  }
  s.pop_back();
  // The sign that starts the imaginary part: the last + or - not at the front and not part of
  // an exponent.
  size_t split = std::string::npos;
  for (size_t k = s.size(); k-- > 1;) {
    if ((s[k] == '+' || s[k] == '-') && s[k - 1] != 'e' && s[k - 1] != 'E') {
      split = k;
      break;
    }
  }
  const std::string re_text = split == std::string::npos ? "" : s.substr(0, split);
  std::string im_text = split == std::string::npos ? s : s.substr(split);
  if (im_text == "+" || im_text == "-" || im_text.empty()) im_text += "1";
  const auto im = real_number(im_text);
  const auto re = re_text.empty() ? std::optional<double>(0.0) : real_number(re_text);
  if (!re || !im) return std::nullopt;
  return std::complex<double>(*re, *im);
}

std::optional<std::pair<int, std::string>> CheckStructure(std::string_view text, int max_key_parts,
                                                          int max_nesting) {
  // A small lexer that knows TOML's strings and comments: enough to count the parts of a
  // dotted key (or table header) and the nesting of brackets and braces, which toml++ parses
  // recursively.
  enum class Mode { kCode, kComment, kBasic, kLiteral, kMultiBasic, kMultiLiteral };
  Mode mode = Mode::kCode;
  bool key_context = true;  // at the start of a line, in a header, after '{' or ','
  int parts = 1, depth = 0, line = 1;
  const auto at = [&](size_t i, std::string_view what) {
    return text.substr(i, what.size()) == what;
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      if (mode == Mode::kComment) mode = Mode::kCode;
      if (mode == Mode::kCode && depth == 0) {
        key_context = true;
        parts = 1;
      }
      continue;
    }
    switch (mode) {
      case Mode::kComment:
        continue;
      case Mode::kBasic:
        if (c == '\\')
          ++i;
        else if (c == '"')
          mode = Mode::kCode;
        continue;
      case Mode::kLiteral:
        if (c == '\'') mode = Mode::kCode;
        continue;
      case Mode::kMultiBasic:
        if (c == '\\')
          ++i;
        else if (at(i, "\"\"\"")) {
          mode = Mode::kCode;
          i += 2;
        }
        continue;
      case Mode::kMultiLiteral:
        if (at(i, "'''")) {
          mode = Mode::kCode;
          i += 2;
        }
        continue;
      case Mode::kCode:
        break;
    }
    if (c == '#') {
      mode = Mode::kComment;
    } else if (at(i, "\"\"\"")) {
      mode = Mode::kMultiBasic;
      i += 2;
    } else if (at(i, "'''")) {
      mode = Mode::kMultiLiteral;
      i += 2;
    } else if (c == '"') {
      mode = Mode::kBasic;
    } else if (c == '\'') {
      mode = Mode::kLiteral;
    } else if (c == '[' || c == '{') {
      if (++depth > max_nesting) {
        return std::pair(line,
                         fmt::format("arrays or tables nested deeper than {} levels", max_nesting));
      }
      if (c == '{') {
        key_context = true;
        parts = 1;
      }
    } else if (c == ']' || c == '}') {
      depth = std::max(0, depth - 1);
      if (depth == 0) key_context = false;
    } else if (c == '=') {
      key_context = false;
      parts = 1;
    } else if (c == ',' && depth > 0) {
      key_context = true;
      parts = 1;
    } else if (c == '.' && key_context) {
      if (++parts > max_key_parts) {
        return std::pair(
            line, fmt::format("a dotted key or table name of more than {} parts", max_key_parts));
      }
    }
  }
  return std::nullopt;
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
