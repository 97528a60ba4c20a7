#pragma once
// The station's SQLite store: typed read/write of engine records
// (DESIGN.md "Records"). The only SQL in the tree lives behind this API.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "db/cell_claim.hpp"
#include "db/check_report.hpp"
#include "db/demo_writer.hpp"
#include "db/record_check.hpp"
#include "db/schema.hpp"
#include "db/shard.hpp"
#include "db/sqlite.hpp"
#include "db/store_error.hpp"
#include "db/trial_writer.hpp"
#include "engine/records.hpp"
#include "engine/replay.hpp"

namespace bc::db {

/// One connection to one store file. Not thread-safe: one Store per thread
/// (the console trains on its own Store). Non-copyable, movable; writers it
/// hands out must not outlive it. Every failure throws StoreError
/// "<file>: <problem>". Times are stored as given (Unix ms, t_ms).
class Store {
 public:
  /// Opens `path` read-write, creating and migrating it as needed. Refuses
  /// (file left unchanged) "", ":memory:" and URIs, a non-SQLite file,
  /// another application's database and a schema newer than kSchemaVersion.
  explicit Store(const std::string& path);
  /// Read-write, never created: a missing file is StoreError
  /// "<file>: no such store" (kMissing).
  static Store OpenExisting(const std::string& path);
  /// For commands that only read. SQLITE_OPEN_READONLY: the file is never
  /// created, initialised, migrated or written. Refuses a missing file
  /// (kMissing) and one that is not already a bcstation store, e.g. zero
  /// bytes (kNotStore). A WAL store in a folder this user cannot write (no
  /// -shm can be made) is read immutable when it has no -wal file, i.e. when
  /// every commit is in the main file.
  static Store OpenReadOnly(const std::string& path);

  enum class IfMissing { kCreate, kRefuse };
  /// For commands that record. Before any work: creates and initialises the
  /// file when missing (kCreate) or empty, migrates it, then proves it takes
  /// a write (BEGIN IMMEDIATE, rolled back: read-only, permission, locked)
  /// and that it is not damaged (PRAGMA quick_check, a full read: about
  /// 0.1 s per 100 MB from the page cache). Every refusal is a StoreError
  /// with its StoreProblem and leaves the file as it was.
  static Store OpenForWriting(const std::string& path, IfMissing missing = IfMissing::kCreate);

  Store(Store&&) noexcept = default;
  Store& operator=(Store&&) noexcept = default;
  ~Store() = default;

  const std::string& path() const { return path_; }

  // Demos. frame_count is the number of frames stored.
  /// Inserts `info` with status recording and writer_pid = getpid(); the
  /// writer appends its frames, committing as `flush` says.
  std::unique_ptr<DemoWriter> BeginDemo(const DemoInfo& info,
                                        FlushPolicy flush = FlushPolicy::kEveryFrame);
  std::vector<DemoInfo> ListDemos() const;  ///< by id
  DemoInfo GetDemo(std::int64_t id) const;  ///< "no demo 12"
  /// By index. A frame whose checksum does not match its image is
  /// StoreError "demo 3 frame 17: checksum mismatch" (frames stored under
  /// schema 1 have none and load unverified).
  std::vector<FrameRecord> LoadFrames(std::int64_t demo_id) const;
  /// Stores a bench's JSON under its id once; a later call with the same id
  /// must carry the same JSON (StoreError otherwise: the draws that make it
  /// changed). Call before recording a demo or trial that names it.
  void RecordBench(const std::string& id, const std::string& json);
  /// The stored JSON of a bench, if any.
  std::optional<std::string> BenchJson(const std::string& id) const;
  /// The joints of a demo's last frame (its end configuration), without
  /// reading any image; empty for a demo without frames.
  std::optional<Joints> LastJoints(std::int64_t demo_id) const;
  void SetDemoStatus(std::int64_t id, DemoStatus s);
  /// Who drove the demo (DemoInfo::source), once the recording knows.
  void SetDemoSource(std::int64_t id, const std::string& source);
  /// Excludes a demo from training, new experiments' pools and exports,
  /// with why (one line, not empty); including it again undoes that. Each
  /// is a new row of the demo's exclusion log, so nothing is lost. "no demo
  /// 12"; excluding an excluded demo (or including an included one) is
  /// StoreError naming its state. Returns the demo as it now is.
  DemoInfo ExcludeDemo(std::int64_t id, const std::string& reason);
  DemoInfo IncludeDemo(std::int64_t id);
  /// Every row of a demo's exclusion log, oldest first: (excluded, reason, at_ms).
  struct ExclusionEntry {
    bool excluded = false;
    std::string reason;
    std::int64_t at_ms = 0;
  };
  std::vector<ExclusionEntry> ExclusionLog(std::int64_t demo_id) const;
  /// Demo id by content fingerprint (db/demo_fingerprint.hpp) for every demo
  /// with frames: the stored one, or for demos stored before schema 6 (or
  /// cut short) computed from their frames' checksums and joints.
  std::map<std::uint64_t, std::int64_t> ContentFingerprints() const;
  /// Runs `work` in one transaction (BEGIN IMMEDIATE ... COMMIT): the
  /// writers it begins nest in it, so any exception (an interrupt, a full
  /// disk) rolls every row back and the store file is left as it was; a
  /// killed process leaves only an uncommitted WAL tail, which SQLite
  /// discards. Holds the write lock throughout (`dataset import`).
  void AllOrNothing(const std::function<void()>& work);

