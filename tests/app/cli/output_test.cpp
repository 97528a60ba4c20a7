// Every command that writes a file, through the real binary: never onto the
// open store or another SQLite file, never through a symlink, an existing
// file only with --force; a refusal is one line, a non-zero exit, and no
// byte changed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "tests/app/cli/cli_run.hpp"
#include "tests/test_paths.hpp"

namespace {

namespace fs = std::filesystem;

using bc::testing::Lines;
using bc::testing::RunResult;
using bc::testing::Slurp;

RunResult Bcstation(const std::string& args) {
  return bc::testing::RunBinary(bc::testing::BinaryPath(), args);
}

std::size_t Hash(const fs::path& p) { return std::hash<std::string>{}(Slurp(p)); }

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// One store with three demos and one model, shared by the suite (training is the slow part).
class CliOutput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = bc::testing::FreshTempFolder("cli-output-test");
    store_ = (root_ / "store.db").string();
    ASSERT_EQ(Bcstation("collect --sim --count 3 --quiet --db " + store_).code, 0);
    const RunResult train =
        Bcstation("train --rep delta --demos 1 --epochs 1 --min-steps 10 --quiet --db " + store_);
    ASSERT_EQ(train.code, 0) << train.out;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  void SetUp() override {
    dir_ = root_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir_);
    // Let SQLite fold the WAL into the file so the store's bytes compare stably.
    ASSERT_EQ(Bcstation("db check --db " + store_).code, 0);
  }

  /// A refusal: non-zero, one line naming `file` and saying `says`.
  static void ExpectRefused(const std::string& args, const std::string& file,
                            const std::string& says, bool mentions_force) {
    const RunResult r = Bcstation(args);
    EXPECT_NE(r.code, 0) << args << ": " << r.out;
    EXPECT_EQ(Lines(r.out), 1) << args << ": " << r.out;
    EXPECT_TRUE(Has(r.out, file)) << args << ": " << r.out;
    EXPECT_TRUE(Has(r.out, says)) << args << ": " << r.out;
    EXPECT_EQ(Has(r.out, "--force"), mentions_force) << args << ": " << r.out;
  }

  /// No temporary left in the test's folder.
  void ExpectNoTemporaries() const {
    for (const auto& e : fs::recursive_directory_iterator(dir_)) {
      EXPECT_NE(e.path().extension(), ".tmp") << e.path();
    }
  }

  std::string Db() const { return " --db " + store_; }

  static inline fs::path root_;
  static inline std::string store_;
  fs::path dir_;
};

TEST_F(CliOutput, ModelExportOntoTheOpenStoreIsRefusedAndTheStoreKept) {
  const std::size_t before = Hash(store_);
  for (const std::string& o : {store_, store_ + "-wal", store_ + "-shm"}) {
    for (const char* force : {"", " --force"}) {
      ExpectRefused("model export 1 -o " + o + force + Db(), o, "open store", false);
    }
  }
  EXPECT_EQ(Hash(store_), before);
  const RunResult list = Bcstation("models list" + Db());
  EXPECT_EQ(list.code, 0) << list.out;
  EXPECT_TRUE(Has(list.out, "delta")) << list.out;
}

TEST_F(CliOutput, ReportOntoTheOpenStoreIsRefusedAndTheStoreKept) {
  const std::size_t before = Hash(store_);
  for (const char* force : {"", " --force"}) {
    ExpectRefused("report --format csv -o " + store_ + force + Db(), store_, "open store", false);
  }
  // The same file by another name is still the store.
  const std::string alias = (fs::path(store_).parent_path() / "." / "store.db").string();
  ExpectRefused("report -o " + alias + " --force" + Db(), alias, "open store", false);
  EXPECT_EQ(Hash(store_), before);
  EXPECT_EQ(Bcstation("db check" + Db()).code, 0);
}

TEST_F(CliOutput, AnotherSqliteFileIsRefusedEvenWithForce) {
  const fs::path other = dir_ / "other.db";
  fs::copy_file(store_, other);
  const std::size_t before = Hash(other);
  ExpectRefused("report -o " + other.string() + " --force" + Db(), other.string(), "SQLite", false);
  ExpectRefused("model export 1 -o " + other.string() + " --force" + Db(), other.string(), "SQLite",
                false);
  ExpectRefused("demos show 1 --sheet " + other.string() + " --force" + Db(), other.string(),
                "SQLite", false);
  EXPECT_EQ(Hash(other), before);
}

