#include "armctl/io/output_folder.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "armctl/report/figures.hpp"
#include "support/test_support.hpp"

namespace armctl::io {
namespace {

namespace fs = std::filesystem;

class OutputFolderTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("output-folder"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST(NormalizedOutputPathTest, ATrailingSeparatorNamesTheSameFolder) {
  EXPECT_EQ(NormalizedOutputPath("out/"), fs::path("out"));
  EXPECT_EQ(NormalizedOutputPath("out//"), fs::path("out"));
  EXPECT_EQ(NormalizedOutputPath("out/."), fs::path("out"));
  EXPECT_EQ(NormalizedOutputPath("./a/../out/"), fs::path("out"));
  EXPECT_EQ(NormalizedOutputPath("/tmp/x/"), fs::path("/tmp/x"));
  EXPECT_EQ(NormalizedOutputPath("/"), fs::path("/"));
  // What names no folder of its own stays what it is, and is refused as such.
  EXPECT_EQ(NormalizedOutputPath("."), fs::path("."));
  EXPECT_NE(OutputFolderRefusal("./").find("working folder"), std::string::npos);
  EXPECT_NE(OutputFolderRefusal("a/..").find("working folder"), std::string::npos);
}

TEST_F(OutputFolderTest, NewFolderAppearsOnlyAtCommit) {
  {
    OutputFolder out(dir_ / "a" / "b", "test");
    out.Write("x/y.txt", "hello");
    EXPECT_FALSE(fs::exists(dir_ / "a" / "b"));
    out.Commit();
  }
  EXPECT_EQ(testing::ReadText(dir_ / "a" / "b" / "x" / "y.txt"), "hello");
  EXPECT_EQ(testing::ReadText(dir_ / "a" / "b" / kOutputMarker).rfind("written by armctl test", 0),
            0u);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_ / "a"), fs::directory_iterator()), 1);
}

TEST_F(OutputFolderTest, UncommittedLeavesNothing) {
  {
    OutputFolder out(dir_ / "c", "test");
    out.Write("f", "x");
  }
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(OutputFolderTest, ReplacesOnlyItsOwnOrEmptyFolders) {
  fs::create_directories(dir_ / "empty");
  {
    OutputFolder out(dir_ / "empty", "test");
    out.Write("f", "1");
    out.Commit();
  }
  EXPECT_EQ(testing::ReadText(dir_ / "empty" / "f"), "1");
  {
    OutputFolder out(dir_ / "empty", "test");
    out.Write("g", "2");
    out.Commit();
  }  // ours now
  EXPECT_FALSE(fs::exists(dir_ / "empty" / "f"));
  EXPECT_EQ(testing::ReadText(dir_ / "empty" / "g"), "2");
  fs::create_directories(dir_ / "foreign");
  testing::WriteText(dir_ / "foreign" / "keep", "k");
  EXPECT_THROW(OutputFolder(dir_ / "foreign", "test"), FilesystemError);
  testing::WriteText(dir_ / "foreign" / kOutputMarker, "forged but not armctl's text");
  EXPECT_THROW(OutputFolder(dir_ / "foreign", "test"), FilesystemError);
  EXPECT_EQ(testing::ReadText(dir_ / "foreign" / "keep"), "k");
  // An earlier armctl's marker lists no files: its folder cannot be told from the user's.
  testing::WriteText(dir_ / "foreign" / kOutputMarker, "written by armctl reproduce\n");
  try {
    OutputFolder refused(dir_ / "foreign", "test");
    ADD_FAILURE() << "a folder whose marker lists nothing was accepted";
  } catch (const FilesystemError& e) {
    EXPECT_NE(std::string(e.what()).find("earlier armctl"), std::string::npos) << e.what();
  }
  EXPECT_EQ(testing::ReadText(dir_ / "foreign" / "keep"), "k");
}

// The target changing into a foreign folder during the run is noticed at Commit, and the
// foreign folder survives untouched.
TEST_F(OutputFolderTest, ATargetThatTurnedForeignIsNotReplaced) {
  OutputFolder out(dir_ / "t", "test");
  fs::create_directories(dir_ / "t");
  testing::WriteText(dir_ / "t" / "keep", "k");
  EXPECT_THROW(out.Commit(), FilesystemError);
  EXPECT_EQ(testing::ReadText(dir_ / "t" / "keep"), "k");
}

TEST_F(OutputFolderTest, StaleStagingOfDeadProcessesIsRemoved) {
  const fs::path stale = dir_ / ".r.tmp-999999999-abcdef";  // no such process
  const fs::path alive = dir_ / fmt::format(".r.tmp-{}-abcdef", static_cast<long>(::getppid()));
  fs::create_directories(stale);
  fs::create_directories(alive);
  testing::WriteText(dir_ / ".r.tmp-notapid", "x");
  { OutputFolder out(dir_ / "r", "test"); }
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(alive));
  EXPECT_TRUE(fs::exists(dir_ / ".r.tmp-notapid"));
}

// A new file appears whole or not at all, and nothing already at the path is replaced: a file,
// a folder, a dangling link.
TEST_F(OutputFolderTest, WriteNewFileNeverReplacesAnything) {
  const fs::path file = dir_ / "ref.csv";
  WriteNewFile(file, "t,q1\n0,1\n");
  EXPECT_EQ(ReadFile(file), "t,q1\n0,1\n");
  EXPECT_EQ(fs::status(file).permissions() & fs::perms::others_read, fs::perms::others_read);
  EXPECT_THROW(WriteNewFile(file, "other"), FilesystemError);
  EXPECT_EQ(ReadFile(file), "t,q1\n0,1\n");
  fs::create_directories(dir_ / "folder");
  EXPECT_THROW(WriteNewFile(dir_ / "folder", "x"), FilesystemError);
  fs::create_symlink(dir_ / "nowhere", dir_ / "link");
  EXPECT_THROW(WriteNewFile(dir_ / "link", "x"), FilesystemError);
  EXPECT_FALSE(fs::exists(dir_ / "nowhere"));
  EXPECT_THROW(WriteNewFile(dir_ / "missing" / "ref.csv", "x"), FilesystemError);
  EXPECT_FALSE(fs::exists(dir_ / "missing"));
  // No staging file is left behind by any of these.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++entries;
  EXPECT_EQ(entries, 3);  // ref.csv, folder, link
}

TEST(GnuplotStringTest, NothingCanEndTheStringOrSubstitute) {
  EXPECT_EQ(report::GnuplotString("plain"), "'plain'");
  EXPECT_EQ(report::GnuplotString("it's"), "'it''s'");
  EXPECT_EQ(report::GnuplotString("a`rm`@m\nb"), "'a?rm??m?b'");
  EXPECT_EQ(report::GnuplotString("poles.gp'; system(\"touch p\"); x='"),
            "'poles.gp''; system(\"touch p\"); x='''");
}

}  // namespace
}  // namespace armctl::io
