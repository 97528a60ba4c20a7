#include "db/schema.hpp"

#include <filesystem>
#include <stdexcept>
#include <string>

#include "db/rejudge.hpp"
#include "engine/shell_text.hpp"

namespace bc::db {
namespace {

struct Migration {
  int version;
  const char* sql;
  /// Rebuilds a table that others reference (SQLite's 12-step ALTER): runs
  /// with foreign keys off and checks them before committing.
  bool rebuilds = false;
  /// Runs after the SQL, in the same transaction: what SQL alone cannot
  /// compute from the stored rows (the trial rule's code).
  void (*after)(Connection&) = nullptr;
};

// Times are Unix epoch ms except t_ms (ms since the episode started). Joint
// columns j0..j5 and velocity/command columns follow base..gripper. Frame
// and step counts are not stored: the child tables are the only truth, so a
// demo cut short by a kill still reports what it kept.
// ON DELETE: an episode's rows go with it (CASCADE); a demo or model that
// a model or trial was built from cannot be deleted under it (RESTRICT); an
// experiment's members outlive it (SET NULL).
constexpr Migration kMigrations[] = {
    {1, R"sql(
CREATE TABLE experiments (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL,
  config_json TEXT NOT NULL,
  status TEXT NOT NULL,
  created_ms INTEGER NOT NULL,
  finished_ms INTEGER NOT NULL,
  notes TEXT NOT NULL
);
CREATE TABLE demos (
  id INTEGER PRIMARY KEY,
  placement TEXT NOT NULL,
  offset REAL,
  start_j0 REAL, start_j1 REAL, start_j2 REAL, start_j3 REAL, start_j4 REAL, start_j5 REAL,
  operator_name TEXT NOT NULL,
  driver TEXT NOT NULL,
  started_ms INTEGER NOT NULL,
  ended_ms INTEGER NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('recording', 'complete', 'discarded', 'cut_short')),
  achieved_hz REAL,
  late_ticks INTEGER NOT NULL,
  seed INTEGER NOT NULL,
  config TEXT NOT NULL,
  fault TEXT NOT NULL,
  notes TEXT NOT NULL,
  writer_pid INTEGER NOT NULL
);
CREATE TABLE frames (
  demo_id INTEGER NOT NULL REFERENCES demos(id) ON DELETE CASCADE,
  idx INTEGER NOT NULL,
  t_ms INTEGER NOT NULL,
  j0 REAL, j1 REAL, j2 REAL, j3 REAL, j4 REAL, j5 REAL,
  v0 REAL, v1 REAL, v2 REAL, v3 REAL, v4 REAL, v5 REAL,
  buttons INTEGER NOT NULL,
  rgb BLOB NOT NULL CHECK (length(rgb) = 12288),
  PRIMARY KEY (demo_id, idx)
);
CREATE TABLE models (
  id INTEGER PRIMARY KEY,
  arch TEXT NOT NULL,
  rep TEXT NOT NULL CHECK (rep IN ('delta', 'position')),
  hyper_json TEXT NOT NULL,
  split_seed INTEGER NOT NULL,
  norm_json TEXT NOT NULL,
  weight_count INTEGER NOT NULL,
  weight_checksum INTEGER NOT NULL,
  curve_json TEXT NOT NULL,
  best_epoch INTEGER NOT NULL,
  train_mse REAL, train_mse_joints TEXT NOT NULL,
  val_mse REAL, val_mse_joints TEXT NOT NULL,
  test_mse REAL, test_mse_joints TEXT NOT NULL,
  wall_seconds REAL,
  code_version TEXT NOT NULL,
  created_ms INTEGER NOT NULL,
  experiment_id INTEGER REFERENCES experiments(id) ON DELETE SET NULL,
  notes TEXT NOT NULL,
  weights BLOB NOT NULL
);
CREATE INDEX models_by_experiment ON models(experiment_id);
CREATE TABLE model_demos (
  model_id INTEGER NOT NULL REFERENCES models(id) ON DELETE CASCADE,
  part TEXT NOT NULL CHECK (part IN ('train', 'val', 'test')),
  pos INTEGER NOT NULL,
  demo_id INTEGER NOT NULL REFERENCES demos(id) ON DELETE RESTRICT,
  PRIMARY KEY (model_id, part, pos)
);
CREATE INDEX model_demos_by_demo ON model_demos(demo_id);
CREATE TABLE trials (
  id INTEGER PRIMARY KEY,
  model_id INTEGER NOT NULL REFERENCES models(id) ON DELETE RESTRICT,
  experiment_id INTEGER REFERENCES experiments(id) ON DELETE SET NULL,
  placement TEXT NOT NULL,
  offset REAL,
  driver TEXT NOT NULL,
  started_ms INTEGER NOT NULL,
  ended_ms INTEGER NOT NULL,
  outcome TEXT NOT NULL CHECK (outcome IN ('running', 'success', 'failure')),
  reason TEXT NOT NULL,
  scorer TEXT NOT NULL,
  seed INTEGER NOT NULL,
  fault TEXT NOT NULL,
  notes TEXT NOT NULL,
  writer_pid INTEGER NOT NULL
);
CREATE INDEX trials_by_model ON trials(model_id);
CREATE INDEX trials_by_experiment ON trials(experiment_id);
CREATE TABLE trial_steps (
  trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
  idx INTEGER NOT NULL,
  t_ms INTEGER NOT NULL,
  j0 REAL, j1 REAL, j2 REAL, j3 REAL, j4 REAL, j5 REAL,
  c0 REAL, c1 REAL, c2 REAL, c3 REAL, c4 REAL, c5 REAL,
  has_truth INTEGER NOT NULL,
  centre_x REAL, centre_y REAL, visible REAL,
  frame BLOB CHECK (frame IS NULL OR length(frame) = 12288),
  PRIMARY KEY (trial_id, idx)
);
CREATE TABLE trial_closures (
  trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
  seq INTEGER NOT NULL,
  step INTEGER NOT NULL,
  t_ms INTEGER NOT NULL,
  PRIMARY KEY (trial_id, seq)
);
)sql"},
    // Frame checksums: XXH64 of the image bytes (db/frame_checksum.hpp),
    // verified on load and by db check. Frames stored under schema 1 keep a
    // NULL checksum, "not verified": db check counts them; rewriting every
    // frame of an old store inside the migration would take minutes.
    // Experiment cells: created with their experiment, claimed by one run at
    // a time (holder pid + host + a token per claim, renewed heartbeat), and
    // at most one model per cell: models.cell_id is unique, and a cell's
    // model_id names that model.
    {2, R"sql(
ALTER TABLE frames ADD COLUMN rgb_xxh64 INTEGER;
ALTER TABLE trial_steps ADD COLUMN frame_xxh64 INTEGER;
CREATE TABLE experiment_cells (
  id INTEGER PRIMARY KEY,
  experiment_id INTEGER NOT NULL REFERENCES experiments(id) ON DELETE CASCADE,
  cell INTEGER NOT NULL CHECK (cell >= 1),
  demo_count INTEGER NOT NULL CHECK (demo_count >= 1),
  rep TEXT NOT NULL CHECK (rep IN ('delta', 'position')),
  seed INTEGER NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('pending', 'claimed', 'done')),
  holder_pid INTEGER NOT NULL,
  holder_host TEXT NOT NULL,
  claim_token INTEGER NOT NULL,
  claimed_ms INTEGER NOT NULL,
  heartbeat_ms INTEGER NOT NULL,
  model_id INTEGER REFERENCES models(id) ON DELETE RESTRICT,
  CHECK (status != 'done' OR model_id IS NOT NULL),
  UNIQUE (experiment_id, cell)
);
CREATE UNIQUE INDEX experiment_cells_by_model ON experiment_cells(model_id)
  WHERE model_id IS NOT NULL;
ALTER TABLE models ADD COLUMN cell_id INTEGER REFERENCES experiment_cells(id) ON DELETE SET NULL;
CREATE UNIQUE INDEX models_one_per_cell ON models(cell_id) WHERE cell_id IS NOT NULL;
)sql"},
    // Aborted and e-stopped trials are their own outcomes, not failures: no
    // evidence about the model, so not counted in k/n. Trials carry their
    // behaviour metrics (engine/behaviour.hpp), NULL for trials stored
    // before (not measured) and while running. SQLite cannot alter a
    // CHECK, so the table is rebuilt (its children keep their rows: foreign
    // keys are off during the rebuild). Trials that schema 2 stored as
    // failure/aborted become aborted; schema 2 did not tell an e-stop from
    // an abort, so none become e-stopped.
    {3, R"sql(
CREATE TABLE trials_v3 (
  id INTEGER PRIMARY KEY,
  model_id INTEGER NOT NULL REFERENCES models(id) ON DELETE RESTRICT,
  experiment_id INTEGER REFERENCES experiments(id) ON DELETE SET NULL,
  placement TEXT NOT NULL,
  offset REAL,
  driver TEXT NOT NULL,
  started_ms INTEGER NOT NULL,
  ended_ms INTEGER NOT NULL,
  outcome TEXT NOT NULL
    CHECK (outcome IN ('running', 'success', 'failure', 'aborted', 'estopped')),
  reason TEXT NOT NULL,
  scorer TEXT NOT NULL,
  seed INTEGER NOT NULL,
  fault TEXT NOT NULL,
  notes TEXT NOT NULL,
  writer_pid INTEGER NOT NULL,
  time_to_centre_s REAL,
  base_path REAL,
  max_base_step REAL,
  base_overshoots INTEGER,
  final_base REAL,
  CHECK ((base_path IS NULL) = (final_base IS NULL))
);
INSERT INTO trials_v3 (id, model_id, experiment_id, placement, offset, driver, started_ms,
  ended_ms, outcome, reason, scorer, seed, fault, notes, writer_pid)
SELECT id, model_id, experiment_id, placement, offset, driver, started_ms,
  ended_ms, CASE WHEN outcome = 'failure' AND reason = 'aborted' THEN 'aborted' ELSE outcome END,
  reason, scorer, seed, fault, notes, writer_pid FROM trials;
DROP TABLE trials;
ALTER TABLE trials_v3 RENAME TO trials;
CREATE INDEX trials_by_model ON trials(model_id);
CREATE INDEX trials_by_experiment ON trials(experiment_id);
)sql",
     true},
    // Benches: the simulated bench every demo and trial ran on, by id
    // ("bench:1", "randomised"), with its full JSON so a stored record
    // rebuilds its scenes exactly. NULL: hardware, or stored before (the
    // simulator then always ran the randomised scenes).
    {4, R"sql(
CREATE TABLE benches (
  id TEXT PRIMARY KEY,
  json TEXT NOT NULL
);
ALTER TABLE demos ADD COLUMN bench TEXT REFERENCES benches(id) ON DELETE RESTRICT;
ALTER TABLE trials ADD COLUMN bench TEXT REFERENCES benches(id) ON DELETE RESTRICT;
)sql"},
    // Shards (a cluster worker's own store, db/shard.hpp): one shard_info row
    // names the experiment and main store it works for. A cell merged from a
    // shard keeps where it came from in source (JSON: shard path and uuid,
    // the shard's model id, when merged); '' for a cell worked on in place.
    {5, R"sql(
CREATE TABLE shard_info (
  uuid TEXT PRIMARY KEY,
  experiment_id INTEGER NOT NULL,
  main_path TEXT NOT NULL,
  host TEXT NOT NULL,
  pid INTEGER NOT NULL,
  created_ms INTEGER NOT NULL
);
ALTER TABLE experiment_cells ADD COLUMN source TEXT NOT NULL DEFAULT '';
)sql"},
    // Provenance of a demo, in columns no file can set: origin 'recorded'
    // (by this station's recorder) or 'imported' (`dataset import`; notes
    // say from which file and demo). A sweep pools recorded demos only.
    // fingerprint: XXH64 over the frames' image checksums and joints in
    // index order (DemoWriter), so an import of demos the store holds is
    // refused; NULL for demos stored before, which are fingerprinted from
    // their frames when needed. Demos that schema 5 imported said so only in
    // their notes, which the importer wrote first.
    {6, R"sql(
ALTER TABLE demos ADD COLUMN origin TEXT NOT NULL DEFAULT 'recorded'
  CHECK (origin IN ('recorded', 'imported'));
ALTER TABLE demos ADD COLUMN fingerprint INTEGER;
UPDATE demos SET origin = 'imported' WHERE notes LIKE 'imported from %';
CREATE INDEX demos_by_fingerprint ON demos(fingerprint) WHERE fingerprint IS NOT NULL;
)sql"},
    // The console issue's record. Demo source: who drove the arm ('sim
    // operator', 'keyboard', 'gamepad', 'file' for an import); clock: 'wall'
    // (the real 10 Hz) or 'virtual' (the simulator's, as fast as it runs);
    // worst_period_ms: the longest tick on the wall clock. NULL or '': not
    // known (stored before). Trials gain the same loop timing. A demo's
    // exclusions are a log, never edited: the newest row per demo says
    // whether it is excluded and why. A model retrained into a cell that
    // held one supersedes it: the old model keeps its rows and trials, is
    // listed as superseded and never counted.
    {7, R"sql(
ALTER TABLE demos ADD COLUMN source TEXT NOT NULL DEFAULT '';
ALTER TABLE demos ADD COLUMN clock TEXT CHECK (clock IS NULL OR clock IN ('wall', 'virtual'));
ALTER TABLE demos ADD COLUMN worst_period_ms REAL;
UPDATE demos SET source = 'file' WHERE origin = 'imported';
UPDATE demos SET source = 'sim operator' WHERE origin = 'recorded' AND operator_name = 'expert-sim';
ALTER TABLE trials ADD COLUMN clock TEXT CHECK (clock IS NULL OR clock IN ('wall', 'virtual'));
ALTER TABLE trials ADD COLUMN late_ticks INTEGER;
ALTER TABLE trials ADD COLUMN worst_period_ms REAL;
CREATE TABLE demo_exclusions (
  demo_id INTEGER NOT NULL REFERENCES demos(id) ON DELETE CASCADE,
  seq INTEGER NOT NULL CHECK (seq >= 1),
  excluded INTEGER NOT NULL CHECK (excluded IN (0, 1)),
  reason TEXT NOT NULL CHECK (excluded = 0 OR length(trim(reason)) > 0),
  at_ms INTEGER NOT NULL,
  PRIMARY KEY (demo_id, seq)
);
ALTER TABLE models ADD COLUMN superseded_by INTEGER REFERENCES models(id) ON DELETE SET NULL;
)sql"},
    // The success rule's record. Steps keep the physical arm's angles (the
    // simulator's servo horns, h0..h5; NULL on hardware and before). Trials
    // keep the rule they were scored by (NULL for the operator's judgement)
    // and what it measured at the first closure: the plant's offset from the
    // image centre, its visible share, the largest single-tick joint move in
    // the settle window, its joint, and the angles it was measured on. The
    // one reason early_closure becomes not_centred or not_settled. Every
    // automatically scored trial before this was judged on the commanded
    // angles with the tolerances below; rejudge.cpp measures each one's
    // closure again from its steps with that rule and splits its reason.
    {8, R"sql(
ALTER TABLE trial_steps ADD COLUMN h0 REAL;
ALTER TABLE trial_steps ADD COLUMN h1 REAL;
ALTER TABLE trial_steps ADD COLUMN h2 REAL;
ALTER TABLE trial_steps ADD COLUMN h3 REAL;
ALTER TABLE trial_steps ADD COLUMN h4 REAL;
ALTER TABLE trial_steps ADD COLUMN h5 REAL;
ALTER TABLE trials ADD COLUMN rule_centre_px REAL;
ALTER TABLE trials ADD COLUMN rule_min_visible REAL;
ALTER TABLE trials ADD COLUMN rule_settle_ticks INTEGER;
ALTER TABLE trials ADD COLUMN rule_settle_rad REAL;
ALTER TABLE trials ADD COLUMN rule_settle_on TEXT
  CHECK (rule_settle_on IS NULL OR rule_settle_on IN ('horns', 'commands'));
ALTER TABLE trials ADD COLUMN closure_dx REAL;
ALTER TABLE trials ADD COLUMN closure_dy REAL;
ALTER TABLE trials ADD COLUMN closure_visible REAL;
ALTER TABLE trials ADD COLUMN settle_step REAL;
ALTER TABLE trials ADD COLUMN settle_joint INTEGER CHECK (settle_joint IS NULL OR settle_joint BETWEEN 0 AND 4);
ALTER TABLE trials ADD COLUMN settled_on TEXT
  CHECK (settled_on IS NULL OR settled_on IN ('horns', 'commands'));
UPDATE trials SET rule_centre_px = 5.0, rule_min_visible = 0.9, rule_settle_ticks = 5,
  rule_settle_rad = 0.02, rule_settle_on = 'commands'
  WHERE scorer = 'auto' AND outcome IN ('success', 'failure');
)sql",
     false, &RejudgeStoredTrials},
    // The rehearsal issue's record: a replay of a stored demo (`demos
    // replay`), linked to it, with what was sent and read back and what the
    // camera saw at every tick, and the comparison with the demo as JSON.
    {9, R"sql(
CREATE TABLE replays (
  id INTEGER PRIMARY KEY,
  demo_id INTEGER NOT NULL REFERENCES demos(id) ON DELETE CASCADE,
  driver TEXT NOT NULL,
  clock TEXT NOT NULL CHECK (clock IN ('wall', 'virtual')),
  started_ms INTEGER NOT NULL,
  ended_ms INTEGER,
  status TEXT NOT NULL CHECK (status IN ('running', 'complete', 'cut_short')),
  frame_count INTEGER NOT NULL DEFAULT 0,
  fault TEXT NOT NULL DEFAULT '',
  late_ticks INTEGER,
  worst_period_ms REAL,
  seed INTEGER NOT NULL,
  config TEXT NOT NULL,
  report TEXT NOT NULL DEFAULT '',
  writer_pid INTEGER NOT NULL
);
CREATE INDEX replays_by_demo ON replays(demo_id);
CREATE TABLE replay_frames (
  replay_id INTEGER NOT NULL REFERENCES replays(id) ON DELETE CASCADE,
  idx INTEGER NOT NULL,
  t_ms INTEGER NOT NULL,
  j0 REAL, j1 REAL, j2 REAL, j3 REAL, j4 REAL, j5 REAL,
  c0 REAL, c1 REAL, c2 REAL, c3 REAL, c4 REAL, c5 REAL,
  rgb BLOB NOT NULL CHECK (length(rgb) = 12288),
  PRIMARY KEY (replay_id, idx)
);
)sql"},
};

