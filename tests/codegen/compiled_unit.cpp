#include "codegen/compiled_unit.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "support/test_support.hpp"

namespace armctl::testing {

void WriteUnit(const std::filesystem::path& dir, const std::string& name,
               const codegen::CFiles& files) {
  WriteText(dir / (name + ".h"), files.header);
  WriteText(dir / (name + ".c"), files.source);
}

void RunCompiler(const std::string& compiler, const std::vector<std::string>& args,
                 const std::filesystem::path& dir) {
  const CliResult r = WaitProgram(StartProgram(compiler, args, dir));
  if (r.exit_code != 0) {
    throw std::runtime_error(
        fmt::format("{} {} failed ({}):\n{}", compiler, fmt::join(args, " "), r.exit_code, r.err));
  }
}

namespace {

// A tracking law's entry points: its desired motion and its own state (zero entries without).
std::string TrackingWrapper(const std::string& name, bool tracking, bool law_state) {
  std::string s =
      "void unit_set_desired(void* s, const double* q, const double* qd, const double* qdd);\n"
      "int unit_law_state(const void* s, double* w);\n";
  s += tracking
           ? fmt::format(
                 "void unit_set_desired(void* s, const double* q, const double* qd,\n"
                 "                      const double* qdd) {{\n"
                 "  {0}_real a[{0}_NU], b[{0}_NU], c[{0}_NU];\n"
                 "  int i;\n"
                 "  for (i = 0; i < {0}_NU; ++i) {{\n"
                 "    a[i] = ({0}_real)q[i], b[i] = ({0}_real)qd[i], c[i] = ({0}_real)qdd[i];\n"
                 "  }}\n"
                 "  {0}_set_desired(({0}_state*)s, a, b, c);\n"
                 "}}\n",
                 name)
           : "void unit_set_desired(void* s, const double* q, const double* qd,\n"
             "                      const double* qdd) {\n"
             "  (void)s, (void)q, (void)qd, (void)qdd;\n"
             "}\n";
  s += law_state ? fmt::format(
                       "int unit_law_state(const void* s, double* w) {{\n"
                       "  int i;\n"
                       "  if (w) for (i = 0; i < {0}_NW; ++i) w[i] = ((const {0}_state*)s)->w[i];\n"
                       "  return {0}_NW;\n"
                       "}}\n",
                       name)
                 : "int unit_law_state(const void* s, double* w) {\n"
                   "  (void)s, (void)w;\n"
                   "  return 0;\n"
                   "}\n";
  return s;
}

// Generic entry points over the unit's own, in double whatever the unit's precision.
std::string Wrapper(const std::string& name, bool tracking, bool law_state) {
  return fmt::format(
             "#include \"{0}.h\"\n"
             "size_t unit_state_size(void);\n"
             "int unit_readings(void);\n"
             "int unit_states(void);\n"
             "int unit_torques(void);\n"
             "void unit_init(void* s);\n"
             "void unit_init_estimate(void* s, const double* x);\n"
             "void unit_step(void* s, const double* y, double* u);\n"
             "size_t unit_state_size(void) {{ return sizeof({0}_state); }}\n"
             "int unit_readings(void) {{ return {0}_NY; }}\n"
             "int unit_states(void) {{ return {0}_NX; }}\n"
             "int unit_torques(void) {{ return {0}_NU; }}\n"
             "void unit_init(void* s) {{ {0}_init(({0}_state*)s); }}\n"
             "void unit_init_estimate(void* s, const double* x) {{\n"
             "  {0}_real xr[{0}_NX];\n"
             "  int i;\n"
             "  for (i = 0; i < {0}_NX; ++i) xr[i] = ({0}_real)x[i];\n"
             "  {0}_init_estimate(({0}_state*)s, xr);\n"
             "}}\n"
             "void unit_step(void* s, const double* y, double* u) {{\n"
             "  {0}_real yr[{0}_NY], ur[{0}_NU];\n"
             "  int i;\n"
             "  for (i = 0; i < {0}_NY; ++i) yr[i] = ({0}_real)y[i];\n"
             "  {0}_step(({0}_state*)s, yr, ur);\n"
             "  for (i = 0; i < {0}_NU; ++i) u[i] = ur[i];\n"
             "}}\n",
             name) +
         TrackingWrapper(name, tracking, law_state);
}

}  // namespace

CompiledUnit::CompiledUnit(const std::filesystem::path& dir, const std::string& name,
                           const std::string& compiler, bool use_float) {
  const std::string tag =
      fmt::format("{}-{}{}", name, std::filesystem::path(compiler).filename().string(),
                  use_float ? "-float" : "");
  // What the unit's header declares beyond every unit's API.
  const std::string header = ReadText(dir / (name + ".h"));
  const bool tracking = header.find(name + "_set_desired(") != std::string::npos;
  const bool law_state = header.find("#define " + name + "_NW ") != std::string::npos;
  WriteText(dir / (tag + "-wrapper.c"), Wrapper(name, tracking, law_state));
  std::vector<std::string> args = kStrictC99;
  args.insert(args.end(), {"-O2", "-fPIC", "-shared"});
  if (use_float) args.push_back(fmt::format("-D{}_USE_FLOAT", name));
  args.insert(args.end(), {name + ".c", tag + "-wrapper.c", "-o", "lib" + tag + ".so", "-lm"});
  RunCompiler(compiler, args, dir);
  library_ = std::make_unique<platform::SharedLibrary>((dir / ("lib" + tag + ".so")).string());
  const auto size = library_->Get<size_t()>("unit_state_size")();
  readings_ = library_->Get<int()>("unit_readings")();
  states_ = library_->Get<int()>("unit_states")();
  torques_ = library_->Get<int()>("unit_torques")();
  init_ = library_->Get<void(void*)>("unit_init");
  init_estimate_ = library_->Get<void(void*, const double*)>("unit_init_estimate");
  step_ = library_->Get<void(void*, const double*, double*)>("unit_step");
  set_desired_ =
      library_->Get<void(void*, const double*, const double*, const double*)>("unit_set_desired");
  law_state_ = library_->Get<int(const void*, double*)>("unit_law_state");
  state_.assign(size / sizeof(double) + 1, 0.0);
}

void CompiledUnit::Init() { init_(state_.data()); }

void CompiledUnit::InitEstimate(const Eigen::VectorXd& xhat0) {
  if (xhat0.size() != states_) throw std::invalid_argument("InitEstimate: not NX entries");
  init_estimate_(state_.data(), xhat0.data());
}

Eigen::VectorXd CompiledUnit::Step(const Eigen::VectorXd& reading) {
  if (reading.size() < readings_) throw std::invalid_argument("Step: fewer than NY entries");
  Eigen::VectorXd u(torques_);
  step_(state_.data(), reading.data(), u.data());
  return u;
}

void CompiledUnit::SetDesired(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                              const Eigen::VectorXd& qdd) {
  if (q.size() != torques_ || qd.size() != torques_ || qdd.size() != torques_) {
    throw std::invalid_argument("SetDesired: not NU entries");
  }
  set_desired_(state_.data(), q.data(), qd.data(), qdd.data());
}

Eigen::VectorXd CompiledUnit::LawState() const {
  Eigen::VectorXd w(law_state_(state_.data(), nullptr));
  law_state_(state_.data(), w.data());
  return w;
}

Eigen::Vector2d CompiledController::Control(const Eigen::Vector4d& reading) const {
  const Eigen::Vector2d u = unit_->Step(reading);
  readings_.push_back(reading);
  torques_.push_back(u);
  return u;
}

}  // namespace armctl::testing