  // Models. Weights are float32 in host (little-endian) order with their
  // element count and an FNV-1a checksum.
  /// Returns the new id. With `cell`, the model is that claimed cell's one
  /// model (m.experiment_id must be the cell's experiment), stored only while
  /// the claim is held: StoreError when it was taken over or the cell has a
  /// model already (models.cell_id is unique).
  std::int64_t InsertModel(const ModelRecord& m, const CellClaim* cell = nullptr);
  /// Stores `m` as the one model of its cell in experiment m.experiment_id,
  /// an experiment the operator works in by hand (no claims): the cell of
  /// (m.train_demo_ids.size(), m.rep, m.hyper.seed), added (done) when
  /// missing. A model the cell held is superseded: kept with its split and
  /// trials, no longer the cell's, its superseded_by naming the new model.
  /// One transaction. Returns the new model's id and the superseded one's.
  struct CellModel {
    std::int64_t id = 0;
    std::optional<std::int64_t> superseded;
  };
  CellModel InsertCellModel(const ModelRecord& m);
  /// With weights; a blob whose size or checksum is wrong is StoreError.
  ModelRecord GetModel(std::int64_t id) const;
  std::vector<ModelRecord> ListModels() const;  ///< by id, weights left empty

  // Trials. step_count is the number of steps stored.
  /// Inserts `info` (with its closures, if any) as outcome running and
  /// writer_pid = getpid(); the writer commits as `flush` says.
  std::unique_ptr<TrialWriter> BeginTrial(const TrialInfo& info,
                                          FlushPolicy flush = FlushPolicy::kEveryFrame);
  TrialInfo GetTrial(std::int64_t id) const;  ///< "no trial 12"
  /// By id; only those of `experiment_id` when given.
  std::vector<TrialInfo> ListTrials(std::optional<std::int64_t> experiment_id = {}) const;
  /// By index; a stored frame is verified as LoadFrames does.
  std::vector<TrialStep> LoadTrialSteps(std::int64_t trial_id) const;

  // Experiments.
  /// Returns the new id; `cells` (number, demo_count, rep, seed) are stored
  /// with it as pending, in the same transaction.
  std::int64_t CreateExperiment(const ExperimentRecord& e,
                                const std::vector<ExperimentCell>& cells = {});
  void UpdateExperiment(const ExperimentRecord& e);       ///< all fields, by e.id
  ExperimentRecord GetExperiment(std::int64_t id) const;  ///< "no experiment 12"
  std::vector<ExperimentRecord> ListExperiments() const;  ///< by id

  // Experiment cells (db/experiment_cell.hpp, db/cell_claim.hpp).
  /// Adds the cells an experiment lacks (by number), e.g. one stored before
  /// cells existed; a cell given with model_id adopts that model (its
  /// models.cell_id is set). One transaction.
  void AddExperimentCells(std::int64_t experiment_id, const std::vector<ExperimentCell>& cells);
  /// By experiment and number; every experiment's when none is given.
  std::vector<ExperimentCell> ListExperimentCells(
      std::optional<std::int64_t> experiment_id = {}) const;
  /// Claims cell `number` of the experiment, or without it the first cell
  /// that is pending or whose holder is gone (ClaimStale): holder this
  /// process (pid, host name), a fresh token, claimed and heartbeat now.
  /// Decided and written under the write lock (BEGIN IMMEDIATE), so two
  /// runs never hold one cell. Null when no cell can be claimed.
  std::unique_ptr<CellClaim> ClaimCell(std::int64_t experiment_id, std::optional<int> number = {});

