// Opening, migrating and refusing files.
#include "db/schema.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "db/store.hpp"
#include "tests/db/store_fixture.hpp"

namespace bc::db {
namespace {

int UserVersion(const std::string& path) {
  Connection raw(path, false);
  Statement st(raw, "PRAGMA user_version");
  return st.Step() ? static_cast<int>(st.Int(0)) : -1;
}

std::string OpenError(const std::string& path) {
  try {
    Store store(path);
  } catch (const StoreError& e) {
    return e.what();
  }
  return "";
}

TEST_F(StoreTest, MigratesEmptyFileAndReopens) {
  const std::string path = PathIn("empty.db");
  std::ofstream(path).close();  // zero bytes: SQLite's empty database
  std::int64_t id = 0;
  {
    Store store(path);
    id = store.BeginDemo(SampleDemo())->id();
  }
  EXPECT_EQ(UserVersion(path), kSchemaVersion);
  Store again(path);
  EXPECT_EQ(again.GetDemo(id).operator_name, "ada");
  Connection raw(path, false);
  Statement mode(raw, "PRAGMA journal_mode");
  ASSERT_TRUE(mode.Step());
  EXPECT_EQ(mode.Text(0), "wal");
  Statement app(raw, "PRAGMA application_id");
  ASSERT_TRUE(app.Step());
  EXPECT_EQ(app.Int(0), kApplicationId);
}

TEST_F(StoreTest, MigratesSchemaOneToTwoKeepingRecords) {
  static_assert(kSchemaVersion == 9, "a new migration needs its own test here");
  const std::string path = PathIn("v1.db");
  {
    Connection raw(path, true);
    MakeOlderStore(raw, 1);
    raw.Exec(
        "INSERT INTO experiments VALUES (1, 'sweep', '{}', 'running', 5, 0, '');"
        "INSERT INTO models (id, arch, rep, hyper_json, split_seed, norm_json, weight_count,"
        " weight_checksum, curve_json, best_epoch, train_mse_joints, val_mse_joints,"
        " test_mse_joints, code_version, created_ms, experiment_id, notes, weights)"
        " VALUES (1, 'cnn4-lstm', 'delta', '{}', 0, '{}', 0, 0, '[]', 0, '[]', '[]', '[]', '',"
        " 0, 1, '', x'')");
  }
  Store store(path);
  EXPECT_EQ(UserVersion(path), kSchemaVersion);
  EXPECT_EQ(store.GetExperiment(1).name, "sweep");
  EXPECT_TRUE(store.ListExperimentCells(1).empty());  // made when the experiment resumes
  Connection raw(path, false);
  for (const char* sql :
       {"SELECT rgb_xxh64 FROM frames", "SELECT frame_xxh64 FROM trial_steps",
        "SELECT cell_id FROM models", "SELECT holder_pid, claim_token FROM experiment_cells"}) {
    EXPECT_NO_THROW(Statement(raw, sql)) << sql;
  }
}

// Schema 5 adds shards: a cell stored before keeps its state and gets an
// empty source (worked on in place), and the store is no shard.
TEST_F(StoreTest, MigratesSchemaFourToFiveWithCellSources) {
  const std::string path = PathIn("v4.db");
  {
    Connection raw(path, true);
    MakeOlderStore(raw, 4);
    raw.Exec(
        "INSERT INTO experiments VALUES (1, 'sweep', '{}', 'running', 5, 0, '');"
        "INSERT INTO experiment_cells (id, experiment_id, cell, demo_count, rep, seed, status,"
        " holder_pid, holder_host, claim_token, claimed_ms, heartbeat_ms)"
        " VALUES (1, 1, 1, 2, 'delta', 0, 'pending', 0, '', 0, 0, 0)");
  }
  Store store(path);
  EXPECT_EQ(UserVersion(path), kSchemaVersion);
  const std::vector<ExperimentCell> cells = store.ListExperimentCells(1);
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_EQ(cells[0].status, CellStatus::kPending);
  EXPECT_EQ(cells[0].source, "");
  EXPECT_FALSE(store.GetShardInfo());
}

// Schema 6 adds a demo's origin and content fingerprint: demos stored
// before are recorded, except those whose notes say the importer stored
// them; their fingerprints are computed from their frames when asked, and
// equal the fingerprint the writer now stores for the same frames.
TEST_F(StoreTest, MigratesSchemaFiveToSixMarkingImportedDemos) {
  const std::string path = PathIn("v5.db");
  {
    Connection raw(path, true);
    MakeOlderStore(raw, 5);
    raw.Exec(
        "INSERT INTO demos (id, placement, offset, operator_name, driver, started_ms, ended_ms,"
        " status, late_ticks, seed, config, fault, notes, writer_pid) VALUES"
        " (1, 'left', -1, 'sim', 'sim', 1, 2, 'complete', 0, 0, '', '', '', 0),"
        " (2, 'left', -1, 'import', 'sim', 1, 2, 'complete', 0, 0, '', '',"
        " 'imported from a.hdf5 data/demo_0', 0);"
        "INSERT INTO frames (demo_id, idx, t_ms, j0, j1, j2, j3, j4, j5, buttons, rgb)"
        " VALUES (2, 0, 0, 0.5, 0, 0, 0, 0, 0, 0, zeroblob(12288))");
  }
  Store store(path);
  EXPECT_EQ(UserVersion(path), kSchemaVersion);
  EXPECT_FALSE(store.GetDemo(1).imported);
  EXPECT_TRUE(store.GetDemo(2).imported);
  const auto prints = store.ContentFingerprints();
  ASSERT_EQ(prints.size(), 1u);  // demo 1 has no frames
  DemoInfo info = SampleDemo();
  auto w = store.BeginDemo(info);
  FrameRecord f;
  f.joints = {0.5, 0, 0, 0, 0, 0};
  ASSERT_TRUE(w->Append(f));
  info.status = DemoStatus::kComplete;
  ASSERT_TRUE(w->Finish(info));
  const auto again = store.ContentFingerprints();
  ASSERT_EQ(again.size(), 1u);  // the same content: one fingerprint
  EXPECT_EQ(again.begin()->first, prints.begin()->first);
}

// Schema 7 gives demos their source (sim operator, file; who drove a console
// demo before it is not known), clock and worst tick, trials their loop
// timing (not known before), demos an exclusion log and models
// superseded_by; no row is lost.
TEST_F(StoreTest, MigratesSchemaSixToSevenNamingDemoSources) {
  const std::string path = PathIn("v6.db");
  {
    Connection raw(path, true);
    MakeOlderStore(raw, 6);
    raw.Exec(
        "INSERT INTO demos (id, placement, offset, operator_name, driver, started_ms, ended_ms,"
        " status, late_ticks, seed, config, fault, notes, writer_pid, origin) VALUES"
        " (1, 'left', -1, 'expert-sim', 'sim', 1, 2, 'complete', 0, 0, '', '', '', 0, 'recorded'),"
        " (2, 'left', -1, 'import', 'sim', 1, 2, 'complete', 0, 0, '', '', 'imported', 0,"
        " 'imported'),"
        " (3, 'right', 1, 'console', 'sim', 1, 2, 'complete', 3, 0, '', '', '', 0, 'recorded')");
  }
  Store store(path);
  EXPECT_EQ(UserVersion(path), kSchemaVersion);
  EXPECT_EQ(store.GetDemo(1).source, kSourceSimOperator);
  EXPECT_EQ(store.GetDemo(2).source, kSourceFile);
  EXPECT_EQ(store.GetDemo(3).source, "");  // keyboard or gamepad: schema 6 did not say
  EXPECT_EQ(store.GetDemo(3).late_ticks, 3);
  EXPECT_EQ(store.GetDemo(3).clock, "");
  EXPECT_FALSE(store.GetDemo(3).worst_period_ms);
  EXPECT_FALSE(store.GetDemo(3).excluded);
  EXPECT_TRUE(store.ExclusionLog(3).empty());
  EXPECT_TRUE(store.Check().problems.empty());
}

// Schema 8 splits early_closure by the rule's own code on the stored steps,
// stores what it measured at the closure and the rule (on the commanded
// angles, as every older store was scored), and leaves every outcome as it
// was; db check then re-scores every trial the same way.
TEST_F(StoreTest, MigratesSchemaSevenToEightSplittingEarlyClosures) {
  const std::string path = PathIn("v7.db");
  {
    Connection raw(path, true);
    MakeOlderStore(raw, 7);
    raw.Exec(
        "INSERT INTO models (id, arch, rep, hyper_json, split_seed, norm_json, weight_count,"
        " weight_checksum, curve_json, best_epoch, train_mse_joints, val_mse_joints,"
        " test_mse_joints, code_version, created_ms, experiment_id, notes, weights)"
        " VALUES (1, 'cnn4-lstm', 'delta', '{}', 0, '{}', 0, 0, '[]', 0, '[]', '[]', '[]', '',"
        " 0, NULL, '', x'');");
    // Trial t: 8 steps, one closure at step 7; base j0 at step i is base(i),
    // the plant at the closure at (cx, 32) with `visible` in view.
    const auto trial = [&](int id, const char* outcome, const char* reason, const char* scorer,
                           double cx, double visible, double jump) {
      raw.Exec(
          "INSERT INTO trials (id, model_id, placement, offset, driver, started_ms,"
          " ended_ms, outcome, reason, scorer, seed, fault, notes, writer_pid) VALUES (" +
          std::to_string(id) + ", 1, 'left', -1, 'sim', 1, 2, '" + outcome + "', '" + reason +
          "', '" + scorer + "', 0, '', '', 0)");
      for (int i = 0; i < 8; ++i) {
        const double base = i >= 5 ? jump : 0.0;  // one jump from step 4 to 5
        const bool closed = i == 7;
        raw.Exec(
            "INSERT INTO trial_steps (trial_id, idx, t_ms, j0, j1, j2, j3, j4, j5, c0, c1,"
            " c2, c3, c4, c5, has_truth, centre_x, centre_y, visible) VALUES (" +
            std::to_string(id) + ", " + std::to_string(i) + ", " + std::to_string(100 * i) + ", " +
            std::to_string(base) + ", 0, 0, 0, 0, " + (closed ? "1.2" : "0") + ", " +
            std::to_string(base) + ", 0, 0, 0, 0, " + (closed ? "1.2" : "0") + ", 1, " +
            std::to_string(cx) + ", 32, " + std::to_string(visible) + ")");
      }
      raw.Exec("INSERT INTO trial_closures VALUES (" + std::to_string(id) + ", 0, 7, 700)");
    };
    trial(1, "failure", "early_closure", "auto", 40.0, 1.0, 0.0);     // 8 px off centre
    trial(2, "failure", "early_closure", "auto", 33.0, 1.0, 0.05);    // centred, moved 0.05
    trial(3, "success", "", "auto", 31.0, 1.0, 0.01);                 // centred and still
    trial(4, "failure", "early_closure", "operator", 0.0, 0.0, 0.0);  // the operator said no
    trial(5, "failure", "early_closure", "auto", 32.0, 0.5, 0.0);     // centred, half in view
  }
  Store store(path);
  EXPECT_EQ(UserVersion(path), kSchemaVersion);
  const TrialInfo off = store.GetTrial(1), moved = store.GetTrial(2), ok = store.GetTrial(3);
  EXPECT_EQ(off.reason, FailureReason::kNotCentred);
  EXPECT_EQ(moved.reason, FailureReason::kNotSettled);
  EXPECT_EQ(store.GetTrial(4).reason, FailureReason::kNotSettled);
  EXPECT_EQ(store.GetTrial(5).reason, FailureReason::kNotCentred);
  EXPECT_EQ(ok.outcome, TrialOutcome::kSuccess);
  EXPECT_EQ(ok.reason, FailureReason::kNone);
  ASSERT_TRUE(off.judgement && off.judgement->dx_px && off.judgement->settle_step_rad);
  EXPECT_DOUBLE_EQ(*off.judgement->dx_px, 8.0);
  EXPECT_DOUBLE_EQ(*off.judgement->dy_px, 0.0);
  EXPECT_DOUBLE_EQ(*off.judgement->settle_step_rad, 0.0);
  ASSERT_TRUE(moved.judgement && moved.judgement->settle_step_rad);
  EXPECT_DOUBLE_EQ(*moved.judgement->settle_step_rad, 0.05);
  EXPECT_EQ(moved.judgement->settle_joint, 0);
  EXPECT_EQ(moved.judgement->settled_on, SettleOn::kCommands);
  ASSERT_TRUE(moved.rule);
  EXPECT_EQ(moved.rule->settle_on, SettleOn::kCommands);
  EXPECT_DOUBLE_EQ(moved.rule->settle_step_rad, 0.02);
  EXPECT_FALSE(store.GetTrial(4).rule);  // the operator's judgement has no rule
  ASSERT_TRUE(store.GetTrial(4).judgement);
  for (const std::string& problem : store.Check().problems) {  // the model row is a stub
    EXPECT_EQ(problem.rfind("trial", 0), std::string::npos) << problem;
  }
}

// Schema 3 rebuilds the trials table (a wider outcome CHECK): every trial,
// step and closure survives, failure/aborted becomes aborted, and the
// children still cascade with their trial.
// Schema 9 adds the replays of demos; nothing older changes.
TEST_F(StoreTest, MigratesSchemaEightToNineAddingReplays) {
  const std::string path = PathIn("v8.db");
  {
    Connection raw(path, true);
    MakeOlderStore(raw, 8);
    raw.Exec(
        "INSERT INTO demos (id, placement, offset, operator_name, driver, started_ms, ended_ms,"
        " status, late_ticks, seed, config, fault, notes, writer_pid, origin) VALUES"
        " (1, 'left', -1, 'expert-sim', 'sim', 1, 2, 'complete', 0, 0, '', '', '', 0, 'recorded')");
  }
  Store store(path);
  EXPECT_EQ(UserVersion(path), kSchemaVersion);
  EXPECT_TRUE(store.ListReplays().empty());
  ReplayInfo info;
  info.demo_id = 1;
  info.driver = "sim";
  info.clock = "virtual";
  EXPECT_GT(store.BeginReplay(info), 0);
  EXPECT_TRUE(store.Check().problems.empty());
}

TEST_F(StoreTest, MigratesSchemaTwoToThreeMakingAbortedItsOwnOutcome) {
  const std::string path = PathIn("v2.db");
  {
    Connection raw(path, true);
    MakeOlderStore(raw, 2);
    raw.Exec(
        "INSERT INTO models (id, arch, rep, hyper_json, split_seed, norm_json, weight_count,"
        " weight_checksum, curve_json, best_epoch, train_mse_joints, val_mse_joints,"
        " test_mse_joints, code_version, created_ms, experiment_id, notes, weights)"
        " VALUES (1, 'cnn4-lstm', 'delta', '{}', 0, '{}', 0, 0, '[]', 0, '[]', '[]', '[]', '',"
        " 0, NULL, '', x'');"
        "INSERT INTO trials VALUES (1, 1, NULL, 'left', -1, 'sim', 1, 2, 'failure', 'aborted',"
        " 'auto', 7, '', '', 0);"
        "INSERT INTO trials VALUES (2, 1, NULL, 'right', 1, 'sim', 3, 4, 'success', '',"
        " 'auto', 8, '', '', 0);"
        "INSERT INTO trials VALUES (3, 1, NULL, 'right', 1, 'sim', 5, 6, 'failure', 'no_closure',"
        " 'auto', 9, '', '', 0);"
        "INSERT INTO trial_steps (trial_id, idx, t_ms, has_truth) VALUES (1, 0, 0, 0), (1, 1, 100, "
        "0),"
        " (2, 0, 0, 0);"
        "INSERT INTO trial_closures VALUES (2, 0, 0, 0);");
  }
  Store store(path);
  EXPECT_EQ(UserVersion(path), kSchemaVersion);
  EXPECT_EQ(store.GetTrial(1).outcome, TrialOutcome::kAborted);
  EXPECT_EQ(store.GetTrial(1).bench, "");  // schema 4: stored before benches were
  EXPECT_EQ(store.GetTrial(1).reason, FailureReason::kAborted);
  EXPECT_EQ(store.GetTrial(1).step_count, 2);
  EXPECT_EQ(store.GetTrial(2).outcome, TrialOutcome::kSuccess);
  EXPECT_EQ(store.GetTrial(2).closures.size(), 1u);
  EXPECT_EQ(store.GetTrial(3).outcome, TrialOutcome::kFailure);
  const CheckReport check = store.Check();
  EXPECT_EQ(check.integrity, "ok");
  EXPECT_EQ(check.foreign_key_violations, 0);
  EXPECT_EQ(check.trials_by_outcome.at("aborted"), 1);
  Connection raw(path, false);
  raw.Exec("PRAGMA foreign_keys = ON");
  raw.Exec("DELETE FROM trials WHERE id = 1");
  Statement left(raw, "SELECT count(*) FROM trial_steps WHERE trial_id = 1");
  ASSERT_TRUE(left.Step());
  EXPECT_EQ(left.Int(0), 0);  // still cascades: the children reference the new table
  EXPECT_THROW(raw.Exec("DELETE FROM models WHERE id = 1"), StoreError);  // still restricted
  EXPECT_THROW(raw.Exec("UPDATE trials SET outcome = 'lost' WHERE id = 2"), StoreError);
  EXPECT_NO_THROW(raw.Exec("UPDATE trials SET outcome = 'estopped' WHERE id = 2"));
}

// Schema 4: benches by id with their JSON, named by demos and trials.
TEST_F(StoreTest, BenchIsStoredOnceAndOtherValuesUnderItsIdAreRefused) {
  Store store(PathIn("bench.db"));
  store.RecordBench("bench:1", "{\"seed\":1}");
  store.RecordBench("bench:1", "{\"seed\":1}");  // idempotent
  EXPECT_EQ(store.BenchJson("bench:1"), "{\"seed\":1}");
  EXPECT_FALSE(store.BenchJson("bench:2"));
  try {
    store.RecordBench("bench:1", "{\"seed\":2}");
    FAIL() << "stored other values under bench:1";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("bench bench:1 is stored with other values"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(store.BenchJson("bench:1"), "{\"seed\":1}");
  DemoInfo d = SampleDemo();
  d.bench = "bench:1";
  const std::int64_t id = store.BeginDemo(d)->id();
  EXPECT_EQ(store.GetDemo(id).bench, "bench:1");
  d.bench = "bench:9";  // never stored: the foreign key refuses it
  EXPECT_THROW(store.BeginDemo(d), StoreError);
}

TEST_F(StoreTest, RefusesNewerSchemaAndLeavesFileUnchanged) {
  const std::string path = PathIn("newer.db");
  { Store store(path); }
  {
    Connection raw(path, false);
    raw.Exec("PRAGMA user_version = 99");
  }
  const std::string before = ReadBytes(path);
  const std::string error = OpenError(path);
  EXPECT_EQ(error, path + ": schema version 99 is newer than this bcstation knows (" +
                       std::to_string(kSchemaVersion) + "); use a newer bcstation");
  EXPECT_EQ(ReadBytes(path), before);
  EXPECT_EQ(UserVersion(path), 99);
}

TEST_F(StoreTest, RefusesNonSqliteFileAndLeavesFileUnchanged) {
  const std::string path = PathIn("notes.txt");
  {
    std::ofstream out(path, std::ios::binary);
    for (int i = 0; i < 200; ++i) out << "line " << i << ": not a database at all\n";
  }
  const std::string before = ReadBytes(path);
  EXPECT_EQ(OpenError(path), path + ": not a bcstation store (not an SQLite database)");
  EXPECT_THROW(Store::OpenExisting(path), StoreError);
  EXPECT_EQ(ReadBytes(path), before);
  EXPECT_FALSE(std::filesystem::exists(path + "-wal"));
}

TEST_F(StoreTest, RefusesForeignSqliteFileAndLeavesFileUnchanged) {
  const std::string path = PathIn("other.db");
  {
    Connection raw(path, true);
    raw.Exec("CREATE TABLE t (x); INSERT INTO t VALUES (1)");
  }
  const std::string before = ReadBytes(path);
  EXPECT_NE(OpenError(path).find("not a bcstation store"), std::string::npos);
  EXPECT_EQ(ReadBytes(path), before);
}

TEST_F(StoreTest, OpenExistingRefusesMissingFileWithoutCreatingIt) {
  const std::string path = PathIn("missing.db");
  try {
    Store::OpenExisting(path);
    FAIL() << "no throw";
  } catch (const StoreError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": no such store");
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST_F(StoreTest, ForeignKeysAreEnforced) {
  Store store(PathIn("s.db"));
  const std::int64_t demo = store.BeginDemo(SampleDemo())->id();
  ModelRecord m;
  m.train_demo_ids = {demo};
  store.InsertModel(m);
  Connection raw(store.path(), false);
  raw.Exec("PRAGMA foreign_keys = ON");
  // A demo a model was trained on cannot be deleted under it.
  EXPECT_THROW(raw.Exec("DELETE FROM demos"), StoreError);
  EXPECT_EQ(store.ListDemos().size(), 1u);
}

}  // namespace
}  // namespace bc::db
