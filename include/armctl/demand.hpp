#pragma once

// Contracts that the code itself guarantees, checked in every build (Drake's DRAKE_DEMAND):
// a failed demand is a bug in armctl, never bad input. The CLI reports it as
// "internal error: ... please report it" with exit 1, apart from the input errors
// (std::invalid_argument and the typed errors), which alone mean "your input" (exit 2).
//
// This header sits outside the modules so that every layer may use it.

#include <stdexcept>
#include <string>

namespace armctl {

/// A broken internal contract. Not a std::invalid_argument: it must never read as bad input.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace internal {

/// Throws the InternalError of a failed ARMCTL_DEMAND: "file:line: condition: message".
[[noreturn]] inline void DemandFailed(const char* file, int line, const char* condition,
                                      const std::string& message) {
  std::string what = std::string(file) + ":" + std::to_string(line) + ": " + condition;
  if (!message.empty()) what += ": " + message;
  throw InternalError(what);
}

}  // namespace internal
}  // namespace armctl

/// ARMCTL_DEMAND(condition, message): when `condition` is false, throws armctl::InternalError
/// naming this file and line, the condition and `message` (a std::string or C string, built
/// only on failure).
#define ARMCTL_DEMAND(condition, message)                                          \
  do {                                                                             \
    if (!(condition)) {                                                            \
      ::armctl::internal::DemandFailed(__FILE__, __LINE__, #condition, (message)); \
    }                                                                              \
  } while (false)
