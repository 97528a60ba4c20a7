#include "db/store.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>
#include <exception>
#include <filesystem>
#include <random>
#include <set>

#include "db/demo_fingerprint.hpp"
#include "db/frame_checksum.hpp"
#include "db/record_json.hpp"
#include "db/rows.hpp"
#include "db/schema.hpp"
#include "engine/shell_text.hpp"

namespace bc::db {
namespace {

static_assert(std::endian::native == std::endian::little,
              "weights blobs are little-endian float32");

constexpr const char* kDemoColumns =
    "d.id, d.placement, d.offset, d.start_j0, d.start_j1, d.start_j2, d.start_j3, d.start_j4,"
    " d.start_j5, d.operator_name, d.driver, d.started_ms, d.ended_ms, d.status,"
    " (SELECT count(*) FROM frames f WHERE f.demo_id = d.id), d.achieved_hz, d.late_ticks,"
    " d.seed, d.config, d.fault, d.notes, d.writer_pid, d.bench, d.origin, d.source, d.clock,"
    " d.worst_period_ms, x.excluded, x.reason, x.at_ms FROM demos d"
    " LEFT JOIN demo_exclusions x ON x.demo_id = d.id AND x.seq ="
    " (SELECT max(y.seq) FROM demo_exclusions y WHERE y.demo_id = d.id)";

constexpr const char* kTrialColumns =
    "t.id, t.model_id, t.experiment_id, t.placement, t.offset, t.driver, t.started_ms,"
    " t.ended_ms, (SELECT count(*) FROM trial_steps s WHERE s.trial_id = t.id), t.outcome,"
    " t.reason, t.scorer, t.seed, t.fault, t.notes, t.writer_pid, t.time_to_centre_s,"
    " t.base_path, t.max_base_step, t.base_overshoots, t.final_base, t.bench, t.clock,"
    " t.late_ticks, t.worst_period_ms, t.rule_centre_px, t.rule_min_visible,"
    " t.rule_settle_ticks, t.rule_settle_rad, t.rule_settle_on, t.closure_dx, t.closure_dy,"
    " t.closure_visible, t.settle_step, t.settle_joint, t.settled_on FROM trials t";

// Everything but the weights blob, which GetModel reads on its own.
constexpr const char* kModelColumns =
    "id, arch, rep, hyper_json, split_seed, norm_json, weight_count, weight_checksum,"
    " curve_json, best_epoch, train_mse, train_mse_joints, val_mse, val_mse_joints, test_mse,"
    " test_mse_joints, wall_seconds, code_version, created_ms, experiment_id, notes,"
    " superseded_by FROM models";

constexpr const char* kExperimentColumns =
    "id, name, config_json, status, created_ms, finished_ms, notes FROM experiments";

constexpr const char* kSplitParts[3] = {"train", "val", "test"};

std::string Select(const char* columns, const char* rest) {
  return std::string("SELECT ") + columns + " " + rest;
}

/// FNV-1a, 64 bits, over the blob bytes: cheap and enough to catch a
/// truncated or overwritten blob.
std::uint64_t Checksum(std::span<const std::uint8_t> bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::uint8_t b : bytes) {
    h ^= b;
    h *= 1099511628211ull;
  }
  return h;
}

/// Empty text is stored as NULL (a record with no bench).
std::optional<std::string> OptionalText(const std::string& s) {
  return s.empty() ? std::nullopt : std::optional<std::string>(s);
}

std::span<const std::uint8_t> WeightBytes(const std::vector<float>& w) {
  return {reinterpret_cast<const std::uint8_t*>(w.data()), w.size() * sizeof(float)};
}

template <typename E>
E ParseOrFail(const Connection& db, std::optional<E> v, const std::string& what) {
  if (!v) db.Fail("unknown " + what);
  return *v;
}

DemoInfo ReadDemo(const Connection& db, const Statement& st) {
  int c = 0;
  DemoInfo d;
  d.id = st.Int(c++);
  d.placement = st.Text(c++);
  d.offset = st.Double(c++);
  d.start_pose = ReadJoints(st, c);
  d.operator_name = st.Text(c++);
  d.driver = st.Text(c++);
  d.started_ms = st.Int(c++);
  d.ended_ms = st.Int(c++);
  d.status = ParseOrFail(db, ParseDemoStatus(st.Text(c)), "demo status " + st.Text(c));
  ++c;
  d.frame_count = static_cast<int>(st.Int(c++));
  d.achieved_hz = st.Double(c++);
  d.late_ticks = static_cast<int>(st.Int(c++));
  d.seed = st.Uint64(c++);
  d.config = st.Text(c++);
  d.fault = st.Text(c++);
  d.notes = st.Text(c++);
  d.writer_pid = st.Int(c++);
  if (!st.IsNull(c)) d.bench = st.Text(c);
  ++c;
  d.imported = st.Text(c++) == "imported";
  d.source = st.Text(c++);
  if (!st.IsNull(c)) d.clock = st.Text(c);
  ++c;
  if (!st.IsNull(c)) d.worst_period_ms = st.Double(c);
  ++c;
  if (!st.IsNull(c) && st.Int(c) == 1)
    d.excluded = DemoInfo::Exclusion{st.Text(c + 1), st.Int(c + 2)};
  return d;
}

TrialInfo ReadTrial(const Connection& db, const Statement& st) {
  int c = 0;
  TrialInfo t;
  t.id = st.Int(c++);
  t.model_id = st.Int(c++);
  t.experiment_id = st.OptionalInt(c++);
  t.placement = st.Text(c++);
  t.offset = st.Double(c++);
  t.driver = st.Text(c++);
  t.started_ms = st.Int(c++);
  t.ended_ms = st.Int(c++);
  t.step_count = static_cast<int>(st.Int(c++));
  t.outcome = ParseOrFail(db, ParseTrialOutcome(st.Text(c)), "trial outcome " + st.Text(c));
  ++c;
  t.reason = ParseOrFail(db, ParseFailureReason(st.Text(c)), "failure reason " + st.Text(c));
  ++c;
  t.scorer = st.Text(c++);
  t.seed = st.Uint64(c++);
  t.fault = st.Text(c++);
  t.notes = st.Text(c++);
  t.writer_pid = st.Int(c++);
  if (!st.IsNull(c + 1)) {
    BehaviourMetrics b;
    if (!st.IsNull(c)) b.time_to_centre_s = st.Double(c);
    b.base_path_rad = st.Double(c + 1);
    b.max_base_step_rad = st.Double(c + 2);
    b.base_overshoots = static_cast<int>(st.Int(c + 3));
    b.final_base_rad = st.Double(c + 4);
    t.behaviour = b;
  }
  if (!st.IsNull(c + 5)) t.bench = st.Text(c + 5);
  if (!st.IsNull(c + 6)) t.clock = st.Text(c + 6);
  if (!st.IsNull(c + 7)) t.late_ticks = static_cast<int>(st.Int(c + 7));
  if (!st.IsNull(c + 8)) t.worst_period_ms = st.Double(c + 8);
  c += 9;
  ReadTrialJudgement(db, st, c, t);
  return t;
}

ExperimentRecord ReadExperiment(const Statement& st) {
  return {st.Int(0), st.Text(1), st.Text(2), st.Text(3), st.Int(4), st.Int(5), st.Text(6)};
}

struct ModelRow {
  ModelRecord model;
  std::int64_t weight_count = 0;
  std::uint64_t weight_checksum = 0;
};

ModelRow ReadModel(const Connection& db, const Statement& st) {
  ModelRow row;
  ModelRecord& m = row.model;
  int c = 0;
  m.id = st.Int(c++);
  try {
    m.arch = st.Text(c++);
    m.rep = ParseOrFail(db, ParseActionRep(st.Text(c)), "representation " + st.Text(c));
    ++c;
    m.hyper = HyperFromJson(st.Text(c++));
    m.split_seed = st.Uint64(c++);
    m.norm = NormFromJson(st.Text(c++));
    row.weight_count = st.Int(c++);
    row.weight_checksum = st.Uint64(c++);
    m.curve = CurveFromJson(st.Text(c++));
    m.best_epoch = static_cast<int>(st.Int(c++));
    for (MseReport* mse : {&m.train_mse, &m.val_mse, &m.test_mse}) {
      mse->overall = st.Double(c++);
      mse->per_joint = JointsFromJson(st.Text(c++));
    }
    m.wall_seconds = st.Double(c++);
    m.code_version = st.Text(c++);
    m.created_ms = st.Int(c++);
    m.experiment_id = st.OptionalInt(c++);
    m.notes = st.Text(c++);
    m.superseded_by = st.OptionalInt(c++);
  } catch (const StoreError&) {
    throw;
  } catch (const std::exception& e) {
    db.Fail("model " + std::to_string(m.id) + ": bad stored field: " + e.what());
  }
  return row;
}

void LoadSplit(Connection& db, ModelRecord& m) {
  Statement st(db, "SELECT part, demo_id FROM model_demos WHERE model_id = ? ORDER BY part, pos");
  st.Add(m.id);
  while (st.Step()) {
    const std::string part = st.Text(0);
    auto& ids = part == "train" ? m.train_demo_ids
                : part == "val" ? m.val_demo_ids
                                : m.test_demo_ids;
    ids.push_back(st.Int(1));
  }
}

std::vector<ClosureEvent> LoadClosures(Connection& db, std::int64_t trial_id) {
  Statement st(db, "SELECT step, t_ms FROM trial_closures WHERE trial_id = ? ORDER BY seq");
  st.Add(trial_id);
  std::vector<ClosureEvent> out;
  while (st.Step()) out.push_back({static_cast<int>(st.Int(0)), st.Int(1)});
  return out;
}

std::map<std::string, int> CountBy(Connection& db, const char* sql) {
  std::map<std::string, int> out;
  Statement st(db, sql);
  while (st.Step()) out[st.Text(0)] = static_cast<int>(st.Int(1));
  return out;
}

int CountRows(Connection& db, const char* sql) {
  Statement st(db, sql);
  return st.Step() ? static_cast<int>(st.Int(0)) : 0;
}

constexpr const char* kCellColumns =
    "id, experiment_id, cell, demo_count, rep, seed, status, holder_pid, holder_host,"
    " claimed_ms, heartbeat_ms, model_id, source FROM experiment_cells";

ExperimentCell ReadCell(const Connection& db, const Statement& st) {
  ExperimentCell c;
  c.id = st.Int(0);
  c.experiment_id = st.Int(1);
  c.number = static_cast<int>(st.Int(2));
  c.demo_count = static_cast<int>(st.Int(3));
  c.rep = ParseOrFail(db, ParseActionRep(st.Text(4)), "representation " + st.Text(4));
  c.seed = st.Uint64(5);
  c.status = ParseOrFail(db, ParseCellStatus(st.Text(6)), "cell status " + st.Text(6));
  c.holder_pid = st.Int(7);
  c.holder_host = st.Text(8);
  c.claimed_ms = st.Int(9);
  c.heartbeat_ms = st.Int(10);
  c.model_id = st.OptionalInt(11);
  c.source = st.Text(12);
  return c;
}

/// Every stored frame against its checksum; the first few mismatches are
/// listed one by one, the rest counted.
void CheckFrames(Connection& db, CheckReport& r) {
  constexpr int kListed = 20;
  int bad = 0;
  auto mismatch = [&](const std::string& what) {
    if (++bad <= kListed) r.problems.push_back(what + ": checksum mismatch");
  };
  {
    Statement st(db, "SELECT demo_id, idx, rgb, rgb_xxh64 FROM frames ORDER BY demo_id, idx");
    while (st.Step()) {
      if (st.IsNull(3)) {
        ++r.unverified_frames;
      } else if (FrameChecksum(st.Blob(2)) != st.Uint64(3)) {
        mismatch("demo " + std::to_string(st.Int(0)) + " frame " + std::to_string(st.Int(1)));
      }
    }
  }
  {
    Statement st(db,
                 "SELECT trial_id, idx, frame, frame_xxh64 FROM trial_steps WHERE frame IS NOT NULL"
                 " ORDER BY trial_id, idx");
    while (st.Step()) {
      if (st.IsNull(3)) {
        ++r.unverified_frames;
      } else if (FrameChecksum(st.Blob(2)) != st.Uint64(3)) {
        mismatch("trial " + std::to_string(st.Int(0)) + " step " + std::to_string(st.Int(1)));
      }
    }
  }
  if (bad > kListed) {
    r.problems.push_back(std::to_string(bad - kListed) + " more frames fail their checksum");
  }
}

/// A cell's model must name the cell back (both are written together).
void CheckCells(Connection& db, CheckReport& r) {
  Statement st(db,
               "SELECT c.experiment_id, c.cell, c.model_id FROM experiment_cells c"
               " JOIN models m ON m.id = c.model_id WHERE m.cell_id IS NOT c.id");
  while (st.Step()) {
    r.problems.push_back("experiment " + std::to_string(st.Int(0)) + " cell " +
                         std::to_string(st.Int(1)) + ": model " + std::to_string(st.Int(2)) +
                         " does not name the cell");
  }
}

/// Inserts the cells the experiment lacks (by number), as pending; a cell
/// with a model_id adopts that model. Caller holds the transaction.
void AddCells(Connection& db, std::int64_t experiment_id,
              const std::vector<ExperimentCell>& cells) {
  Statement add(db,
                "INSERT INTO experiment_cells (experiment_id, cell, demo_count, rep, seed, status,"
                " holder_pid, holder_host, claim_token, claimed_ms, heartbeat_ms, model_id)"
                " VALUES (?, ?, ?, ?, ?, 'pending', 0, '', 0, 0, 0, ?)"
                " ON CONFLICT (experiment_id, cell) DO NOTHING");
  Statement adopt(db, "UPDATE models SET cell_id = ? WHERE id = ? AND cell_id IS NULL");
  for (const ExperimentCell& c : cells) {
    add.Reset();
    add.AddAll(experiment_id, c.number, c.demo_count, ToString(c.rep), c.seed, c.model_id).Run();
    if (db.Changes() == 0 || !c.model_id) continue;
    adopt.Reset();
    adopt.AddAll(db.LastInsertId(), *c.model_id).Run();
    if (db.Changes() == 0) {
      db.Fail("model " + std::to_string(*c.model_id) + " belongs to another cell already");
    }
  }
}

}  // namespace

