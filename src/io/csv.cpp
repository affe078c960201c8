#include "armctl/io/csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

namespace armctl::io {

namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

}  // namespace

std::string Shown(std::string_view s) {
  std::string out;
  for (char c : s.substr(0, 32)) out += (c >= ' ' && c <= '~') ? c : '?';
  return out;
}

std::vector<std::string> JointColumns(std::initializer_list<const char*> prefixes, int joints) {
  std::vector<std::string> out = {"t"};
  for (const char* prefix : prefixes) {
    for (int j = 1; j <= joints; ++j) out.push_back(fmt::format("{}{}", prefix, j));
  }
  return out;
}

std::vector<std::string_view> CsvLines(std::string_view text, size_t max_lines) {
  std::vector<std::string_view> lines;
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // a UTF-8 byte-order mark
  for (size_t start = 0; start < text.size() && lines.size() <= max_lines;) {
    const size_t end = std::min(text.find('\n', start), text.size());
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  while (!lines.empty() && Trim(lines.back()).empty()) lines.pop_back();
  return lines;
}

std::vector<std::string_view> CsvFields(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t start = 0;
  for (size_t comma = line.find(',');; comma = line.find(',', start)) {
    fields.push_back(
        Trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

double CsvNumber(std::string_view field, const std::string& source, long line,
                 std::string_view column) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
  if (ec == std::errc::result_out_of_range && end == field.data() + field.size()) {
    throw CsvError(fmt::format("{}:{}: column {}: {} is beyond the range of a double", source, line,
                               column, Shown(field)));
  }
  if (ec != std::errc() || end != field.data() + field.size() || field.empty()) {
    throw CsvError(
        fmt::format("{}:{}: column {}: '{}' is not a number", source, line, column, Shown(field)));
  }
  if (!std::isfinite(v)) {
    throw CsvError(
        fmt::format("{}:{}: column {}: {} is not finite", source, line, column, Shown(field)));
  }
  return v;
}

std::vector<int> CsvHeaderColumns(std::string_view header, const std::string& source,
                                  const std::vector<std::string>& columns,
                                  std::vector<std::string>* others) {
  std::vector<int> where(columns.size(), -1);
  const std::vector<std::string_view> names = CsvFields(header);
  std::vector<std::string_view> unknown;
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty()) {
      throw CsvError(fmt::format("{}:1: column {}: a column without a name", source, i + 1));
    }
    const auto it = std::find(columns.begin(), columns.end(), names[i]);
    if (it == columns.end()) {
      if (std::find(unknown.begin(), unknown.end(), names[i]) != unknown.end()) {
        throw CsvError(
            fmt::format("{}:1: column {}: '{}' appears twice", source, i + 1, Shown(names[i])));
      }
      unknown.push_back(names[i]);
      continue;
    }
    int& slot = where[static_cast<size_t>(it - columns.begin())];
    if (slot >= 0) {
      throw CsvError(fmt::format("{}:1: column {}: '{}' appears twice", source, i + 1, *it));
    }
    slot = static_cast<int>(i);
  }
  for (const std::string_view name : unknown) others->push_back(Shown(name));
  return where;
}

std::string ReadBoundedFile(const std::filesystem::path& path, std::size_t max_bytes) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::is_regular_file(status)) {
    throw CsvError(
        fmt::format("{}: {}", path.string(),
                    ec ? "cannot be read (" + ec.message() + ")" : "not a regular file"));
  }
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size > max_bytes) {
    throw CsvError(
        fmt::format("{}: {}", path.string(),
                    ec ? "cannot be read" : fmt::format("larger than {} MiB", max_bytes >> 20)));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CsvError(fmt::format("{}: cannot be opened", path.string()));
  std::ostringstream text;
  text << in.rdbuf();
  if (!in.good() && !in.eof()) throw CsvError(fmt::format("{}: cannot be read", path.string()));
  std::string out = std::move(text).str();
  if (out.size() > max_bytes) {  // it grew since file_size
    throw CsvError(fmt::format("{}: larger than {} MiB", path.string(), max_bytes >> 20));
  }
  return out;
}

}  // namespace armctl::io
