#include "test_support.hpp"

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "armctl/model/arm_dynamics.hpp"

namespace armctl::testing {

Eigen::MatrixXd ThesisA() {
  Eigen::MatrixXd A(4, 4);
  A << 0, 0, 1, 0,                        //
      0, 0, 0, 1,                         //
      16.9502, -0.6888, -2.2928, 4.1778,  //
      -12.9630, 19.1776, 4.1778, -56.6612;
  return A;
}

Eigen::MatrixXd ThesisB() {
  Eigen::MatrixXd B(4, 2);
  B << 0, 0, 0, 0, 0.4586, -0.8356, -0.8356, 11.3322;
  return B;
}

model::ArmParameters OtherArm() {
  model::ArmParameters p;
  p.m1 = 2.5;
  p.m2 = 1.7;
  p.l1 = 0.8;
  p.l2 = 0.6;
  p.lc1 = 0.35;
  p.lc2 = 0.27;
  p.I1 = 0.14;
  p.I2 = 0.05;
  p.g = 9.81;
  p.d1 = 0.4;
  p.d2 = 0.9;
  return p;
}

Eigen::MatrixXd NumericJacobian(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                const Eigen::VectorXd& x, double h) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    J.col(i) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return J;
}

Eigen::VectorXd Rk4(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                    Eigen::VectorXd x, double t_end, double dt) {
  const long steps = std::lround(t_end / dt);
  for (long k = 0; k < steps; ++k) {
    const Eigen::VectorXd k1 = f(x);
    const Eigen::VectorXd k2 = f(x + 0.5 * dt * k1);
    const Eigen::VectorXd k3 = f(x + 0.5 * dt * k2);
    const Eigen::VectorXd k4 = f(x + dt * k3);
    x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

namespace {

// The directories MakeTempDir made, removed when the test program exits: a test that stops at a
// failed ASSERT, or keeps its directory for the whole program, leaves no directory behind.
class TempDirs {
 public:
  TempDirs() = default;
  TempDirs(const TempDirs&) = delete;
  TempDirs& operator=(const TempDirs&) = delete;
  ~TempDirs() {
    for (const auto& dir : dirs_) {
      std::error_code ignored;  // removed by its test already, or not removable: nothing to do
      std::filesystem::remove_all(dir, ignored);
    }
  }
  void Add(const std::filesystem::path& dir) {
    const std::lock_guard<std::mutex> lock(mutex_);
    dirs_.push_back(dir);
  }

 private:
  std::mutex mutex_;
  std::vector<std::filesystem::path> dirs_;
};

TempDirs& MadeTempDirs() {
  static TempDirs dirs;
  return dirs;
}

}  // namespace

std::filesystem::path MakeTempDir(const std::string& tag) {
  std::random_device rd;
  const auto dir = std::filesystem::temp_directory_path() /
                   fmt::format("armctl-test-{}-{}-{:x}", tag, ::getpid(), rd());
  std::filesystem::create_directories(dir);
  MadeTempDirs().Add(dir);
  return dir;
}

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

namespace {

// The exit code of a wait status and the captured output, whose files are then removed.
CliResult Collect(int status, const std::filesystem::path& out_path,
                  const std::filesystem::path& err_path) {
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadText(out_path);
  r.err = ReadText(err_path);
  std::filesystem::remove(out_path);
  std::filesystem::remove(err_path);
  return r;
}

}  // namespace

namespace {

// The folder of this test program (build/bin).
std::filesystem::path ProgramFolder() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : self.parent_path();
}

[[noreturn]] void NoPath(const std::string& what) {
  std::fprintf(stderr, "test support: %s\n", what.c_str());
  std::abort();
}

}  // namespace

const std::string& SourceDir() {
  static const std::string dir = [] {
    if (const char* env = std::getenv("ARMCTL_SOURCE_DIR"); env != nullptr && *env != '\0') {
      return std::string(env);
    }
    // The build's cache: "armctl_SOURCE_DIR:STATIC=/path".
    const std::filesystem::path cache = ProgramFolder().parent_path() / "CMakeCache.txt";
    std::ifstream in(cache);
    const std::string key = "armctl_SOURCE_DIR:STATIC=";
    for (std::string line; std::getline(in, line);) {
      if (line.rfind(key, 0) == 0) return line.substr(key.size());
    }
    NoPath("ARMCTL_SOURCE_DIR is not set and " + cache.string() + " does not name the source tree");
  }();
  return dir;
}

const std::string& CliPath() {
  static const std::string path = [] {
    if (const char* env = std::getenv("ARMCTL_CLI"); env != nullptr && *env != '\0') {
      return std::string(env);
    }
    const std::filesystem::path beside = ProgramFolder() / "armctl";
    if (::access(beside.c_str(), X_OK) != 0) {
      NoPath("ARMCTL_CLI is not set and there is no " + beside.string());
    }
    return beside.string();
  }();
  return path;
}

CliResult RunCli(const std::string& args, const std::filesystem::path& cwd) {
  const std::filesystem::path dir = cwd.empty() ? MakeTempDir("cli") : cwd;
  const auto out_path = dir / ".stdout";
  const auto err_path = dir / ".stderr";
  const std::string command =
      fmt::format("cd '{}' && '{}' {} > '{}' 2> '{}' < /dev/null", dir.string(), CliPath(), args,
                  out_path.string(), err_path.string());
  const CliResult r = Collect(std::system(command.c_str()), out_path, err_path);
  if (cwd.empty()) std::filesystem::remove_all(dir);
  return r;
}

StartedProgram StartProgram(const std::string& program, const std::vector<std::string>& args,
                            const std::filesystem::path& cwd, const std::vector<std::string>& env) {
  StartedProgram p;
  p.out = std::filesystem::temp_directory_path() /
          fmt::format("armctl-cli-{}-{:x}.out", ::getpid(), std::random_device{}());
  p.err = std::filesystem::path(p.out.string() + ".err");
  p.pid = ::fork();
  if (p.pid < 0) throw std::runtime_error("fork failed");
  if (p.pid == 0) {
    if (::chdir(cwd.c_str()) != 0) ::_exit(126);
    if (!::freopen("/dev/null", "r", stdin) || !::freopen(p.out.c_str(), "w", stdout) ||
        !::freopen(p.err.c_str(), "w", stderr)) {
      ::_exit(126);
    }
    for (const std::string& e : env) ::putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> argv = {const_cast<char*>(program.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  return p;
}

CliResult WaitProgram(const StartedProgram& p) {
  int status = 0;
  ::waitpid(p.pid, &status, 0);
  return Collect(status, p.out, p.err);
}

CliResult RunCliArgs(const std::vector<std::string>& args, const std::filesystem::path& cwd,
                     const std::vector<std::string>& env) {
  return WaitProgram(StartProgram(CliPath(), args, cwd, env));
}

nlohmann::json WithoutTimings(nlohmann::json j) {
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (it.key().find("seconds") != std::string::npos || it.key() == "solve_time_s") continue;
      out[it.key()] = WithoutTimings(it.value());
    }
    return out;
  }
  if (j.is_array()) {
    for (auto& x : j) x = WithoutTimings(x);
  }
  return j;
}

int CountLines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  if (!s.empty() && s.back() != '\n') ++n;
  return n;
}

namespace {

// A finite Fourier series per joint (base frequency 0.2 Hz, 5 harmonics) and its derivatives.
struct Trajectory {
  Eigen::Vector2d q, qd, qdd;
};
Trajectory FourierAt(double t) {
  const double w = 2.0 * std::numbers::pi * 0.2;
  Trajectory x{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  for (int j = 0; j < 2; ++j) {
    for (int l = 1; l <= 5; ++l) {
      const double a = 0.25 / l * (j == 0 ? 1.0 : -0.8), b = 0.15 / l * (j == 0 ? 0.7 : 1.0);
      const double wl = w * l, phase = wl * t + 0.3 * j;
      x.q(j) += a * std::sin(phase) + b * std::cos(phase);
      x.qd(j) += wl * (a * std::cos(phase) - b * std::sin(phase));
      x.qdd(j) += -wl * wl * (a * std::sin(phase) + b * std::cos(phase));
    }
  }
  return x;
}

}  // namespace

std::string FourierMotionCsv(const model::ArmParameters& arm, double seconds, double rate,
                             double q_noise, double u_noise, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::string csv = "t,q1,q2,u1,u2\n";
  const long n = static_cast<long>(seconds * rate);
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / rate;
    const Trajectory x = FourierAt(t);
    const Eigen::Vector2d u = model::InverseDynamics(arm, x.q, x.qd, x.qdd);
    csv += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", t,
                       x.q(0) + q_noise * normal(rng), x.q(1) + q_noise * normal(rng),
                       u(0) + u_noise * normal(rng), u(1) + u_noise * normal(rng));
  }
  return csv;
}

}  // namespace armctl::testing
