#pragma once

// Strict, typed access to one TOML table of a scenario file. Every key read is remembered, so
// RejectUnknownKeys() can refuse a typo instead of silently ignoring it. Every failure throws
// ScenarioError with the file, the line of the offending node and the dotted key.

#include <fmt/format.h>
#include <toml++/toml.h>

#include <Eigen/Core>
#include <complex>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "armctl/scenario/scenario_error.hpp"

namespace armctl::scenario::internal {

class TableReader {
 public:
  /// `prefix` is the dotted path of the table ("plant", "controller[2]"), empty at top level.
  TableReader(const toml::table& table, std::string prefix, std::string file);

  /// The node at `key`, or nullptr when absent; marks the key as known.
  const toml::node* Get(std::string_view key);

  /// A finite number (TOML integer or float). nullopt when absent.
  std::optional<double> Number(std::string_view key);
  /// A TOML integer in [min, max] (a float, even a whole one, is refused: an integer key
  /// takes integers only, so that what is read is what is written back). nullopt when absent.
  std::optional<std::int64_t> Integer(std::string_view key, std::int64_t min, std::int64_t max);
  /// A string. nullopt when absent.
  std::optional<std::string> String(std::string_view key);
  /// A boolean. nullopt when absent.
  std::optional<bool> Bool(std::string_view key);
  /// An array of finite numbers; `size` > 0 demands that length. nullopt when absent.
  std::optional<std::vector<double>> NumberList(std::string_view key, size_t size = 0);
  /// A number (every one of n entries) or a list of n numbers, each finite; nullopt when absent.
  /// Anything else fails: "expected a number or n numbers (`what`)".
  std::optional<Eigen::VectorXd> NumberOrList(std::string_view key, Eigen::Index n,
                                              std::string_view what);

  /// An n x n matrix given as a list of n numbers (its diagonal) or as n rows of n numbers.
  std::optional<Eigen::MatrixXd> SquareOrDiagonal(std::string_view key, int n);
  /// A rows x cols matrix given as rows of numbers.
  std::optional<Eigen::MatrixXd> Matrix(std::string_view key, int rows, int cols);
  /// A list of `size` complex numbers: numbers, or strings such as "-3+2j", "-3-2.5i", "4j".
  std::optional<Eigen::VectorXcd> ComplexList(std::string_view key, size_t size);

  /// Refuses `key` when present: "not used by <why>".
  void Forbid(std::string_view key, std::string_view why);

  /// Throws for the first key of the table that no getter asked for.
  void RejectUnknownKeys() const;

  /// Throws ScenarioError for `key` (its line when present, else the table's).
  [[noreturn]] void Fail(std::string_view key, const std::string& reason) const;

  /// "prefix.key", or "key" at top level.
  std::string Dotted(std::string_view key) const;

  const std::string& file() const { return file_; }

 private:
  int LineOf(std::string_view key) const;
  double FiniteNumber(std::string_view key, const toml::node& node) const;

  const toml::table& table_;
  std::string prefix_;
  std::string file_;
  std::set<std::string, std::less<>> known_;
};

/// While one is alive on a thread, every key a TableReader of that thread is asked for is
/// recorded: its dotted path without array indices ("controller.kp"), and whether the table
/// had it. What KeysRead reports.
class KeyRecorder {
 public:
  KeyRecorder();
  ~KeyRecorder();
  KeyRecorder(const KeyRecorder&) = delete;
  KeyRecorder& operator=(const KeyRecorder&) = delete;
  /// The recorder alive on this thread, or nullptr.
  static KeyRecorder* Active();
  void Record(const std::string& dotted, bool present);
  std::map<std::string, bool> keys;

 private:
  KeyRecorder* previous_;
};

/// One of a fixed set of words at `key`, decoded into its enum; `fallback` when absent.
template <typename Enum>
Enum ReadWord(TableReader& reader, std::string_view key,
              const std::vector<std::pair<std::string_view, Enum>>& words, Enum fallback) {
  const auto word = reader.String(key);
  if (!word) return fallback;
  std::string expected;
  for (size_t i = 0; i < words.size(); ++i) {
    if (words[i].first == *word) return words[i].second;
    expected += fmt::format("{}\"{}\"",
                            i == 0                  ? ""
                            : i + 1 == words.size() ? " or "
                                                    : ", ",
                            words[i].first);
  }
  reader.Fail(key, fmt::format("unknown {} \"{}\" (expected {})", key, *word, expected));
}

/// Parses "a", "a+bj", "a-bi", "bj" (j or i); nullopt when malformed.
std::optional<std::complex<double>> ParseComplex(std::string_view text);

/// The value of a TOML integer or float as a double, or nullopt when it is not exactly one
/// (an integer beyond 2^53) or not a number.
std::optional<double> ExactNumber(const toml::node& node);

/// Bounds the structure of TOML text before it is parsed (toml++ recurses on dotted keys and
/// nested arrays and tables, so a hostile file can overflow the stack): the reason it is
/// refused and its line, or nullopt.
std::optional<std::pair<int, std::string>> CheckStructure(std::string_view text, int max_key_parts,
                                                          int max_nesting);

/// Name of a TOML node's type for messages: "string", "integer", "array", ...
std::string_view TypeName(const toml::node& node);

}  // namespace armctl::scenario::internal
