// The one way the station writes a file: a temporary beside the target,
// renamed into place; never onto the store, an SQLite file or through a
// symlink; an existing file only when replacing was asked for.
#include "app/common/output_file.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "db/store.hpp"

namespace bc::app {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void Put(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

class OutputFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("bc-output-file-test-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add);
    fs::remove_all(dir_);
  }
  /// Names in the folder, so a test sees any temporary left behind.
  std::vector<std::string> Listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }
  std::string P(const char* name) const { return (dir_ / name).string(); }
  OutputProblem ProblemOf(const std::string& path, const std::string& bytes,
                          const OutputPolicy& policy) {
    try {
      WriteOutputFile(path, bytes, policy);
    } catch (const OutputError& e) {
      what_ = e.what();
      return e.problem;
    }
    ADD_FAILURE() << path << " was written";
    return OutputProblem::kIo;
  }
  fs::path dir_;
  std::string what_;
};

TEST_F(OutputFileTest, WritesATemporaryBesideTheTargetAndRenamesIt) {
  const std::string target = P("table1.csv");
  {
    OutputFile out(target, {});
    EXPECT_EQ(fs::path(out.temp_path()).parent_path(), dir_);
    EXPECT_TRUE(fs::exists(out.temp_path()));
    out.Write("a,b\n");
    out.Write("1,2\n");
    EXPECT_FALSE(fs::exists(target)) << "the target appears only at Commit";
    out.Commit();
  }
  EXPECT_EQ(Slurp(target), "a,b\n1,2\n");
  EXPECT_EQ(Listing(), std::vector<std::string>{"table1.csv"});
}

TEST_F(OutputFileTest, AnUncommittedFileLeavesTheTargetAsItWas) {
  const std::string target = P("m.safetensors");
  Put(target, "the old model");
  {
    OutputFile out(target, {true, ""});
    out.Write("half a new mod");  // then an error unwinds past it
  }
  EXPECT_EQ(Slurp(target), "the old model");
  EXPECT_EQ(Listing(), std::vector<std::string>{"m.safetensors"});
}

TEST_F(OutputFileTest, ExistingFileNeedsReplace) {
  const std::string target = P("table1.tex");
  Put(target, "keep me");
  EXPECT_EQ(ProblemOf(target, "new", {}), OutputProblem::kExists);
  EXPECT_NE(what_.find(target), std::string::npos) << what_;
  EXPECT_NE(what_.find("--force"), std::string::npos) << what_;
  EXPECT_EQ(Slurp(target), "keep me");
  WriteOutputFile(target, "new", {true, ""});
  EXPECT_EQ(Slurp(target), "new");
  EXPECT_EQ(Listing(), std::vector<std::string>{"table1.tex"});
}

