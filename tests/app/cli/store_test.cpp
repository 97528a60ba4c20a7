// What the binary does when the store is not a usable file: paths that never
// reach disk, empty files, read-only or unreadable files and folders, damaged
// stores, a full disk and many writers at once. Each refusal is one line, a
// non-zero exit, and no change to the file.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "db/sqlite.hpp"
#include "tests/app/cli/cli_run.hpp"
#include "tests/test_paths.hpp"

namespace {

namespace fs = std::filesystem;

using bc::testing::Lines;
using bc::testing::RunResult;
using bc::testing::Slurp;

/// Runs `sh -c PREFIX bcstation ARGS`.
RunResult Shell(const std::string& prefix, const std::string& args) {
  return bc::testing::RunBinary(bc::testing::BinaryPath(), args, prefix);
}

RunResult Bcstation(const std::string& args) { return Shell("", args); }

/// Permission bits do not stop root: run as `nobody` then (setpriv, util-linux).
std::string AsUnprivileged() {
  if (geteuid() != 0) return "";
  return "setpriv --reuid=65534 --regid=65534 --clear-groups ";
}

/// True when the unprivileged runs can happen: not root, or root with
/// setpriv and a binary `nobody` can run (a clone under a 0700 /root is not).
bool CanDropPrivileges() {
  if (geteuid() != 0) return true;
  if (std::system("command -v setpriv >/dev/null 2>&1") != 0) return false;
  const std::string bin = bc::testing::BinaryPath();
  return std::system((AsUnprivileged() + "test -x '" + bin + "'").c_str()) == 0;
}

bool Says(const RunResult& r, const std::string& text) {
  return r.out.find(text) != std::string::npos;
}

std::int64_t Count(const std::string& db, const std::string& sql) {
  bc::db::Connection raw(db, false);
  bc::db::Statement st(raw, sql);
  return st.Step() ? st.Int(0) : -1;
}

class CliStore : public bc::testing::CliFixture {
 protected:
  CliStore() : CliFixture("cli-store-test") {}
  void SetUp() override {
    CliFixture::SetUp();
    fs::permissions(dir_, fs::perms::all);  // an unprivileged run may make its -shm here
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::all, ec);
    CliFixture::TearDown();
  }
  /// The golden model, copied into the test's folder: `nobody` (the
  /// unprivileged runs) reads it there wherever the clone is (a 0700 /root).
  std::string Model() const {
    const fs::path copy = dir_ / "golden_policy.safetensors";
    if (!fs::exists(copy)) {
      fs::copy_file(fs::path(bc::testing::TestDataDir()) / "nn" / "golden_policy.safetensors",
                    copy);
      fs::permissions(copy, fs::perms::owner_read | fs::perms::owner_write |
                                fs::perms::group_read | fs::perms::others_read);
    }
    return copy.string();
  }
};