bool WriterAlive(std::int64_t pid) {
  if (pid <= 0) return false;
  // EPERM: the process exists but belongs to someone else.
  return kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH;
}

Store::Store(const std::string& path) : Store(path, OpenMode::kCreate, StoreAccess::kWrite) {}

Store::Store(const std::string& path, OpenMode mode, StoreAccess access)
    : path_(path), db_(std::make_unique<Connection>(path, mode)) {
  PrepareStore(*db_, access);
}

namespace {
/// Refuses a path that names no file (kMissing) or a folder (kNotStore).
void RequireStoreFile(const std::string& path) {
  CheckStorePath(path);
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw StoreError(path, "not a bcstation store (a folder)", StoreProblem::kNotStore);
  }
  if (!std::filesystem::exists(path, ec)) {
    throw StoreError(path, "no such store", StoreProblem::kMissing);
  }
}
}  // namespace

Store Store::OpenExisting(const std::string& path) {
  RequireStoreFile(path);
  return Store(path, OpenMode::kReadWrite, StoreAccess::kWrite);
}

Store Store::OpenReadOnly(const std::string& path) {
  RequireStoreFile(path);
  try {
    return Store(path, OpenMode::kReadOnly, StoreAccess::kRead);
  } catch (const StoreError& e) {
    // A WAL store needs its -shm, which this user cannot create in a
    // read-only folder. With no -wal every commit is in the main file and
    // nobody can be writing (a writer needs the folder too): read it as an
    // immutable file, without locks or -shm.
    std::error_code ec;
    if (e.problem() != StoreProblem::kReadOnly || std::filesystem::exists(path + "-wal", ec)) {
      throw;
    }
    return Store(path, OpenMode::kImmutable, StoreAccess::kRead);
  }
}