TEST_F(OutputFileTest, ReplacedFileKeepsItsPermissions) {
  const std::string target = P("table1.md");
  Put(target, "old");
  fs::permissions(target, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  WriteOutputFile(target, "new", {true, ""});
  EXPECT_EQ(fs::status(target).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
}

TEST_F(OutputFileTest, AFileThatAppearsBeforeCommitIsNotOverwritten) {
  const std::string target = P("sheet.png");
  {
    OutputFile out(target, {});
    out.Write("png");
    Put(target, "someone else's");
    EXPECT_THROW(
        {
          try {
            out.Commit();
          } catch (const OutputError& e) {
            EXPECT_EQ(e.problem, OutputProblem::kExists);
            throw;
          }
        },
        OutputError);
  }
  EXPECT_EQ(Slurp(target), "someone else's");
  EXPECT_EQ(Listing(), std::vector<std::string>{"sheet.png"});
}

TEST_F(OutputFileTest, RefusesASymlinkAndNeverFollowsIt) {
  const std::string real = P("real.csv");
  Put(real, "precious");
  fs::create_symlink(real, P("link.csv"));
  EXPECT_EQ(ProblemOf(P("link.csv"), "x", {true, ""}), OutputProblem::kSymlink);
  EXPECT_NE(what_.find("link.csv"), std::string::npos) << what_;
  EXPECT_NE(what_.find("symlink"), std::string::npos) << what_;
  EXPECT_EQ(what_.find("--force"), std::string::npos) << "--force would not help: " << what_;
  EXPECT_EQ(Slurp(real), "precious");
  EXPECT_TRUE(fs::is_symlink(P("link.csv")));
  // A dangling link would create its target: refused as well.
  fs::create_symlink(P("nowhere.csv"), P("dangling.csv"));
  EXPECT_EQ(ProblemOf(P("dangling.csv"), "x", {true, ""}), OutputProblem::kSymlink);
  EXPECT_FALSE(fs::exists(P("nowhere.csv")));
  EXPECT_EQ(Listing(), (std::vector<std::string>{"dangling.csv", "link.csv", "real.csv"}));
}

TEST_F(OutputFileTest, RefusesAnySqliteFileEvenWithReplace) {
  const std::string target = P("other.db");
  const std::string db = std::string("SQLite format 3\0", 16) + "pages of someone's records";
  Put(target, db);
  EXPECT_EQ(ProblemOf(target, "x", {true, ""}), OutputProblem::kSqlite);
  EXPECT_NE(what_.find("SQLite"), std::string::npos) << what_;
  EXPECT_EQ(what_.find("--force"), std::string::npos) << what_;
  EXPECT_EQ(Slurp(target), db);
}

TEST_F(OutputFileTest, RefusesTheOpenStoreItsSideFilesAndItsHardLinks) {
  const std::string store_path = P("station.db");
  db::Store store(store_path);
  Put(P("notes.txt"), "");  // so the store is not the only file
  for (const std::string& target :
       {store_path, store_path + "-wal", store_path + "-shm", store_path + "-journal",
        (dir_ / "." / "station.db").string()}) {
    EXPECT_EQ(ProblemOf(target, "x", {true, store_path}), OutputProblem::kStore) << target;
    EXPECT_EQ(what_.find("--force"), std::string::npos) << what_;
  }
  fs::create_hard_link(store_path, P("alias.bin"));
  EXPECT_EQ(ProblemOf(P("alias.bin"), "x", {true, store_path}), OutputProblem::kStore);
  EXPECT_NO_THROW(store.ListDemos());
}

TEST_F(OutputFileTest, RefusesAFolder) {
  fs::create_directories(dir_ / "frames");
  EXPECT_EQ(ProblemOf(P("frames"), "x", {true, ""}), OutputProblem::kNotRegular);
}

TEST_F(OutputFileTest, FullDiskLeavesNoTemporaryAndTheOldFile) {
  const std::string target = P("m.safetensors");
  Put(target, "the old model");
  // A file-size limit makes write() fail as a full disk does (EFBIG instead of ENOSPC).
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  rlimit small = old;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const OutputProblem problem = ProblemOf(target, std::string(100000, 'w'), {true, ""});
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_EQ(problem, OutputProblem::kIo);
  EXPECT_NE(what_.find("write failed"), std::string::npos) << what_;
  EXPECT_EQ(Slurp(target), "the old model");
  EXPECT_EQ(Listing(), std::vector<std::string>{"m.safetensors"});
}

TEST_F(OutputFileTest, UnwritableFolderIsOneErrorAndLeavesNothing) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes into any folder";
  fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec);
  EXPECT_EQ(ProblemOf(P("table1.csv"), "x", {}), OutputProblem::kIo);
  EXPECT_NE(what_.find("cannot create"), std::string::npos) << what_;
  fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add);
  EXPECT_TRUE(Listing().empty());
}

TEST_F(OutputFileTest, ExistsNeverFollowsALink) {
  EXPECT_FALSE(OutputTargetExists(P("a.csv")));
  fs::create_symlink(P("missing"), P("a.csv"));
  EXPECT_TRUE(OutputTargetExists(P("a.csv")));
}

}  // namespace
}  // namespace bc::app
