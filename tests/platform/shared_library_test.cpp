// The lazily opened libraries: the loader's errors reach the caller by name, and a command
// opens only the libraries it uses (seen from the dynamic loader's own trace, LD_DEBUG=files).

#include "armctl/platform/shared_library.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace armctl {
namespace {

using platform::LibraryUnavailable;
using platform::SharedLibrary;

TEST(SharedLibraryTest, ASymbolIsTheLibrarysOwnFunction) {
  const SharedLibrary libm("libm.so.6");
  auto* cosine = libm.Get<double(double)>("cos");
  for (double x : {0.0, 0.5, 2.0, -3.0}) EXPECT_EQ(cosine(x), std::cos(x)) << x;
}

TEST(SharedLibraryTest, AMissingLibraryIsNamed) {
  try {
    SharedLibrary("libarmctl-no-such-library.so.7");
    FAIL() << "opened a library that does not exist";
  } catch (const LibraryUnavailable& e) {
    EXPECT_NE(std::string(e.what()).find("libarmctl-no-such-library.so.7"), std::string::npos)
        << e.what();
  }
}

TEST(SharedLibraryTest, AMissingSymbolIsNamedWithItsLibrary) {
  const SharedLibrary libm("libm.so.6");
  try {
    libm.Address("armctl_no_such_symbol");
    FAIL() << "found a symbol that does not exist";
  } catch (const LibraryUnavailable& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("armctl_no_such_symbol"), std::string::npos) << what;
    EXPECT_NE(what.find("libm.so.6"), std::string::npos) << what;
  }
}

int NotExported() { return 7; }

}  // namespace
}  // namespace armctl

// A hook as CSDP's user_exit is: exported by the executable (tests/CMakeLists.txt gives this
// test binary the same link option the lmi module gives every executable for user_exit).
extern "C" int armctl_test_exported_hook() { return 11; }

namespace armctl {
namespace {

// A library opened later finds a hook by name in the global scope: the exported definition is
// accepted as it is, an unexported one is refused by name.
TEST(SharedLibraryTest, AHookMustBeTheGlobalDefinition) {
  EXPECT_NO_THROW(platform::RequireGlobalDefinition(
      "armctl_test_exported_hook", reinterpret_cast<void*>(&armctl_test_exported_hook)));
  try {
    platform::RequireGlobalDefinition("armctl_not_exported", reinterpret_cast<void*>(&NotExported));
    FAIL() << "an unexported definition was accepted";
  } catch (const LibraryUnavailable& e) {
    EXPECT_NE(std::string(e.what()).find("armctl_not_exported"), std::string::npos) << e.what();
  }
}

// The libraries whose loading made every command slow, as the loader names them.
const std::vector<std::string> kLazyLibraries = {
    "libmujoco", "liblapacke", "libsdp.so", "libdsdp", "libopenblas", "liblapack.so", "libblas.so"};

// The loader's trace of `args`: one "file=<name>" line per library it opens.
std::string LoaderTrace(const std::vector<std::string>& args) {
  const auto dir = testing::MakeTempDir("loader");
  const auto r = testing::RunCliArgs(args, dir, {"LD_DEBUG=files"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::filesystem::remove_all(dir);
  return r.err;
}

bool Opened(const std::string& trace, const std::string& library) {
  return trace.find("file=" + library) != std::string::npos;
}

TEST(StartUpTest, LinearizeOpensNoSolverOrSimulatorLibrary) {
  const std::string trace = LoaderTrace({"linearize", "--json"});
  ASSERT_TRUE(Opened(trace, "libstdc++")) << "no loader trace:\n" << trace;
  for (const auto& library : kLazyLibraries) EXPECT_FALSE(Opened(trace, library)) << library;
}

TEST(StartUpTest, EachLibraryOpensWhereItIsUsed) {
  const std::string lqr = LoaderTrace({"design", "--only", "lqr1"});
  EXPECT_TRUE(Opened(lqr, "liblapacke")) << lqr;
  EXPECT_FALSE(Opened(lqr, "libmujoco"));
  EXPECT_FALSE(Opened(lqr, "libsdp.so"));
  const std::string version = LoaderTrace({"--version"});
  EXPECT_TRUE(Opened(version, "libmujoco")) << version;
}

}  // namespace
}  // namespace armctl
