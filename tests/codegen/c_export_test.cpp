// The exported C against the library: every unit of three scenarios compiled by gcc and clang
// with -std=c99 -Wall -Wextra -Werror -pedantic, run in the sampled-data simulator in place of
// the library's controller and observer; the discretisation of continuous observers against
// the continuous observer integrated in the same loop; the float build within its stated bound;
// the ARM Cortex-M build under qemu-user.

#include "armctl/codegen/c_export.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <memory>
#include <regex>
#include <sstream>

#include "armctl/fuzzy/fuzzy_loop.hpp"
#include "armctl/sim/simulator.hpp"
#include "armctl/study/closed_loop.hpp"
#include "codegen/compiled_unit.hpp"
#include "support/test_support.hpp"

namespace armctl {
namespace {

using codegen::ExportUnit;
using testing::CompiledController;
using testing::CompiledUnit;

// A scenario's designs and units, exported once for the whole test program.
struct ExportedScenario {
  scenario::Scenario scenario;
  study::DesignSet designs;
  std::vector<ExportUnit> units;
  std::filesystem::path dir;  // NAME.h and NAME.c of every unit
};

std::filesystem::path ScenarioPath(const std::string& file) {
  return file.rfind("export", 0) == 0
             ? std::filesystem::path(testing::SourceDir()) / "tests/data/scenarios" / file
             : std::filesystem::path(testing::SourceDir()) / "scenarios" / file;
}

const ExportedScenario& Exported(const std::string& file) {
  static std::map<std::string, std::unique_ptr<ExportedScenario>> cache;
  auto& e = cache[file];
  if (e) return *e;
  e = std::make_unique<ExportedScenario>();
  e->scenario = scenario::LoadScenarioFile(ScenarioPath(file));
  e->designs = study::DesignAll(e->scenario);
  e->units = codegen::PlanExport(e->scenario, {});
  e->dir = testing::MakeTempDir("codegen-" + e->scenario.name);
  for (const auto& unit : e->units) {
    const study::ObserverDesign* o =
        unit.observer ? e->designs.FindObserver(*unit.observer) : nullptr;
    testing::WriteUnit(
        e->dir, unit.name,
        codegen::ExportC(unit, e->scenario, *e->designs.FindController(unit.controller), o,
                         {"armctl (test)", file}));
  }
  return *e;
}

// The loop every comparison runs: the nonlinear arm under RK4 (fixed steps, so that no
// step-size decision can turn a rounding difference into a different trajectory), sampled at
// the unit's period with quantised, noisy encoders and velocity sensors.
sim::SimulationOptions SampledOptions(const ExportUnit& unit) {
  sim::SimulationOptions o;
  o.t_end = 1.0;
  o.integrator = sim::Integrator::kRk4;
  o.dt = 1e-4;
  o.output_dt = 1e-3;
  // The 2-link simulator's limits (the scenarios of this test are the 2-link arm's).
  const auto pair = [](const std::optional<Eigen::VectorXd>& v) {
    return v ? std::optional<Eigen::Vector2d>(*v) : std::nullopt;
  };
  o.torque_limit = pair(unit.torque_limit);
  o.rate_limit = pair(unit.rate_limit);
  sim::Sampling s;
  s.sample_time = unit.sample_time;
  s.sensor.q_resolution = 2 * M_PI / 65536;  // a 16-bit encoder
  s.sensor.noise_std << 1e-4, 1e-4, 2e-3, 2e-3;
  s.sensor.seed = 7;
  o.sampling = s;
  return o;
}

const study::ControllerDesign& ControllerOf(const ExportedScenario& e, const ExportUnit& u) {
  return *e.designs.FindController(u.controller);
}

// The operating point the unit regulates to (its NAME_OPERATING_STATE), and a start off it
// inside every TS model's box.
model::Vector4d OperatingState(const study::ControllerDesign& c) { return c.operating_point(); }
model::Vector4d StartOf(const study::ControllerDesign& c) {
  return OperatingState(c) + model::Vector4d(0.3, 0.2, 0.0, 0.0);
}

// The library's own digital controller: its controller block and the observer a digital
// controller runs (study::DigitalObserver), the estimate starting at the operating point.
sim::SimulationResult RunLibrary(const ExportedScenario& e, const ExportUnit& u,
                                 const sim::SimulationOptions& options) {
  const study::ControllerDesign& c = ControllerOf(e, u);
  study::LoopRequest request;
  request.controller = &c;
  const study::BuiltLoop loop = study::BuildLoop(e.scenario.plant, request, nullptr);
  std::unique_ptr<sim::DiscreteObserver> observer;
  if (u.observer)
    observer = study::DigitalObserver(*e.designs.FindObserver(*u.observer), u.sample_time);
  sim::ClosedLoop view = loop.View(StartOf(c), OperatingState(c));
  view.observer = observer.get();
  return sim::Simulate(view, options);
}

// The same loop with the compiled unit in place of the controller and observer.
sim::SimulationResult RunCompiled(const ExportedScenario& e, const ExportUnit& u,
                                  const sim::SimulationOptions& options,
                                  CompiledController* controller) {
  const sim::NonlinearPlant plant(e.scenario.plant);
  sim::ClosedLoop loop;
  loop.plant = &plant;
  loop.controller = controller;
  loop.x0 = StartOf(ControllerOf(e, u));
  return sim::Simulate(loop, options);
}

// The loop with the library's continuous observer, integrated with the plant (its measurement
// and torque held as the hold gives them).
sim::SimulationResult RunContinuousObserver(const ExportedScenario& e, const ExportUnit& u,
                                            const sim::SimulationOptions& options) {
  const study::ControllerDesign& c = ControllerOf(e, u);
  study::LoopRequest request;
  request.controller = &c;
  request.observer = e.designs.FindObserver(*u.observer);
  const study::BuiltLoop loop = study::BuildLoop(e.scenario.plant, request, nullptr);
  return sim::Simulate(loop.View(StartOf(c), OperatingState(c)), options);
}

double MaxAbs(const Eigen::MatrixXd& M) { return M.size() ? M.cwiseAbs().maxCoeff() : 0.0; }

struct CompilerCase {
  std::string scenario_file;
  std::string compiler;
};

class ExportedUnitTest : public ::testing::TestWithParam<CompilerCase> {};

TEST_P(ExportedUnitTest, EveryUnitRunsAsTheLibrarysOwnDigitalController) {
  const ExportedScenario& e = Exported(GetParam().scenario_file);
  ASSERT_FALSE(e.units.empty());
  for (const ExportUnit& u : e.units) {
    SCOPED_TRACE(u.name);
    // The templates left nothing of themselves: no tag ({{ then a name; a C initializer's {{
    // is followed by a number) and no blank line doubled by a section not rendered.
    for (const char* ext : {".h", ".c"}) {
      const std::string text = testing::ReadText(e.dir / (u.name + ext));
      EXPECT_FALSE(std::regex_search(text, std::regex(R"(\{\{[#^/A-Za-z_])"))) << ext;
      EXPECT_EQ(text.find("\n\n\n"), std::string::npos) << ext;
    }
    CompiledUnit unit(e.dir, u.name, GetParam().compiler, false);
    unit.Init();
    EXPECT_EQ(unit.readings(), u.readings);
    CompiledController controller(&unit);
    const sim::SimulationOptions options = SampledOptions(u);
    const sim::SimulationResult library = RunLibrary(e, u, options);
    const sim::SimulationResult compiled = RunCompiled(e, u, options, &controller);
    ASSERT_TRUE(library.ok()) << library.message;
    ASSERT_TRUE(compiled.ok()) << compiled.message;
    ASSERT_EQ(library.x.rows(), compiled.x.rows());
    // A unit that did nothing would compare nothing: each moves the arm by tens of N m.
    EXPECT_GT(MaxAbs(library.u), 10.0);
    EXPECT_LE(MaxAbs(library.x - compiled.x), 1e-12);
    RecordProperty(u.name + "_state_difference",
                   fmt::format("{:.3g}", MaxAbs(library.x - compiled.x)));
    EXPECT_LE(MaxAbs(library.u - compiled.u), 1e-12 * std::max(1.0, MaxAbs(library.u)));
    if (u.torque_limit) {  // the C's own clamp, before the simulator's
      for (const auto& torque : controller.torques()) {
        EXPECT_LE(torque.cwiseAbs().cwiseQuotient(*u.torque_limit).maxCoeff(), 1.0);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Compilers, ExportedUnitTest,
                         ::testing::Values(CompilerCase{"thesis.toml", ARMCTL_TEST_GCC},
                                           CompilerCase{"thesis.toml", ARMCTL_TEST_CLANG},
                                           CompilerCase{"digital.toml", ARMCTL_TEST_GCC},
                                           CompilerCase{"digital.toml", ARMCTL_TEST_CLANG},
                                           CompilerCase{"export.toml", ARMCTL_TEST_GCC},
                                           CompilerCase{"export.toml", ARMCTL_TEST_CLANG},
                                           CompilerCase{"export_mpc.toml", ARMCTL_TEST_GCC},
                                           CompilerCase{"export_mpc.toml", ARMCTL_TEST_CLANG}),
                         [](const ::testing::TestParamInfo<CompilerCase>& info) {
                           std::string name =
                               info.param.scenario_file.substr(0,
                                                               info.param.scenario_file.find('.')) +
                               "_" + std::filesystem::path(info.param.compiler).filename().string();
                           return name;
                         });

const ExportUnit& UnitNamed(const ExportedScenario& e, const std::string& name) {
  for (const auto& u : e.units) {
    if (u.name == name) return u;
  }
  throw std::invalid_argument("no unit " + name);
}

// The discretised Luenberger observer is the continuous one solved exactly over each period:
// the continuous observer integrated by the simulator in the same sampled loop (dopri5 at
// tight tolerances, its measurement and torque held as the hold gives them) gives the same run.
TEST(ExportedObserverTest, ContinuousLuenbergerDiscretisedExactly) {
  for (const auto& [file, name] :
       {std::pair{"thesis.toml", "lqr1_obs"}, std::pair{"export.toml", "lqr_tilted_obs_tilted"}}) {
    SCOPED_TRACE(name);
    const ExportedScenario& e = Exported(file);
    const ExportUnit& u = UnitNamed(e, name);
    sim::SimulationOptions options = SampledOptions(u);
    options.integrator = sim::Integrator::kDopri5;
    options.rel_tol = 1e-12;
    options.abs_tol = 1e-13;
    const sim::SimulationResult reference = RunContinuousObserver(e, u, options);
    CompiledUnit unit(e.dir, u.name, ARMCTL_TEST_GCC, false);
    unit.Init();
    CompiledController controller(&unit);
    const sim::SimulationResult compiled = RunCompiled(e, u, options, &controller);
    ASSERT_TRUE(reference.ok() && compiled.ok());
    EXPECT_LE(MaxAbs(reference.x - compiled.x), 1e-9);
    RecordProperty(std::string(name) + "_state_difference",
                   fmt::format("{:.3g}", MaxAbs(reference.x - compiled.x)));
    EXPECT_LE(MaxAbs(reference.u - compiled.u), 1e-7 * MaxAbs(reference.u));
  }
}

// The fuzzy observer's discretisation holds the memberships over a period: against the
// continuous observer in the same loop it is close, and closer at a shorter period (first
// order over a run: O(T^2) per period).
TEST(ExportedObserverTest, ContinuousFuzzyObserverDiscretisedToFirstOrder) {
  const ExportedScenario& e = Exported("export.toml");
  const ExportUnit& base = UnitNamed(e, "pdc16_tso16");
  const study::ControllerDesign& c = ControllerOf(e, base);
  std::vector<double> errors;
  for (const double T : {4e-3, 2e-3, 1e-3}) {
    ExportUnit u = base;
    u.sample_time = T;
    const std::string name = fmt::format("pdc16_tso16_{}us", static_cast<int>(T * 1e6));
    u.name = name;
    testing::WriteUnit(e.dir, name,
                       codegen::ExportC(u, e.scenario, c, e.designs.FindObserver(*u.observer),
                                        {"armctl (test)", "export.toml"}));
    sim::SimulationOptions options = SampledOptions(u);
    options.sampling->sensor = {};  // exact readings: the difference is the discretisation's
    const sim::SimulationResult reference = RunContinuousObserver(e, u, options);
    CompiledUnit unit(e.dir, name, ARMCTL_TEST_GCC, false);
    unit.Init();
    CompiledController controller(&unit);
    const sim::SimulationResult compiled = RunCompiled(e, u, options, &controller);
    ASSERT_TRUE(reference.ok() && compiled.ok());
    errors.push_back(MaxAbs(reference.x - compiled.x));
  }
  RecordProperty("state_differences_4_2_1_ms",
                 fmt::format("{:.3g} {:.3g} {:.3g}", errors[0], errors[1], errors[2]));
  EXPECT_LT(errors[2], 1e-3);
  EXPECT_GT(errors[0] / errors[1], 1.5);
  EXPECT_GT(errors[1] / errors[2], 1.5);
}

// The float build, fed the readings of the double build's closed-loop run, stays within the
// bound the header states, on every unit.
TEST(ExportedFloatTest, FloatBuildWithinItsStatedBound) {
  for (const char* file : {"thesis.toml", "digital.toml", "export.toml"}) {
    const ExportedScenario& e = Exported(file);
    for (const ExportUnit& u : e.units) {
      SCOPED_TRACE(u.name);
      CompiledUnit exact(e.dir, u.name, ARMCTL_TEST_GCC, false);
      CompiledUnit single(e.dir, u.name, ARMCTL_TEST_GCC, true);
      exact.Init();
      single.Init();
      CompiledController controller(&exact);
      ASSERT_TRUE(RunCompiled(e, u, SampledOptions(u), &controller).ok());
      double worst = 0.0, largest_error = 0.0;
      for (size_t k = 0; k < controller.readings().size(); ++k) {
        const Eigen::Vector2d u_float = single.Step(controller.readings()[k]);
        const Eigen::Vector2d& u_double = controller.torques()[k];
        for (int i = 0; i < 2; ++i) {
          const double error = std::abs(u_float(i) - u_double(i));
          const double bound =
              codegen::kFloatTorqueAbs + codegen::kFloatTorqueRel * std::abs(u_double(i));
          worst = std::max(worst, error / bound);
          largest_error = std::max(largest_error, error);
        }
      }
      EXPECT_LE(worst, 1.0) << "largest float error " << largest_error << " N m";
      // Single precision, not double: the comparison is of two different builds.
      EXPECT_GT(largest_error, 0.0);
      RecordProperty(u.name + "_float_error", fmt::format("{:.3g}", largest_error));
    }
  }
}

// A freestanding program for qemu-user: NAME_step on the given readings, each torque printed
// as the 16 hex digits of its double, through Linux's write and exit system calls (no C
// library start-up, no semihosting).
std::string ArmHarness(const std::string& name, const std::vector<Eigen::Vector4d>& readings) {
  std::string table;
  for (const auto& r : readings) {
    table += fmt::format("  {{{:.17g}, {:.17g}, {:.17g}, {:.17g}}},\n", r(0), r(1), r(2), r(3));
  }
  return fmt::format(
      "#include \"{0}.h\"\n"
      "static long linux_call(long number, long a, long b, long c) {{\n"
      "  register long r0 __asm__(\"r0\") = a;\n"
      "  register long r1 __asm__(\"r1\") = b;\n"
      "  register long r2 __asm__(\"r2\") = c;\n"
      "  register long r7 __asm__(\"r7\") = number;\n"
      "  __asm__ volatile(\"svc 0\" : \"+r\"(r0) : \"r\"(r1), \"r\"(r2), \"r\"(r7) : \"memory\");\n"
      "  return r0;\n"
      "}}\n"
      "static const double readings[{1}][4] = {{\n{2}}};\n"
      "static void print_double(double v) {{\n"
      "  unsigned long long bits;\n"
      "  char text[17];\n"
      "  int i;\n"
      "  __builtin_memcpy(&bits, &v, sizeof bits);\n"
      "  for (i = 0; i < 16; ++i) text[i] = \"0123456789abcdef\"[(bits >> (60 - 4 * i)) & 15];\n"
      "  text[16] = '\\n';\n"
      "  linux_call(4, 1, (long)text, 17);\n"
      "}}\n"
      "void _start(void) {{\n"
      "  {0}_state s;\n"
      "  int k, i;\n"
      "  {0}_init(&s);\n"
      "  for (k = 0; k < {1}; ++k) {{\n"
      "    {0}_real y[{0}_NY], u[2];\n"
      "    for (i = 0; i < {0}_NY; ++i) y[i] = ({0}_real)readings[k][i];\n"
      "    {0}_step(&s, y, u);\n"
      "    print_double((double)u[0]);\n"
      "    print_double((double)u[1]);\n"
      "  }}\n"
      "  linux_call(1, 0, 0, 0);\n"
      "  for (;;) {{\n"
      "  }}\n"
      "}}\n",
      name, readings.size(), table);
}

std::vector<double> ParseHexDoubles(const std::string& text) {
  std::vector<double> values;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const unsigned long long bits = std::stoull(line, nullptr, 16);
    double v;
    std::memcpy(&v, &bits, sizeof v);
    values.push_back(v);
  }
  return values;
}

// Cross-compiled for a Cortex-M4 (Thumb-2, single-precision FPU, hard-float ABI: double in
// software) and run under qemu-user on the readings of a native closed-loop run: the double
// build gives the native torques to 1e-12, the float build (on the FPU) is within the bound.
// qemu-arm 7.2's user mode aborts loading any M-profile ELF (a page_set_flags assertion), so
// the program runs on an emulated Cortex-A15 in Thumb state: the same instruction encodings
// (the M4's Thumb-2 and VFPv4-SP are subsets of the A15's).
TEST(ExportedArmTest, CortexM4BuildUnderQemuGivesTheNativeTorques) {
  const std::string arm_gcc = ARMCTL_ARM_GCC, qemu = ARMCTL_QEMU_ARM;
  if (arm_gcc.empty() || qemu.empty()) {
    GTEST_SKIP() << "arm-none-eabi-gcc or qemu-arm not found at configure time "
                    "(gcc-arm-none-eabi, libnewlib-arm-none-eabi, qemu-user)";
  }
  for (const auto& [file, name] :
       {std::pair{"export.toml", "pdc16_tso16"}, std::pair{"thesis.toml", "lqr1_obs"},
        std::pair{"digital.toml", "pdc_100hz_tso_100hz"},
        std::pair{"export_mpc.toml", "mpc_10ms"}}) {
    SCOPED_TRACE(name);
    const ExportedScenario& e = Exported(file);
    const ExportUnit& u = UnitNamed(e, name);
    CompiledUnit native(e.dir, u.name, ARMCTL_TEST_GCC, false);
    native.Init();
    CompiledController controller(&native);
    sim::SimulationOptions options = SampledOptions(u);
    options.t_end = 0.3;
    ASSERT_TRUE(RunCompiled(e, u, options, &controller).ok());
    const std::vector<Eigen::Vector4d>& readings = controller.readings();
    testing::WriteText(e.dir / (u.name + "-arm.c"), ArmHarness(u.name, readings));
    for (const bool single : {false, true}) {
      SCOPED_TRACE(single ? "float" : "double");
      const std::string elf = u.name + (single ? "-arm-float.elf" : "-arm.elf");
      const std::vector<std::string> target = {"-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard",
                                               "-mfpu=fpv4-sp-d16", "-O2"};
      std::vector<std::string> unit_args = testing::kStrictC99;
      unit_args.insert(unit_args.end(), target.begin(), target.end());
      if (single) unit_args.push_back(fmt::format("-D{}_USE_FLOAT", u.name));
      unit_args.insert(unit_args.end(), {"-c", u.name + ".c", "-o", elf + ".o"});
      testing::RunCompiler(arm_gcc, unit_args, e.dir);
      std::vector<std::string> link_args = {"-std=gnu99", "-Wall", "-Werror"};
      link_args.insert(link_args.end(), target.begin(), target.end());
      if (single) link_args.push_back(fmt::format("-D{}_USE_FLOAT", u.name));
      link_args.insert(link_args.end(), {"-nostartfiles", "-static", u.name + "-arm.c", elf + ".o",
                                         "-o", elf, "-lm", "-lc"});
      testing::RunCompiler(arm_gcc, link_args, e.dir);
      const testing::CliResult run =
          testing::WaitProgram(testing::StartProgram(qemu, {"-cpu", "cortex-a15", elf}, e.dir));
      ASSERT_EQ(run.exit_code, 0) << run.err;
      const std::vector<double> torques = ParseHexDoubles(run.out);
      ASSERT_EQ(torques.size(), 2 * readings.size());
      double worst = 0.0;
      for (size_t k = 0; k < readings.size(); ++k) {
        for (int i = 0; i < 2; ++i) {
          const double expected = controller.torques()[k](i);
          const double error = std::abs(torques[2 * k + static_cast<size_t>(i)] - expected);
          const double bound =
              single ? codegen::kFloatTorqueAbs + codegen::kFloatTorqueRel * std::abs(expected)
                     : 1e-12 * std::max(1.0, std::abs(expected));
          worst = std::max(worst, error / bound);
        }
      }
      EXPECT_LE(worst, 1.0);
      RecordProperty(fmt::format("{}_{}_worst", u.name, single ? "float" : "double"),
                     fmt::format("{:.3g}", worst));
    }
  }
}

}  // namespace
}  // namespace armctl