static_assert(
    [] {
      int v = 0;
      for (const Migration& m : kMigrations) {
        if (m.version != v + 1) return false;
        v = m.version;
      }
      return v == kSchemaVersion;
    }(),
    "kMigrations run in version order 1, 2, ... up to kSchemaVersion");

int ReadPragmaInt(Connection& db, const char* pragma) {
  Statement st(db, pragma);
  return st.Step() ? static_cast<int>(st.Int(0)) : 0;
}

void Apply(Connection& db, const Migration& m) {
  // PRAGMA foreign_keys is a no-op inside a transaction: set it before.
  if (m.rebuilds) db.Exec("PRAGMA foreign_keys = OFF");
  struct KeysBackOn {
    Connection& db;
    bool on;
    ~KeysBackOn() {
      if (!on) return;
      try {
        db.Exec("PRAGMA foreign_keys = ON");
      } catch (const StoreError&) {
      }
    }
  } keys_back_on{db, m.rebuilds};
  Transaction tx(db);
  // Re-read under the write lock: another process may have migrated first.
  if (ReadPragmaInt(db, "PRAGMA user_version") >= m.version) return;
  db.Exec(m.sql);
  if (m.after != nullptr) m.after(db);
  if (m.rebuilds) {
    Statement violations(db, "PRAGMA foreign_key_check");
    if (violations.Step()) {
      db.Fail("migration " + std::to_string(m.version) + " found rows of " + violations.Text(0) +
                  " with no parent in " + violations.Text(2) + "; the store is unchanged",
              StoreProblem::kCorrupt);
    }
  }
  if (m.version == 1) db.Exec("PRAGMA application_id = " + std::to_string(kApplicationId));
  // PRAGMA takes no parameters; the version is this code's constant.
  db.Exec("PRAGMA user_version = " + std::to_string(m.version));
  tx.Commit();
}

}  // namespace