  // Shards (db/shard.hpp).
  /// Makes this store, which must hold no record yet, a shard of
  /// experiment `info.experiment_id` of `main`: copies the experiment, its
  /// cells (pending, no holder, no model), every bench and the rows of the
  /// `pool` demos (no frames), and records `info`. One transaction.
  void InitShard(const Store& main, const ShardInfo& info, const std::vector<std::int64_t>& pool);
  /// The shard_info row; empty for a store that is not a shard.
  std::optional<ShardInfo> GetShardInfo() const;
  /// Replays (db/replays.cpp). BeginReplay stores `info` (id, started_ms and
  /// writer_pid filled) and returns the id; AppendReplayTick commits one
  /// tick; FinishReplay writes status, end, counts, timing, fault and report.
  std::int64_t BeginReplay(const ReplayInfo& info);
  void AppendReplayTick(std::int64_t replay_id, const ReplayTick& tick);
  void FinishReplay(const ReplayInfo& info);
  ReplayInfo GetReplay(std::int64_t id) const;  ///< "no replay 12"
  /// By id; of one demo when given.
  std::vector<ReplayInfo> ListReplays(std::optional<std::int64_t> demo_id = {}) const;
  std::vector<ReplayTick> LoadReplayTicks(std::int64_t replay_id) const;

  /// Folds the done cells of the shards at `paths` (opened read-only) into
  /// this store: per cell its model (with its split), trials, steps and
  /// closures are read as records and written here through the store's own
  /// writers, with new ids, and the cell becomes done with the worker as
  /// holder and the shard in its source. A trial left running in a done
  /// cell (its writer was killed, the scene rerun) is not copied. A cell
  /// done here already (from this shard or by other work), or held or with
  /// a model here, is left as it is, so merging twice changes nothing. An
  /// experiment whose cells are then all done is marked complete. Every
  /// shard is checked before any write: StoreError naming the shard when it
  /// is not a shard, is damaged (integrity_check, foreign_key_check), its
  /// schema is not the station's, its experiment is not here or has other
  /// settings, its pool demos or benches differ from this store's, or a
  /// cell it brings disagrees with what can be derived again
  /// (db/record_check.hpp: `rules` reads the experiment's settings, this
  /// store's frames give the MSEs), naming the cell and the row. One
  /// transaction.
  std::vector<ShardMerge> MergeShards(const std::vector<std::string>& paths,
                                      const ExperimentRules& rules);

  /// integrity_check, foreign_key_check, the schema, weight blobs, frame
  /// checksums, every trial re-scored from its steps, every experiment
  /// cell's records against what can be derived again (db/record_check.hpp;
  /// the settings through `rules` when given, the MSEs when this store
  /// holds the pool's frames), census, the demos and trials cut short, and
  /// the claimed and stale experiment cells (see CheckReport). Reads only.
  CheckReport Check(const ExperimentRules* rules = nullptr) const;

 private:
  /// The records of `e`'s cells (those numbered in `only_cells`, when
  /// given) against what can be derived again; every problem goes to
  /// `problem`, one line naming the cell and the row. `frames`: the store
  /// with the pool's frames (null: MSEs and split not recomputed). Returns
  /// the ids of the trials it looked at. Reads only (db/record_check.cpp).
  std::set<std::int64_t> VerifyExperiment(const ExperimentRecord& e,
                                          const std::set<int>* only_cells,
                                          const ExperimentRules* rules, const Store* frames,
                                          const ProblemFn& problem) const;
  /// Check's census after integrity_check: may throw at a damaged page.
  void CheckRecords(CheckReport& r, const ExperimentRules* rules) const;
  Store(const std::string& path, OpenMode mode, StoreAccess access);
  void CheckWritable();  ///< BEGIN IMMEDIATE + ROLLBACK, then quick_check

  std::string path_;
  std::unique_ptr<Connection> db_;
};

/// True when `pid` names a live process (kill(pid, 0) does not fail with
/// ESRCH). A `recording` demo or `running` trial whose writer is not alive
/// was interrupted.
bool WriterAlive(std::int64_t pid);

}  // namespace bc::db