Store Store::OpenForWriting(const std::string& path, IfMissing missing) {
  std::error_code ec;
  if (missing == IfMissing::kRefuse || std::filesystem::is_directory(path, ec)) {
    RequireStoreFile(path);
  }
  // A store this call creates and cannot initialise for a full disk (or a
  // file size limit) is removed again, so a refused command leaves no empty
  // file behind that later commands would take for a store. Only then: any
  // other refusal of a new file (locked, say) may be another process
  // creating the same store, whose file must stay.
  const bool existed = std::filesystem::exists(path, ec);
  try {
    Store store(path, OpenMode::kCreate, StoreAccess::kWrite);
    store.CheckWritable();
    return store;
  } catch (const StoreError& e) {
    if (!existed && e.problem() == StoreProblem::kFull) {
      for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
        std::filesystem::remove(path + suffix, ec);
      }
    }
    throw;
  }
}

void Store::CheckWritable() {
  // Read-only file or folder, permission, a lock held past the busy
  // timeout: each fails here with its own StoreProblem, before any work.
  // (SQLite opens a file this user may not write read-only, and a WAL
  // store's BEGIN IMMEDIATE only locks the -shm: ask it.)
  db_->RequireWritable();
  db_->Exec("BEGIN IMMEDIATE");
  db_->Exec("ROLLBACK");
  // A writer must not add to a damaged store: one full read, without the
  // write lock (WAL readers do not block writers).
  Statement st(*db_, "PRAGMA quick_check(1)");
  if (st.Step() && st.Text(0) != "ok") {
    // One line: SQLite's report is "*** in database main ***\nPage 29: ...".
    std::string finding = st.Text(0);
    const std::string banner = "*** in database main ***";
    if (finding.rfind(banner, 0) == 0) finding.erase(0, banner.size());
    std::replace(finding.begin(), finding.end(), '\n', ' ');
    finding.erase(0, finding.find_first_not_of(' '));
    db_->Fail("the store is damaged (quick_check: " + finding + "); run bcstation db check --db " +
                  ShellWord(path_),
              StoreProblem::kCorrupt);
  }
}