const char* MigrationSql(int version) {
  for (const Migration& m : kMigrations) {
    if (m.version == version) return m.sql;
  }
  throw std::out_of_range("no migration " + std::to_string(version));
}

void PrepareStore(Connection& db, StoreAccess access) {
  // Only reads until every refusal has been decided, so a refused file is
  // left byte-for-byte as it was.
  int app_id = 0;
  int version = 0;
  try {
    app_id = ReadPragmaInt(db, "PRAGMA application_id");
    version = ReadPragmaInt(db, "PRAGMA user_version");
  } catch (const StoreError& e) {
    // Locked, unreadable or read-only files say so (their own code).
    if (e.problem() != StoreProblem::kNotSqlite) throw;
    db.Fail("not a bcstation store (not an SQLite database)", StoreProblem::kNotStore);
  }
  if (app_id != 0 && app_id != kApplicationId) {
    db.Fail("not a bcstation store (SQLite file of another application)", StoreProblem::kNotStore);
  }
  if (version > kSchemaVersion) {
    db.Fail("schema version " + std::to_string(version) + " is newer than this bcstation knows (" +
                std::to_string(kSchemaVersion) + "); use a newer bcstation",
            StoreProblem::kNewerSchema);
  }
  if (version == 0 && ReadPragmaInt(db, "SELECT count(*) FROM sqlite_master") > 0) {
    db.Fail("not a bcstation store (SQLite file with tables but no schema version)",
            StoreProblem::kNotStore);
  }
  if (access == StoreAccess::kRead) {
    if (version == 0) {
      std::error_code ec;
      const bool empty = std::filesystem::file_size(db.path(), ec) == 0 && !ec;
      db.Fail(empty ? "not a bcstation store (empty file)"
                    : "not a bcstation store (empty SQLite database)",
              StoreProblem::kNotStore);
    }
    if (version < kSchemaVersion) {
      db.Fail("schema version " + std::to_string(version) + " is older than this bcstation's (" +
                  std::to_string(kSchemaVersion) + "); upgrade it with bcstation db migrate --db " +
                  ShellWord(db.path()),
              StoreProblem::kOlderSchema);
    }
    db.Exec("PRAGMA foreign_keys = ON");  // a connection setting: writes nothing
    return;
  }
  // 64 KiB pages hold five 12 KB frames each instead of chaining every
  // frame through overflow pages: several times faster bulk append and load.
  // Only takes effect on a file with no tables yet (before WAL is set).
  if (version == 0) db.Exec("PRAGMA page_size = 65536");
  // WAL + NORMAL: a commit appends to the WAL without an fsync, and every
  // committed frame survives a killed process (not a power cut).
  db.Exec("PRAGMA journal_mode = WAL");
  db.Exec("PRAGMA synchronous = NORMAL");
  db.Exec("PRAGMA foreign_keys = ON");
  for (const Migration& m : kMigrations) {
    if (m.version > version) Apply(db, m);
  }
}

}  // namespace bc::db