TEST_F(CliStore, PathsThatNeverReachDiskAreRefused) {
  const std::string uri = "file:" + (dir_ / "uri.db").string() + "?mode=memory";
  for (const std::string& db : {std::string("''"), std::string(":memory:"), "'" + uri + "'"}) {
    for (const char* cmd : {"collect --sim --count 1 --quiet", "demos list", "db check"}) {
      const RunResult r = Bcstation(std::string(cmd) + " --db " + db);
      EXPECT_EQ(r.code, 1) << cmd << " --db " << db << ": " << r.out;
      EXPECT_EQ(Lines(r.out), 1) << cmd << " --db " << db << ": " << r.out;
      EXPECT_FALSE(Says(r, "recorded")) << r.out;
    }
  }
  EXPECT_TRUE(Says(Bcstation("collect --sim --count 1 --db :memory:"), "in-memory"));
  EXPECT_TRUE(Says(Bcstation("collect --sim --count 1 --db ''"), "--db is empty"));
  EXPECT_TRUE(Says(Bcstation("collect --sim --count 1 --db '" + uri + "'"), "URIs are not"));
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(CliStore, EmptyFileIsNotAStoreForReadersAndStaysEmpty) {
  std::ofstream(db_).close();
  for (const char* cmd :
       {"db check", "demos list", "models list", "trials list", "report --format table"}) {
    const RunResult r = Bcstation(std::string(cmd) + " --db " + db_);
    EXPECT_EQ(r.code, 1) << cmd << ": " << r.out;
    EXPECT_EQ(r.out, "bcstation: " + db_ + ": not a bcstation store (empty file)\n") << cmd;
    EXPECT_EQ(fs::file_size(db_), 0u) << cmd;
    EXPECT_FALSE(fs::exists(db_ + "-wal")) << cmd;
  }
  // A command that records initialises it.
  ASSERT_EQ(Bcstation("collect --sim --count 1 --quiet --db " + db_).code, 0);
  EXPECT_EQ(Bcstation("db check --db " + db_).code, 0);
}

TEST_F(CliStore, ReadOnlyCommandsLeaveTheStoreUnchanged) {
  ASSERT_EQ(Bcstation("collect --sim --count 2 --quiet --db " + db_).code, 0);
  const std::string before = Slurp(db_);
  const auto mtime = fs::last_write_time(db_);
  for (const char* cmd : {"db check", "demos list", "models list", "trials list",
                          "report --format csv", "demos show 1"}) {
    const RunResult r = Bcstation(std::string(cmd) + " --db " + db_);
    EXPECT_EQ(r.code, 0) << cmd << ": " << r.out;
  }
  EXPECT_EQ(Slurp(db_), before);
  EXPECT_EQ(fs::last_write_time(db_), mtime);
}

TEST_F(CliStore, ReadOnlyFolderIsReadableAndRefusesWritersByName) {
  if (!CanDropPrivileges()) GTEST_SKIP() << "needs setpriv to drop root, and a binary nobody can run";
  ASSERT_EQ(Bcstation("collect --sim --count 2 --quiet --db " + db_).code, 0);
  fs::permissions(db_, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                           fs::perms::others_read);
  fs::permissions(dir_, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                            fs::perms::others_read | fs::perms::others_exec);
  const std::string before = Slurp(db_);
  const RunResult list = Shell(AsUnprivileged(), "demos list --db " + db_);
  EXPECT_EQ(list.code, 0) << list.out;
  EXPECT_EQ(Lines(list.out), 2) << list.out;
  const RunResult check = Shell(AsUnprivileged(), "db check --db " + db_);
  EXPECT_EQ(check.code, 0) << check.out;
  EXPECT_TRUE(Says(check, "healthy")) << check.out;
  for (const std::string& cmd :
       std::vector<std::string>{"collect --sim --count 1 --quiet", "model import " + Model(),
                                "train --rep delta --demos 1 --epochs 1 --min-steps 1"}) {
    const RunResult r = Shell(AsUnprivileged(), cmd + " --db " + db_);
    EXPECT_EQ(r.code, 1) << cmd << ": " << r.out;
    EXPECT_EQ(Lines(r.out), 1) << cmd << ": " << r.out;
    EXPECT_TRUE(Says(r, "read-only")) << cmd << ": " << r.out;
    EXPECT_FALSE(Says(r, "not a bcstation store")) << cmd << ": " << r.out;
  }
  EXPECT_EQ(Slurp(db_), before);
}

TEST_F(CliStore, ReadOnlyFileRefusesWritersBeforeAnyWork) {
  if (!CanDropPrivileges()) GTEST_SKIP() << "needs setpriv to drop root, and a binary nobody can run";
  ASSERT_EQ(Bcstation("collect --sim --count 2 --quiet --db " + db_).code, 0);
  fs::permissions(db_, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  const std::string before = Slurp(db_);
  EXPECT_EQ(Shell(AsUnprivileged(), "demos list --db " + db_).code, 0);
  for (const std::string& cmd :
       std::vector<std::string>{"train --rep delta --demos 1", "model import " + Model(),
                                "collect --sim --count 1 --quiet"}) {
    const RunResult r = Shell(AsUnprivileged(), cmd + " --db " + db_);
    EXPECT_EQ(r.code, 1) << cmd << ": " << r.out;
    EXPECT_EQ(Lines(r.out), 1) << cmd << ": " << r.out;
    EXPECT_TRUE(Says(r, db_ + ": read-only file")) << cmd << ": " << r.out;
    EXPECT_FALSE(Says(r, "epoch")) << cmd << ": " << r.out;  // refused before training
  }
  EXPECT_EQ(Slurp(db_), before);
}

TEST_F(CliStore, UnreadableFileIsPermissionDeniedAndTextIsNotSqlite) {
  if (!CanDropPrivileges()) GTEST_SKIP() << "needs setpriv to drop root, and a binary nobody can run";
  ASSERT_EQ(Bcstation("collect --sim --count 1 --quiet --db " + db_).code, 0);
  fs::permissions(db_, fs::perms::owner_read | fs::perms::owner_write);
  for (const char* cmd : {"demos list", "collect --sim --count 1 --quiet"}) {
    const RunResult r = Shell(AsUnprivileged(), std::string(cmd) + " --db " + db_);
    EXPECT_EQ(r.code, 1) << cmd << ": " << r.out;
    EXPECT_EQ(Lines(r.out), 1) << cmd << ": " << r.out;
    EXPECT_TRUE(Says(r, db_ + ": permission denied")) << cmd << ": " << r.out;
  }
  const std::string text = (dir_ / "notes.txt").string();
  std::ofstream(text) << "not a database, just some notes that are long enough to matter\n";
  for (const char* cmd : {"demos list", "collect --sim --count 1 --quiet"}) {
    const RunResult r = Bcstation(std::string(cmd) + " --db " + text);
    EXPECT_EQ(r.out, "bcstation: " + text + ": not a bcstation store (not an SQLite database)\n")
        << cmd;
  }
}

/// Overwrites the b-tree page header of a page in the middle of the file.
void DamageMiddlePage(const std::string& db) {
  constexpr std::uintmax_t kPage = 65536;
  const std::uintmax_t pages = fs::file_size(db) / kPage;
  ASSERT_GE(pages, 6u);
  std::fstream f(db, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(static_cast<std::streamoff>(pages / 2 * kPage));
  const std::string junk(64, '\xA5');
  f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
}

TEST_F(CliStore, WritersRefuseADamagedStoreWithOneLine) {
  ASSERT_EQ(Bcstation("collect --sim --count 4 --quiet --db " + db_).code, 0);
  DamageMiddlePage(db_);
  const std::int64_t demos = Count(db_, "SELECT count(*) FROM demos");
  const std::int64_t models = Count(db_, "SELECT count(*) FROM models");
  for (const std::string& cmd : std::vector<std::string>{
           "model import " + Model(), "collect --sim --count 2 --quiet", "trial --model 1 --sim",
           "experiment --sim --quick --quiet", "train --rep delta --demos 1"}) {
    const RunResult r = Bcstation(cmd + " --db " + db_);
    EXPECT_EQ(r.code, 1) << cmd << ": " << r.out;
    EXPECT_EQ(Lines(r.out), 1) << cmd << ": " << r.out;
    EXPECT_TRUE(Says(r, db_ + ": the store is damaged")) << cmd << ": " << r.out;
    EXPECT_TRUE(Says(r, "bcstation db check")) << cmd << ": " << r.out;
  }
  EXPECT_EQ(Count(db_, "SELECT count(*) FROM demos"), demos);
  EXPECT_EQ(Count(db_, "SELECT count(*) FROM models"), models);
  EXPECT_EQ(Count(db_, "SELECT count(*) FROM experiments"), 0);
  const RunResult check = Bcstation("db check --db " + db_);
  EXPECT_EQ(check.code, 1) << check.out;
  EXPECT_TRUE(Says(check, "unhealthy") || Says(check, "damaged")) << check.out;
}

TEST_F(CliStore, FullDiskKeepsWhatWasCommittedRecordsTheCauseOnceAndStops) {
  ASSERT_EQ(Bcstation("collect --sim --count 2 --quiet --db " + db_).code, 0);
  // A file size limit (RLIMIT_FSIZE, SIGXFSZ ignored) stops the store's
  // files growing as a full disk would, without a mount: room for about 4 MB
  // more (ulimit -f counts 512-byte blocks in sh; bash's 1024 only doubles it).
  const std::uintmax_t blocks = (fs::file_size(db_) + (4u << 20)) / 512;
  const RunResult r = Shell("trap '' XFSZ; ulimit -f " + std::to_string(blocks) + "; exec ",
                            "collect --sim --count 40 --quiet --db " + db_);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_EQ(Lines(r.out), 1) << r.out;
  EXPECT_TRUE(Says(r, db_ + ": disk full")) << r.out;
  EXPECT_FALSE(Says(r, "recorded")) << r.out;
  const std::int64_t demos = Count(db_, "SELECT count(*) FROM demos");
  EXPECT_GT(demos, 2);
  EXPECT_LT(demos, 42);
  // No empty record, no second-hand fault, the cause at most once.
  EXPECT_EQ(Count(db_,
                  "SELECT count(*) FROM demos d WHERE NOT EXISTS"
                  " (SELECT 1 FROM frames f WHERE f.demo_id = d.id)"),
            0);
  EXPECT_EQ(Count(db_, "SELECT count(*) FROM demos WHERE fault LIKE '%without Finish%'"), 0);
  EXPECT_LE(Count(db_, "SELECT count(*) FROM demos WHERE status <> 'complete'"), 1);
  EXPECT_EQ(Count(db_,
                  "SELECT count(*) FROM demos WHERE status <> 'complete' AND"
                  " fault NOT LIKE 'store write failed: disk full%'"),
            0);
  EXPECT_EQ(Bcstation("db check --db " + db_).code, 0);
}

TEST_F(CliStore, ANewStoreTheDiskCannotHoldIsNotLeftBehind) {
  // 8 blocks of 512 bytes: less than the store's first 64 KiB page.
  const RunResult r =
      Shell("trap '' XFSZ; ulimit -f 8; exec ", "collect --sim --count 1 --quiet --db " + db_);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_EQ(Lines(r.out), 1) << r.out;
  EXPECT_TRUE(Says(r, "disk full")) << r.out;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
    EXPECT_FALSE(fs::exists(db_ + suffix)) << db_ + suffix;
  }
}

TEST_F(CliStore, ConcurrentWritersAllSucceed) {
  ASSERT_EQ(Bcstation("collect --sim --count 1 --quiet --db " + db_).code, 0);
  constexpr int kCollects = 4;
  constexpr int kImports = 4;
  std::vector<FILE*> pipes;
  std::vector<std::string> cmds;
  for (int i = 0; i < kCollects; ++i) {
    cmds.push_back("collect --sim --count 3 --quiet --seed " + std::to_string(i + 1));
  }
  for (int i = 0; i < kImports; ++i) cmds.push_back("model import " + Model());
  for (const std::string& c : cmds) {
    const std::string full =
        std::string(bc::testing::BinaryPath()) + " " + c + " --db " + db_ + " 2>&1";
    pipes.push_back(popen(full.c_str(), "r"));
  }
  for (std::size_t i = 0; i < pipes.size(); ++i) {
    const std::string out = bc::testing::ReadAll(pipes[i]);
    const int status = pclose(pipes[i]);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmds[i] << ": " << out;
  }
  EXPECT_EQ(Count(db_, "SELECT count(*) FROM demos WHERE status = 'complete'"), 1 + 3 * kCollects);
  EXPECT_EQ(Count(db_, "SELECT count(*) FROM models"), kImports);
  EXPECT_EQ(Bcstation("db check --db " + db_).code, 0);
}

}  // namespace
