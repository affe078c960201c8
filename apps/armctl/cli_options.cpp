// The options several commands share, read one way everywhere (--threads, the seeds), and the
// progress lines of long runs (excite's search, LMI solves).

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <mutex>

#include "armctl/lmi/problem.hpp"
#include "armctl/study/simulate.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

std::string Printable(std::string_view text) {
  constexpr size_t kShown = 40;
  std::string shown;
  for (const char c : text.substr(0, kShown)) {
    shown += std::isprint(static_cast<unsigned char>(c)) != 0 ? c : '?';
  }
  if (text.size() > kShown) shown += "...";
  return shown;
}

std::string WithFlagName(std::string_view message, const std::vector<std::string_view>& flags) {
  const size_t colon = message.find(": ");
  if (colon == std::string_view::npos) return std::string(message);
  const std::string_view field = message.substr(0, colon);
  if (std::find(flags.begin(), flags.end(), field) == flags.end()) return std::string(message);
  std::string flag = "--" + std::string(field);
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag + std::string(message.substr(colon));
}

namespace {

// A progress line that cannot be written (stderr closed, a full disk) fails nothing: no
// exception, no error (it may run inside the LMI solvers' C callbacks).
void WriteProgressLine(const std::string& text) noexcept { (void)std::fputs(text.c_str(), stderr); }

}  // namespace

ProgressLines::ProgressLines(std::string command, double quiet_seconds)
    : command_(std::move(command)),
      quiet_seconds_(quiet_seconds),
      start_(std::chrono::steady_clock::now()) {}

void ProgressLines::operator()(const std::string& line) const {
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start_;
  if (elapsed.count() < quiet_seconds_) return;
  WriteProgressLine(fmt::format("armctl {}: {}\n", command_, line));
}

void ReportLongLmiSolves() {
  using Clock = std::chrono::steady_clock;
  static const Clock::time_point start = Clock::now();
  static std::mutex mutex;
  static Clock::time_point last = start - std::chrono::seconds(5);  // the first line at 2 s
  lmi::SetSolveProgressHook([](int variables, int iteration) {
    const Clock::time_point now = Clock::now();
    const std::lock_guard lock(mutex);
    if (now - start < std::chrono::seconds(2) || now - last < std::chrono::seconds(5)) return;
    last = now;
    WriteProgressLine(
        fmt::format("armctl: solving LMIs ({} variables): iteration {}, {:.0f} s into the run\n",
                    variables, iteration, std::chrono::duration<double>(now - start).count()));
  });
}

CLI::Option* AddThreadsOption(CLI::App* cmd, unsigned* threads, const std::string& help) {
  return cmd->add_option("--threads", *threads, help)
      ->check(CLI::Range(0U, study::kMaxThreads, "0 (the cores) to the bound"));
}

CLI::Option* AddOutOption(CLI::App* cmd, std::string* out, const std::string& help) {
  return cmd->add_option("--out", *out, help)
      ->check(CLI::Validator(
          [](const std::string& folder) {
            return folder.empty() ? std::string("an empty path: name the folder to write into")
                                  : std::string();
          },
          "FOLDER"));
}

std::optional<std::uint64_t> ParseSeed(std::string_view text) {
  std::uint64_t value = 0;
  if (text.empty() || text.front() < '0' || text.front() > '9') return std::nullopt;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

std::optional<double> ParseFiniteNumber(std::string_view text) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

CLI::Option* AddSeedOption(CLI::App* cmd, const std::string& name,
                           std::optional<std::uint64_t>* seed, const std::string& help) {
  return cmd->add_option_function<std::string>(
      name,
      [name, seed](const std::string& text) {
        const std::optional<std::uint64_t> value = ParseSeed(text);
        if (!value) {
          throw CLI::ValidationError(
              name, fmt::format("must be an integer in [0, 18446744073709551615] (got \"{}\")",
                                Printable(text)));
        }
        *seed = value;
      },
      help);
}

}  // namespace armctl::cli
