#pragma once
// A cluster worker of one experiment (`experiment work`, docs/cluster.md).
//
// SQLite on a shared file system must not take concurrent writers, so a
// worker opens the main store read-only (the experiment, its cells and the
// pool's frames) and writes only its own shard store (db/shard.hpp). Workers
// share the cells through a claims folder beside the main store: a cell is
// claimed by making its sub-folder with mkdir(2), which is atomic on local
// and network file systems alike, renewed by a heartbeat, marked done once
// its shard holds the cell, and taken over when its holder is gone (the
// heartbeat older than db::kClaimStaleMs, or a dead process on this host).
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/sweep/experiment.hpp"
#include "db/shard.hpp"

namespace bc::app {

class FolderClaim;

/// The claims of one experiment's cells, shared by its workers.
class ClaimFolder {
 public:
  /// Creates the folder when missing (StoreError-free: CliError naming it).
  explicit ClaimFolder(std::filesystem::path dir);
  const std::filesystem::path& dir() const { return dir_; }

  /// The default: `<main store>-claims/experiment-<id>` beside the store.
  static std::filesystem::path DefaultFor(const std::string& main_path, std::int64_t id);

  /// Claims cell `number` for a worker writing `shard`: null when it is done
  /// or held by a holder not gone.
  std::unique_ptr<FolderClaim> Claim(int number, const std::string& shard);
  /// True once a worker's shard holds the cell done.
  bool Done(int number) const;
  /// "pid 12 on node3, heartbeat 4 s ago" for a held cell; empty if not held.
  std::string Holder(int number) const;

 private:
  /// `cell-K`, the claim's sub-folder; with a suffix its markers (".done", ".taken-TOKEN").
  std::filesystem::path CellDir(int number, const std::string& suffix = "") const;
  std::filesystem::path dir_;
};

/// One worker's hold on one cell. Released (the sub-folder removed) when
/// destroyed before MarkDone, so the next worker takes the cell at once; a
/// killed worker leaves it to be taken over.
class FolderClaim {
 public:
  ~FolderClaim();
  FolderClaim(const FolderClaim&) = delete;
  FolderClaim& operator=(const FolderClaim&) = delete;

  int number() const { return number_; }
  /// Renews the heartbeat when due (every db::kClaimHeartbeatMs; now with
  /// `force`). False when another worker took the cell over.
  bool Renew(bool force = false);
  /// Records that `shard` holds the cell done; the claim ends.
  void MarkDone();

 private:
  friend class ClaimFolder;
  FolderClaim(std::filesystem::path dir, std::filesystem::path done, int number, std::string token,
              std::string shard);
  bool StillMine() const;
  void WriteHolder();

  std::filesystem::path dir_;   // the cell's sub-folder
  std::filesystem::path done_;  // its done marker
  int number_;
  std::string token_, shard_;
  std::int64_t claimed_ms_, renewed_ms_;
  bool ended_ = false;
};

struct WorkRequest {
  std::string main_path;  ///< the main store, read-only
  std::int64_t experiment_id = 0;
  std::string shard_path;        ///< this worker's store, created when missing
  std::optional<int> cell;       ///< only this cell; else every one left, in order
  std::filesystem::path claims;  ///< empty: ClaimFolder::DefaultFor
};

struct WorkOutcome {
  std::vector<int> done;      ///< cells this call finished into its shard
  std::vector<int> held;      ///< cells other workers still held when this call ended
  bool stopped = false;       ///< ended by `stop`
  bool nothing_left = false;  ///< every cell was done before this call took one
  int models_trained = 0, trials_run = 0;
  int cells = 0;  ///< of the experiment
  double seconds = 0.0;
};

/// Makes the shard at `path` for experiment `info.experiment_id` of `main`
/// from the pool `pool`, whole or not at all: it is filled under a temporary
/// name beside `path` and published with link(2), which is atomic on local
/// and network file systems and never replaces a file. So a second worker or
/// a merge never meets a half-made shard under its name. False when another
/// worker published `path` first (its shard is kept, this one dropped).
/// `before_publish` runs once the shard is filled, before it is published.
bool MakeShard(const db::Store& main, const std::string& path, const db::ShardInfo& info,
               const std::vector<std::int64_t>& pool,
               const std::function<void()>& before_publish = {});

/// Works on the experiment's cells into the shard until none is left to take
/// (or the one `cell`). Throws CliError for a bad request (a missing
/// experiment, a cell out of range, a shard of another experiment, the main
/// store as shard) before writing anything, and when the asked cell is held
/// by a live worker.
WorkOutcome RunWork(const WorkRequest& request, const ExperimentProgressFn& progress,
                    const std::atomic<bool>* stop = nullptr);

}  // namespace bc::app
