#pragma once

#include <stdexcept>
#include <string>

namespace armctl::scenario {

/// A scenario file that cannot be accepted. what() is one line:
/// "FILE:LINE: KEY: REASON" (LINE and KEY are left out when unknown).
class ScenarioError : public std::invalid_argument {
 public:
  ScenarioError(std::string file, int line, std::string key, std::string reason);

  const std::string& file() const { return file_; }
  int line() const { return line_; }  ///< 1-based; 0 when unknown
  const std::string& key() const { return key_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
  std::string reason_;
};

}  // namespace armctl::scenario