TEST_F(CliOutput, SymlinksAreRefusedAndTheirTargetsKept) {
  const fs::path real = dir_ / "real.txt";
  std::ofstream(real) << "precious\n";
  const fs::path link = dir_ / "link.out";
  fs::create_symlink(real, link);
  const std::string l = link.string();
  for (const std::string& args :
       {"report --format latex -o " + l, "model export 1 -o " + l, "demos show 1 --sheet " + l}) {
    ExpectRefused(args + " --force" + Db(), l, "symlink", false);
  }
  // A link to the store is the worst case of all.
  const fs::path to_store = dir_ / "store-link.db";
  fs::create_symlink(store_, to_store);
  const std::size_t store_before = Hash(store_);
  ExpectRefused("report -o " + to_store.string() + " --force" + Db(), to_store.string(), "symlink",
                false);
  EXPECT_EQ(Hash(store_), store_before);
  // --png DIR through a linked folder.
  fs::create_directories(dir_ / "elsewhere");
  fs::create_directory_symlink(dir_ / "elsewhere", dir_ / "frames");
  ExpectRefused("demos show 1 --png " + (dir_ / "frames").string() + " --force" + Db(),
                (dir_ / "frames").string(), "symlink", false);
  EXPECT_TRUE(fs::is_empty(dir_ / "elsewhere"));
  EXPECT_EQ(Slurp(real), "precious\n");
  ExpectNoTemporaries();
}

TEST_F(CliOutput, ExistingReportIsReplacedOnlyWithForce) {
  const fs::path tex = dir_ / "table1.tex";
  std::ofstream(tex) << "my own notes\n";
  const std::size_t before = Hash(tex);
  ExpectRefused("report --format latex --table table1 -o " + tex.string() + Db(), tex.string(),
                "exists", true);
  EXPECT_EQ(Hash(tex), before);
  const RunResult r =
      Bcstation("report --format latex --table table1 -o " + tex.string() + " --force" + Db());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(Has(Slurp(tex), "\\begin{tabular}")) << Slurp(tex);
  ExpectNoTemporaries();
}

TEST_F(CliOutput, ExistingModelFileIsReplacedOnlyWithForce) {
  const fs::path st = dir_ / "m.safetensors";
  std::ofstream(st) << "an older export\n";
  const std::size_t before = Hash(st);
  ExpectRefused("model export 1 -o " + st.string() + Db(), st.string(), "exists", true);
  EXPECT_EQ(Hash(st), before);
  const RunResult r = Bcstation("model export 1 -o " + st.string() + " --force" + Db());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(Hash(st), before);
  // What was written is a whole model: it imports.
  const fs::path scratch = dir_ / "scratch.db";
  const RunResult imp = Bcstation("model import " + st.string() + " --db " + scratch.string());
  EXPECT_EQ(imp.code, 0) << imp.out;
  ExpectNoTemporaries();
}

TEST_F(CliOutput, ExistingSheetAndPngsAreReplacedOnlyWithForce) {
  const fs::path sheet = dir_ / "sheet.png";
  std::ofstream(sheet) << "not yet a sheet\n";
  const std::size_t sheet_before = Hash(sheet);
  ExpectRefused("demos show 1 --sheet " + sheet.string() + Db(), sheet.string(), "exists", true);
  EXPECT_EQ(Hash(sheet), sheet_before);

  const fs::path frames = dir_ / "frames";
  fs::create_directories(frames);
  std::ofstream(frames / "frame_0003.png") << "kept\n";
  ExpectRefused("demos show 1 --png " + frames.string() + Db(),
                (frames / "frame_0003.png").string(), "exists", true);
  // Checked before anything was written: only the file that was there.
  EXPECT_EQ(std::distance(fs::directory_iterator(frames), fs::directory_iterator()), 1);
  EXPECT_EQ(Slurp(frames / "frame_0003.png"), "kept\n");

  const RunResult r = Bcstation("demos show 1 --sheet " + sheet.string() + " --png " +
                                frames.string() + " --force" + Db());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(Slurp(sheet).substr(1, 3), "PNG");
  EXPECT_EQ(Slurp(frames / "frame_0003.png").substr(1, 3), "PNG");
  EXPECT_GT(std::distance(fs::directory_iterator(frames), fs::directory_iterator()), 5);
  ExpectNoTemporaries();
}

TEST_F(CliOutput, NewFilesNeedNoForce) {
  const fs::path csv = dir_ / "t.csv";
  const RunResult r = Bcstation("report --format csv -o " + csv.string() + Db());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(Has(r.out, "wrote " + csv.string())) << r.out;
  EXPECT_FALSE(Slurp(csv).empty());
  ExpectNoTemporaries();
}

}  // namespace