std::unique_ptr<DemoWriter> Store::BeginDemo(const DemoInfo& info, FlushPolicy flush) {
  Statement st(*db_,
               "INSERT INTO demos (placement, offset, start_j0, start_j1, start_j2, start_j3,"
               " start_j4, start_j5, operator_name, driver, started_ms, ended_ms, status,"
               " achieved_hz, late_ticks, seed, config, fault, notes, writer_pid, bench, origin,"
               " source, clock, worst_period_ms)"
               " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, 'recording', ?, ?, ?, ?, ?, ?, ?, ?,"
               " ?, ?, ?, ?)");
  st.AddAll(info.placement, info.offset);
  AddJoints(st, info.start_pose);
  st.AddAll(info.operator_name, info.driver, info.started_ms, info.ended_ms, info.achieved_hz,
            info.late_ticks, info.seed, info.config, info.fault, info.notes,
            static_cast<std::int64_t>(getpid()), OptionalText(info.bench),
            info.imported ? "imported" : "recorded", info.source, OptionalText(info.clock),
            info.worst_period_ms);
  st.Run();
  return std::unique_ptr<DemoWriter>(new DemoWriter(*db_, db_->LastInsertId(), flush));
}

std::vector<DemoInfo> Store::ListDemos() const {
  Statement st(*db_, Select(kDemoColumns, "ORDER BY d.id"));
  std::vector<DemoInfo> out;
  while (st.Step()) out.push_back(ReadDemo(*db_, st));
  return out;
}

