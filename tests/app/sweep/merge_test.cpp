// `db merge` of a hand-edited shard, and `db check` of a store whose
// records were edited: a shard is a file on a shared disk, so the merge
// re-derives what it can (each trial's score from its steps, the trials and
// the model's split and seeds from the experiment's settings, the MSEs from
// the main store's frames) and refuses a shard that disagrees, naming the
// shard, the cell and the row, with the main store left byte for byte as it
// was. `db check` finds the same edits in a store.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "db/sqlite.hpp"
#include "db/store.hpp"
#include "tests/app/cli/cli_run.hpp"

namespace bc::testing {
namespace {

namespace fs = std::filesystem;

// Two cells (count 2, delta and position), three trials each: 2 at
// left/right and 1 at +0.50. A few seconds in all.
constexpr const char* kSweep =
    "--counts 2 --reps delta,position --seeds 0 --trials 2 --offsets 0.5 --gen-trials 1 --pool 12"
    " --epochs 1 --min-steps 5";

/// One planned main store and one shard holding both cells, made once per
/// build of the binary: ctest runs every test in its own process, so the
/// pair is kept in a folder named after the binary (its path, size and
/// time) and the sweep, made under a lock by whichever test comes first.
class Merge : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path bin = bc::testing::BinaryPath();
    const auto stamp = fs::last_write_time(bin).time_since_epoch().count();
    const std::size_t key =
        std::hash<std::string>{}(bin.string() + "|" + std::to_string(fs::file_size(bin)) + "|" +
                                 std::to_string(stamp) + "|" + kSweep);
    base_ = new fs::path(fs::temp_directory_path() / ("bc-merge-base-" + std::to_string(key)));
    fs::create_directories(*base_);
    // Every test process marks its base as in use; the bases of builds whose
    // suites have not run for an hour are removed (each is 10-20 MB, one per
    // build of the binary, and they would fill the temp folder).
    std::ofstream(*base_ / "used") << "";
    const auto stale = fs::file_time_type::clock::now() - std::chrono::hours(1);
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(fs::temp_directory_path(), ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("bc-merge-base-", 0) != 0 || e.path() == *base_) continue;
      const fs::path mark = fs::exists(e.path() / "used") ? e.path() / "used" : e.path();
      if (fs::last_write_time(mark, ec) < stale && !ec) fs::remove_all(e.path(), ec);
    }
    const int lock = ::open((*base_ / "lock").c_str(), O_CREAT | O_RDWR, 0644);
    ASSERT_GE(lock, 0);
    ::flock(lock, LOCK_EX);
    if (!fs::exists(*base_ / "done")) {
      for (const char* f :
           {"main.db", "main.db-wal", "main.db-shm", "shard.db", "shard.db-wal", "shard.db-shm"}) {
        fs::remove(*base_ / f);
      }
      const std::string main = (*base_ / "main.db").string();
      const RunResult plan = Bcstation("experiment plan --sim --quiet --db " + main + " " + kSweep);
      const RunResult work = Bcstation("experiment work --quiet --db " + main +
                                       " --experiment 1 --shard " + (*base_ / "shard.db").string());
      if (plan.code == 0 && work.code == 0) std::ofstream(*base_ / "done") << "made\n";
      ::flock(lock, LOCK_UN);
      ::close(lock);
      ASSERT_EQ(plan.code, 0) << plan.out;
      ASSERT_EQ(work.code, 0) << work.out;
      return;
    }
    ::flock(lock, LOCK_UN);
    ::close(lock);
  }
  static void TearDownTestSuite() {
    delete base_;  // the folder stays for the other tests' processes
    base_ = nullptr;
  }

  void SetUp() override {
    dir_ = FreshTempFolder("merge-test");
    fs::copy_file(*base_ / "main.db", dir_ / "main.db");
    fs::copy_file(*base_ / "shard.db", dir_ / "shard.db");
    main_ = (dir_ / "main.db").string();
    shard_ = (dir_ / "shard.db").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Runs SQL on a store as someone with the file would.
  static void Edit(const std::string& path, const std::string& sql) {
    db::Connection c(path, db::OpenMode::kReadWrite);
    c.Exec(sql);
  }
  static std::int64_t Number(const std::string& path, const std::string& sql) {
    db::Connection c(path, db::OpenMode::kReadOnly);
    db::Statement st(c, sql);
    return st.Step() ? st.Int(0) : -1;
  }

  RunResult MergeShard() const { return Bcstation("db merge " + shard_ + " --into " + main_); }

  /// The merge refuses with one line naming the shard and saying `says`,
  /// and leaves the main store byte for byte as it was.
  void ExpectRefused(const std::string& says) const {
    const std::string before = Slurp(main_);
    const RunResult r = MergeShard();
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_EQ(Lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find(shard_), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(says), std::string::npos) << r.out;
    EXPECT_TRUE(Slurp(main_) == before) << "the main store changed";
    const db::Store store = db::Store::OpenReadOnly(main_);
    EXPECT_TRUE(store.ListModels().empty());
    EXPECT_TRUE(store.ListTrials().empty());
  }

  /// Merges the shard as it is (it must be accepted).
  void MergeAsIs() const {
    const RunResult r = MergeShard();
    ASSERT_EQ(r.code, 0) << r.out;
    ASSERT_NE(r.out.find("2 of 2 cells done"), std::string::npos) << r.out;
  }

  /// `db check` of `path`: unhealthy, with a problem line saying `says`.
  static void ExpectCheckFinds(const std::string& path, const std::string& says) {
    const RunResult r = Bcstation("db check --db " + path);
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_NE(r.out.find("problem: "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(says), std::string::npos) << r.out;
  }

  /// The id of cell `cell`'s model in the shard, and of its k-th trial (1-based).
  std::int64_t ModelOf(int cell) const {
    return Number(shard_,
                  "SELECT model_id FROM experiment_cells WHERE cell = " + std::to_string(cell));
  }
  std::int64_t TrialOf(int cell, int k) const {
    return Number(shard_,
                  "SELECT id FROM trials WHERE model_id = " + std::to_string(ModelOf(cell)) +
                      " ORDER BY id LIMIT 1 OFFSET " + std::to_string(k - 1));
  }
  /// Flips a scored trial: a failure becomes a success, a success a failure.
  static void FlipOutcome(const std::string& path, std::int64_t trial) {
    Edit(path,
         "UPDATE trials SET outcome = CASE outcome WHEN 'success' THEN 'failure' ELSE 'success' "
         "END, reason = CASE outcome WHEN 'success' THEN 'no_closure' ELSE '' END WHERE id = " +
             std::to_string(trial));
  }

  static fs::path* base_;
  fs::path dir_;
  std::string main_, shard_;
};

fs::path* Merge::base_ = nullptr;

TEST_F(Merge, UneditedShardMergesAndChecksHealthy) {
  MergeAsIs();
  const RunResult check = Bcstation("db check --db " + main_);
  EXPECT_EQ(check.code, 0) << check.out;
  EXPECT_NE(check.out.find("healthy"), std::string::npos) << check.out;
  const RunResult shard = Bcstation("db check --db " + shard_);
  EXPECT_EQ(shard.code, 0) << shard.out;
}

TEST_F(Merge, TrialEditedToAnotherOutcomeIsRefused) {
  const std::int64_t trial = TrialOf(2, 2);
  FlipOutcome(shard_, trial);
  ExpectRefused("cell 2: trial " + std::to_string(trial) + " (model " + std::to_string(ModelOf(2)) +
                "'s 2nd trial)");
}

TEST_F(Merge, EveryTrialSetToSuccessIsRefused) {
  Edit(shard_, "UPDATE trials SET outcome = 'success', reason = ''");
  ExpectRefused("cell 1: trial ");
}

TEST_F(Merge, ExtraTrialRowIsRefused) {
  // A copy of a trial with its steps: the same scene scored twice.
  const std::int64_t trial = TrialOf(1, 1);
  const std::string cols =
      "model_id, experiment_id, placement, offset, driver, started_ms, ended_ms, outcome, "
      "reason, scorer, seed, fault, notes, writer_pid, time_to_centre_s, base_path, "
      "max_base_step, base_overshoots, final_base, bench";
  Edit(shard_, "INSERT INTO trials (" + cols + ") SELECT " + cols +
                   " FROM trials WHERE id = " + std::to_string(trial) + ";" +
                   "INSERT INTO trial_steps SELECT last_insert_rowid(), idx, t_ms, j0, j1, j2, "
                   "j3, j4, j5, c0, c1, c2, c3, c4, c5, has_truth, centre_x, centre_y, visible, "
                   "frame, frame_xxh64, h0, h1, h2, h3, h4, h5 FROM trial_steps WHERE trial_id = " +
                   std::to_string(trial));
  ExpectRefused("cell 1: trial ");
}

TEST_F(Merge, TrialOfAnotherSceneIsRefused) {
  const std::int64_t trial = TrialOf(1, 3);
  Edit(shard_, "UPDATE trials SET seed = seed + 1 WHERE id = " + std::to_string(trial));
  ExpectRefused("cell 1: trial " + std::to_string(trial) + " (model " + std::to_string(ModelOf(1)) +
                "'s 3rd trial)");
}

TEST_F(Merge, TrialOfAMissingModelIsRefused) {
  Edit(shard_, "PRAGMA foreign_keys = OFF; UPDATE trials SET model_id = 999 WHERE id = " +
                   std::to_string(TrialOf(1, 1)));
  ExpectRefused("foreign key");
}

TEST_F(Merge, EditedTestMseIsRefused) {
  Edit(shard_,
       "UPDATE models SET test_mse = test_mse / 2 WHERE id = " + std::to_string(ModelOf(1)));
  ExpectRefused("cell 1: model " + std::to_string(ModelOf(1)) + ": stored test MSE");
}

TEST_F(Merge, EditedRepresentationIsRefused) {
  Edit(shard_, "UPDATE models SET rep = 'position' WHERE id = " + std::to_string(ModelOf(1)));
  ExpectRefused("cell 1: model " + std::to_string(ModelOf(1)) + ": ");
}

TEST_F(Merge, ModelTrainedOnOtherDemosIsRefused) {
  // A training demo swapped for a held-out one of the pool.
  Edit(shard_,
       "UPDATE model_demos SET demo_id = (SELECT demo_id FROM model_demos WHERE part = 'test' "
       "AND model_id = " +
           std::to_string(ModelOf(1)) +
           ") WHERE part = 'train' AND pos = 0 AND model_id = " + std::to_string(ModelOf(1)));
  ExpectRefused("cell 1: model " + std::to_string(ModelOf(1)) + ": ");
}

TEST_F(Merge, ModelOfAnotherSeedIsRefused) {
  Edit(shard_, "UPDATE models SET hyper_json = replace(hyper_json, '\"seed\":0', '\"seed\":7')");
  ExpectRefused("cell 1: model " + std::to_string(ModelOf(1)) + ": ");
}

TEST_F(Merge, TwoCellsSharingOneModelAreRefused) {
  Edit(shard_,
       "DROP INDEX experiment_cells_by_model; DROP INDEX models_one_per_cell;"
       " UPDATE experiment_cells SET model_id = " +
           std::to_string(ModelOf(1)) + " WHERE cell = 2");
  ExpectRefused("schema");
}

TEST_F(Merge, ColumnTheStationDoesNotMakeIsRefused) {
  Edit(shard_, "ALTER TABLE trials ADD COLUMN verdict TEXT");
  ExpectRefused("schema");
}

TEST_F(Merge, DamagedShardIsRefused) {
  // A page of the trials table's index overwritten on disk.
  Edit(shard_, "PRAGMA journal_mode = DELETE");
  const std::int64_t page = Number(shard_,
                                   "SELECT rootpage FROM sqlite_master WHERE name = "
                                   "'trials_by_model'");
  const std::int64_t size = Number(shard_, "PRAGMA page_size");
  ASSERT_GT(page, 1);
  {
    std::fstream f(shard_, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp((page - 1) * size + 8);
    const std::string junk(64, '\x5a');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  ExpectRefused("damaged");
}

TEST_F(Merge, CheckFindsATrialWhoseOutcomeItsStepsDoNotGive) {
  MergeAsIs();
  const std::int64_t trial = Number(main_, "SELECT min(id) FROM trials");
  FlipOutcome(main_, trial);
  ExpectCheckFinds(main_, "trial " + std::to_string(trial) + " (model ");
  FlipOutcome(shard_, TrialOf(1, 1));
  ExpectCheckFinds(shard_, "trial " + std::to_string(TrialOf(1, 1)) + " (model ");
}

TEST_F(Merge, CheckFindsACellWithTwoModels) {
  MergeAsIs();
  Edit(main_,
       "DROP INDEX models_one_per_cell; UPDATE models SET cell_id = (SELECT cell_id FROM models "
       "ORDER BY id LIMIT 1)");
  ExpectCheckFinds(main_, "cell 1: holds 2 models");
}

TEST_F(Merge, CheckFindsTrialsTheSettingsDoNotPlan) {
  MergeAsIs();
  Edit(main_,
       "DELETE FROM trial_steps WHERE trial_id = (SELECT max(id) FROM trials);"
       " DELETE FROM trials WHERE id = (SELECT max(id) FROM trials)");
  ExpectCheckFinds(main_, "cell 2: model ");
  Edit(main_,
       "UPDATE trials SET offset = -0.25, placement = '-0.25' WHERE id = (SELECT min(id) "
       "FROM trials)");
  ExpectCheckFinds(main_, "not one of the cell's planned scenes");
}

TEST_F(Merge, CheckFindsAnEditedMse) {
  MergeAsIs();
  Edit(main_, "UPDATE models SET train_mse = train_mse * 0.5");
  ExpectCheckFinds(main_, "stored train MSE");
}

}  // namespace
}  // namespace bc::testing
