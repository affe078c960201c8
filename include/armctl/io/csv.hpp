#pragma once

// The pieces of reading a numeric CSV file that armctl's readers share (identification's
// motion data, a simulation's sampled reference): a bounded read of a regular file, the fields
// of a line, a field as a finite number, the file's header columns by name. Every failure is a
// CsvError of one line naming the file and, where there is one, the line and the column.

#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace armctl::io {

/// A CSV file that cannot be used: what() is one line ("run.csv:12: column u2: not a number").
class CsvError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A field of the user's as a message shows it: printable, at most 32 characters.
std::string Shown(std::string_view s);

/// The text's lines (without their '\n', after a UTF-8 byte-order mark), trailing blank lines
/// dropped; at most max_lines + 1 of them (more: the caller's "too many", in bounded memory).
std::vector<std::string_view> CsvLines(std::string_view text,
                                       std::size_t max_lines = std::size_t(-1) - 1);

/// The comma-separated fields of one line, each trimmed of blanks and a trailing '\r'.
std::vector<std::string_view> CsvFields(std::string_view line);

/// The field as a finite number. @throws CsvError "source:line: column C: 'x' is not a number".
double CsvNumber(std::string_view field, const std::string& source, long line,
                 std::string_view column);

/// "t" then prefix1..prefixn for each prefix in turn: {"q", "u"} and 2 joints give
/// t, q1, q2, u1, u2.
std::vector<std::string> JointColumns(std::initializer_list<const char*> prefixes, int joints);

/// Where each of `columns` is among the header's fields (-1: absent). The header's other names
/// go to *others. @throws CsvError for a field without a name or a name that appears twice.
std::vector<int> CsvHeaderColumns(std::string_view header, const std::string& source,
                                  const std::vector<std::string>& columns,
                                  std::vector<std::string>* others);

/// A regular file's whole text, of at most max_bytes. @throws CsvError naming the path: not a
/// regular file (a folder, a FIFO), unreadable, or larger.
std::string ReadBoundedFile(const std::filesystem::path& path, std::size_t max_bytes);

}  // namespace armctl::io