DemoInfo Store::GetDemo(std::int64_t id) const {
  Statement st(*db_, Select(kDemoColumns, "WHERE d.id = ?"));
  st.Add(id);
  if (!st.Step()) db_->Fail("no demo " + std::to_string(id));
  return ReadDemo(*db_, st);
}

void Store::RecordBench(const std::string& id, const std::string& json) {
  Transaction tx(*db_);
  Statement get(*db_, "SELECT json FROM benches WHERE id = ?");
  get.Add(id);
  if (get.Step()) {
    if (get.Text(0) != json) {
      db_->Fail("bench " + id +
                " is stored with other values than this bcstation draws for it; record on a "
                "new store or another bench");
    }
    return;  // the transaction ends unchanged
  }
  Statement put(*db_, "INSERT INTO benches (id, json) VALUES (?, ?)");
  put.AddAll(id, json).Run();
  tx.Commit();
}

std::optional<std::string> Store::BenchJson(const std::string& id) const {
  Statement st(*db_, "SELECT json FROM benches WHERE id = ?");
  st.Add(id);
  if (!st.Step()) return std::nullopt;
  return st.Text(0);
}

std::map<std::uint64_t, std::int64_t> Store::ContentFingerprints() const {
  std::map<std::uint64_t, std::int64_t> out;
  std::vector<std::int64_t> unprinted;
  {
    Statement st(*db_, "SELECT id, fingerprint FROM demos ORDER BY id");
    while (st.Step()) {
      if (st.IsNull(1)) {
        unprinted.push_back(st.Int(0));
      } else {
        out.emplace(st.Uint64(1), st.Int(0));
      }
    }
  }
  for (const std::int64_t id : unprinted) {
    Statement st(*db_,
                 "SELECT rgb_xxh64, rgb, j0, j1, j2, j3, j4, j5 FROM frames WHERE demo_id = ?"
                 " ORDER BY idx");
    st.Add(id);
    DemoFingerprint print;
    while (st.Step()) {
      // Frames of schema 1 carry no checksum: computed from the image.
      const std::uint64_t sum = st.IsNull(0) ? FrameChecksum(st.Blob(1)) : st.Uint64(0);
      int c = 2;
      print.Add(sum, ReadJoints(st, c));
    }
    if (!print.empty()) out.emplace(print.Value(), id);
  }
  return out;
}

void Store::AllOrNothing(const std::function<void()>& work) {
  Transaction tx(*db_);
  work();
  tx.Commit();
}

std::optional<Joints> Store::LastJoints(std::int64_t demo_id) const {
  Statement st(*db_,
               "SELECT j0, j1, j2, j3, j4, j5 FROM frames WHERE demo_id = ? ORDER BY idx DESC"
               " LIMIT 1");
  st.Add(demo_id);
  if (!st.Step()) return std::nullopt;
  int c = 0;
  return ReadJoints(st, c);
}

std::vector<FrameRecord> Store::LoadFrames(std::int64_t demo_id) const {
  Statement st(*db_,
               "SELECT idx, t_ms, j0, j1, j2, j3, j4, j5, v0, v1, v2, v3, v4, v5, buttons, rgb,"
               " rgb_xxh64 FROM frames WHERE demo_id = ? ORDER BY idx");
  st.Add(demo_id);
  std::vector<FrameRecord> out;
  {
    Statement count(*db_, "SELECT count(*) FROM frames WHERE demo_id = ?");
    count.Add(demo_id);
    // FrameRecord is 12 KB: reserve rather than copy on every growth.
    if (count.Step()) out.reserve(static_cast<std::size_t>(count.Int(0)));
  }
  while (st.Step()) {
    FrameRecord& f = out.emplace_back();
    int c = 0;
    f.index = static_cast<int>(st.Int(c++));
    f.t_ms = st.Int(c++);
    f.joints = ReadJoints(st, c);
    f.command.velocity = ReadJoints(st, c);
    f.command.buttons = static_cast<std::uint32_t>(st.Int(c++));
    if (!ReadFrame(st.Blob(c), f.frame)) {
      db_->Fail("demo " + std::to_string(demo_id) + " frame " + std::to_string(f.index) +
                ": image blob has the wrong size");
    }
    if (!st.IsNull(c + 1) && FrameChecksum(st.Blob(c)) != st.Uint64(c + 1)) {
      db_->Fail("demo " + std::to_string(demo_id) + " frame " + std::to_string(f.index) +
                ": checksum mismatch");
    }
  }
  return out;
}

void Store::SetDemoStatus(std::int64_t id, DemoStatus s) {
  Statement st(*db_, "UPDATE demos SET status = ? WHERE id = ?");
  st.AddAll(ToString(s), id).Run();
  if (db_->Changes() == 0) db_->Fail("no demo " + std::to_string(id));
}

std::int64_t Store::InsertModel(const ModelRecord& m, const CellClaim* cell) {
  Transaction tx(*db_);
  if (cell != nullptr && m.experiment_id != cell->cell().experiment_id) {
    db_->Fail("a model of experiment cell " + std::to_string(cell->cell().number) +
              " must belong to experiment " + std::to_string(cell->cell().experiment_id));
  }
  Statement st(*db_,
               "INSERT INTO models (arch, rep, hyper_json, split_seed, norm_json, weight_count,"
               " weight_checksum, curve_json, best_epoch, train_mse, train_mse_joints, val_mse,"
               " val_mse_joints, test_mse, test_mse_joints, wall_seconds, code_version,"
               " created_ms, experiment_id, notes, weights, cell_id)"
               " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  const auto bytes = WeightBytes(m.weights);
  st.AddAll(m.arch, ToString(m.rep), HyperToJson(m.hyper), m.split_seed, NormToJson(m.norm),
            static_cast<std::int64_t>(m.weights.size()), Checksum(bytes), CurveToJson(m.curve),
            m.best_epoch);
  for (const MseReport* mse : {&m.train_mse, &m.val_mse, &m.test_mse}) {
    st.AddAll(mse->overall, JointsToJson(mse->per_joint));
  }
  st.AddAll(m.wall_seconds, m.code_version, m.created_ms, m.experiment_id, m.notes, bytes);
  st.Add(cell != nullptr ? std::optional<std::int64_t>(cell->cell().id) : std::nullopt);
  st.Run();
  const std::int64_t id = db_->LastInsertId();
  if (cell != nullptr) {
    Statement own(*db_,
                  "UPDATE experiment_cells SET model_id = ? WHERE id = ? AND status = 'claimed'"
                  " AND claim_token = ? AND model_id IS NULL");
    own.AddAll(id, cell->cell().id, cell->token()).Run();
    if (db_->Changes() == 0) {
      db_->Fail("experiment " + std::to_string(cell->cell().experiment_id) + " cell " +
                std::to_string(cell->cell().number) +
                ": claim taken over or model stored already; model not stored");
    }
  }
  Statement split(*db_,
                  "INSERT INTO model_demos (model_id, part, pos, demo_id) VALUES (?, ?, ?, ?)");
  const std::vector<std::int64_t>* parts[3] = {&m.train_demo_ids, &m.val_demo_ids,
                                               &m.test_demo_ids};
  for (int p = 0; p < 3; ++p) {
    for (std::size_t i = 0; i < parts[p]->size(); ++i) {
      split.Reset();
      split.AddAll(id, kSplitParts[p], static_cast<std::int64_t>(i), (*parts[p])[i]).Run();
    }
  }
  tx.Commit();
  return id;
}

ModelRecord Store::GetModel(std::int64_t id) const {
  Statement st(*db_, Select(kModelColumns, "WHERE id = ?"));
  st.Add(id);
  if (!st.Step()) db_->Fail("no model " + std::to_string(id));
  ModelRow row = ReadModel(*db_, st);
  Statement blob(*db_, "SELECT weights FROM models WHERE id = ?");
  blob.Add(id);
  blob.Step();
  const auto bytes = blob.Blob(0);
  const std::string name = "model " + std::to_string(id) + ": ";
  if (row.weight_count < 0 ||
      bytes.size() != static_cast<std::size_t>(row.weight_count) * sizeof(float)) {
    db_->Fail(name + "weights blob is " + std::to_string(bytes.size()) + " bytes, expected " +
              std::to_string(row.weight_count) + " float32");
  }
  if (Checksum(bytes) != row.weight_checksum) db_->Fail(name + "weights checksum mismatch");
  row.model.weights.resize(static_cast<std::size_t>(row.weight_count));
  if (!bytes.empty()) std::memcpy(row.model.weights.data(), bytes.data(), bytes.size());
  LoadSplit(*db_, row.model);
  return row.model;
}

std::vector<ModelRecord> Store::ListModels() const {
  Statement st(*db_, Select(kModelColumns, "ORDER BY id"));
  std::vector<ModelRecord> out;
  while (st.Step()) out.push_back(ReadModel(*db_, st).model);
  for (ModelRecord& m : out) LoadSplit(*db_, m);
  return out;
}

std::unique_ptr<TrialWriter> Store::BeginTrial(const TrialInfo& info, FlushPolicy flush) {
  Transaction tx(*db_);
  Statement st(*db_,
               "INSERT INTO trials (model_id, experiment_id, placement, offset, driver,"
               " started_ms, ended_ms, outcome, reason, scorer, seed, fault, notes, writer_pid,"
               " bench, clock) VALUES (?, ?, ?, ?, ?, ?, ?, 'running', ?, ?, ?, ?, ?, ?, ?, ?)");
  st.AddAll(info.model_id, info.experiment_id, info.placement, info.offset, info.driver,
            info.started_ms, info.ended_ms, ToString(info.reason), info.scorer, info.seed,
            info.fault, info.notes, static_cast<std::int64_t>(getpid()), OptionalText(info.bench),
            OptionalText(info.clock));
  st.Run();
  const std::int64_t id = db_->LastInsertId();
  InsertClosures(*db_, id, info.closures);
  tx.Commit();
  return std::unique_ptr<TrialWriter>(new TrialWriter(*db_, id, flush));
}

TrialInfo Store::GetTrial(std::int64_t id) const {
  Statement st(*db_, Select(kTrialColumns, "WHERE t.id = ?"));
  st.Add(id);
  if (!st.Step()) db_->Fail("no trial " + std::to_string(id));
  TrialInfo t = ReadTrial(*db_, st);
  t.closures = LoadClosures(*db_, t.id);
  return t;
}

std::vector<TrialInfo> Store::ListTrials(std::optional<std::int64_t> experiment_id) const {
  Statement st(*db_,
               Select(kTrialColumns, "WHERE ?1 IS NULL OR t.experiment_id = ?1 ORDER BY t.id"));
  st.Add(experiment_id);
  std::vector<TrialInfo> out;
  while (st.Step()) out.push_back(ReadTrial(*db_, st));
  for (TrialInfo& t : out) t.closures = LoadClosures(*db_, t.id);
  return out;
}

std::vector<TrialStep> Store::LoadTrialSteps(std::int64_t trial_id) const {
  return ReadTrialSteps(*db_, trial_id, true);
}

std::int64_t Store::CreateExperiment(const ExperimentRecord& e,
                                     const std::vector<ExperimentCell>& cells) {
  Transaction tx(*db_);
  Statement st(*db_,
               "INSERT INTO experiments (name, config_json, status, created_ms, finished_ms, notes)"
               " VALUES (?, ?, ?, ?, ?, ?)");
  st.AddAll(e.name, e.config_json, e.status, e.created_ms, e.finished_ms, e.notes).Run();
  const std::int64_t id = db_->LastInsertId();
  AddCells(*db_, id, cells);
  tx.Commit();
  return id;
}

void Store::AddExperimentCells(std::int64_t experiment_id,
                               const std::vector<ExperimentCell>& cells) {
  Transaction tx(*db_);
  GetExperiment(experiment_id);  // "no experiment 12"
  AddCells(*db_, experiment_id, cells);
  tx.Commit();
}

std::vector<ExperimentCell> Store::ListExperimentCells(
    std::optional<std::int64_t> experiment_id) const {
  Statement st(*db_, Select(kCellColumns,
                            "WHERE ?1 IS NULL OR experiment_id = ?1"
                            " ORDER BY experiment_id, cell"));
  st.Add(experiment_id);
  std::vector<ExperimentCell> out;
  while (st.Step()) out.push_back(ReadCell(*db_, st));
  return out;
}

std::unique_ptr<CellClaim> Store::ClaimCell(std::int64_t experiment_id, std::optional<int> number) {
  const std::string host = HostName();
  // IMMEDIATE: the write lock is held from the read that picks the cell to
  // the update that claims it, so no other connection can claim in between
  // (whether a holder is alive is asked of the OS, which SQL cannot do).
  Transaction tx(*db_);
  const std::int64_t now = NowMs();
  std::optional<ExperimentCell> pick;
  for (ExperimentCell& c : ListExperimentCells(experiment_id)) {
    if (number && c.number != *number) continue;
    if (c.status == CellStatus::kPending ||
        (c.status == CellStatus::kClaimed && ClaimStale(c, host, now))) {
      pick = std::move(c);
      break;
    }
  }
  if (!pick) return nullptr;
  // A token per claim: two claims by one process (threads) or a reused pid
  // never pass for each other. Not a seed of anything stored.
  std::random_device rd;
  const std::uint64_t token = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  Statement st(*db_,
               "UPDATE experiment_cells SET status = 'claimed', holder_pid = ?, holder_host = ?,"
               " claim_token = ?, claimed_ms = ?, heartbeat_ms = ? WHERE id = ?");
  pick->status = CellStatus::kClaimed;
  pick->holder_pid = static_cast<std::int64_t>(getpid());
  pick->holder_host = host;
  pick->claimed_ms = pick->heartbeat_ms = now;
  st.AddAll(pick->holder_pid, host, token, now, now, pick->id).Run();
  tx.Commit();
  return std::unique_ptr<CellClaim>(new CellClaim(*db_, std::move(*pick), token));
}

void Store::UpdateExperiment(const ExperimentRecord& e) {
  Statement st(*db_,
               "UPDATE experiments SET name = ?, config_json = ?, status = ?, created_ms = ?,"
               " finished_ms = ?, notes = ? WHERE id = ?");
  st.AddAll(e.name, e.config_json, e.status, e.created_ms, e.finished_ms, e.notes, e.id).Run();
  if (db_->Changes() == 0) db_->Fail("no experiment " + std::to_string(e.id));
}

ExperimentRecord Store::GetExperiment(std::int64_t id) const {
  Statement st(*db_, Select(kExperimentColumns, "WHERE id = ?"));
  st.Add(id);
  if (!st.Step()) db_->Fail("no experiment " + std::to_string(id));
  return ReadExperiment(st);
}

std::vector<ExperimentRecord> Store::ListExperiments() const {
  Statement st(*db_, Select(kExperimentColumns, "ORDER BY id"));
  std::vector<ExperimentRecord> out;
  while (st.Step()) out.push_back(ReadExperiment(st));
  return out;
}

CheckReport Store::Check(const ExperimentRules* rules) const {
  CheckReport r;
  {
    Statement st(*db_, "PRAGMA integrity_check");
    while (st.Step()) {
      const std::string line = st.Text(0);
      if (r.integrity.empty()) r.integrity = line;
      if (line != "ok") r.problems.push_back("integrity: " + line);
    }
  }
  // On a damaged file the census below can hit the damage itself: report
  // what integrity_check found and where reading stopped, never just fail.
  try {
    CheckRecords(r, rules);
  } catch (const StoreError& e) {
    if (e.problem() != StoreProblem::kCorrupt && r.problems.empty()) throw;
    r.problems.push_back(std::string("reading stopped at the damage: ") + e.what());
  }
  r.healthy = r.problems.empty();
  return r;
}

void Store::CheckRecords(CheckReport& r, const ExperimentRules* rules) const {
  for (const std::string& d : SchemaDifferences(*db_)) r.problems.push_back("schema: " + d);
  {
    Statement st(*db_, "PRAGMA foreign_key_check");
    while (st.Step()) {
      ++r.foreign_key_violations;
      r.problems.push_back("foreign key: " + st.Text(0) + " row " + std::to_string(st.Int(1)) +
                           " refers to a missing " + st.Text(2) + " row");
    }
  }
  {
    Statement st(*db_, "SELECT id, weight_count, weight_checksum, weights FROM models");
    while (st.Step()) {
      const auto bytes = st.Blob(3);
      if (bytes.size() != static_cast<std::size_t>(st.Int(1)) * sizeof(float) ||
          Checksum(bytes) != st.Uint64(2)) {
        r.problems.push_back("model " + std::to_string(st.Int(0)) +
                             ": weights blob fails its size or checksum");
      }
    }
  }
  CheckFrames(*db_, r);
  CheckCells(*db_, r);
  // A shard's pool frames are in its main store: no MSE or split to recompute here.
  const Store* frames = GetShardInfo() ? nullptr : this;
  const ProblemFn note = [&r](const std::string& p) { r.problems.push_back(p); };
  std::set<std::int64_t> verified;
  for (const ExperimentRecord& e : ListExperiments()) {
    verified.merge(VerifyExperiment(e, nullptr, rules, frames, note));
  }
  for (const TrialInfo& t : ListTrials()) {
    if (verified.count(t.id) != 0 || t.outcome == TrialOutcome::kRunning) continue;
    std::optional<std::string> why;
    try {
      why = RescoreProblem(t, LoadTrialSteps(t.id));
    } catch (const StoreError&) {
      continue;  // a step's frame that fails its checksum: CheckFrames lists it
    }
    if (why) note("trial " + std::to_string(t.id) + ": " + *why);
  }
  for (ExperimentCell& c : ListExperimentCells()) {
    ++r.cells_by_status[std::string(ToString(c.status))];
    ++r.cells;
    if (c.status != CellStatus::kClaimed) continue;
    if (ClaimStale(c, HostName(), NowMs())) {
      r.stale_claims.push_back(std::move(c));
    } else {
      r.claimed_cells.push_back(std::move(c));
    }
  }
  r.demos = CountRows(*db_, "SELECT count(*) FROM demos");
  r.frames = CountRows(*db_, "SELECT count(*) FROM frames");
  r.models = CountRows(*db_, "SELECT count(*) FROM models");
  r.trials = CountRows(*db_, "SELECT count(*) FROM trials");
  r.experiments = CountRows(*db_, "SELECT count(*) FROM experiments");
  r.demos_by_status = CountBy(*db_, "SELECT status, count(*) FROM demos GROUP BY status");
  r.demos_by_placement = CountBy(*db_, "SELECT placement, count(*) FROM demos GROUP BY placement");
  r.trials_by_outcome = CountBy(*db_, "SELECT outcome, count(*) FROM trials GROUP BY outcome");
  for (DemoInfo& d : ListDemos()) {
    if (d.late_ticks > 0) r.late_demos.push_back(d);
    if (d.status == DemoStatus::kRecording && !WriterAlive(d.writer_pid)) {
      r.interrupted_demos.push_back(d);
    } else if (d.status == DemoStatus::kCutShort) {
      r.cut_short_demos.push_back(d);
    }
    if (d.excluded) r.excluded_demos.push_back(std::move(d));
  }
  for (TrialInfo& t : ListTrials()) {
    if (t.late_ticks.value_or(0) > 0) r.late_trials.push_back(t);
    if (t.outcome == TrialOutcome::kRunning && !WriterAlive(t.writer_pid)) {
      r.interrupted_trials.push_back(std::move(t));
    } else if (t.outcome == TrialOutcome::kAborted || t.outcome == TrialOutcome::kEstopped ||
               t.reason == FailureReason::kFault) {
      r.cut_short_trials.push_back(std::move(t));
    }
  }
}

}  // namespace bc::db
