#pragma once
// When a recording writer commits: after every frame, or in groups.
#include <functional>
#include <optional>
#include <vector>

#include "db/sqlite.hpp"
#include "engine/status.hpp"

namespace bc::db {

/// How a DemoWriter / TrialWriter commits what it appends.
enum class FlushPolicy {
  /// Commit each frame/step (the default, for recording at 10 Hz): a killed
  /// process keeps every frame appended before the kill.
  kEveryFrame,
  /// Keep rows in memory and write every kGroupCommitFrames of them in one
  /// short transaction, and on Flush, Finish and when the writer is
  /// destroyed (bulk import, simulated collection as fast as the CPU
  /// allows). The write lock is held only while a group is written, never
  /// while the loop computes the next frame, so concurrent writers (other
  /// collects, imports, trials) get the lock between groups. A killed
  /// process loses at most the frames since the last commit.
  kBatched,
};

inline constexpr int kGroupCommitFrames = 64;

/// The commit bookkeeping both writers share. Not thread-safe.
class GroupCommit {
 public:
  GroupCommit(Connection& db, FlushPolicy policy) : db_(db), policy_(policy) {}
  ~GroupCommit();  ///< commits pending rows; errors are swallowed (noexcept)
  GroupCommit(const GroupCommit&) = delete;
  GroupCommit& operator=(const GroupCommit&) = delete;

  /// Writes one row with `write()` under the policy: now (kEveryFrame), or
  /// kept and run with its group (kBatched; `write` must then own copies of
  /// what it binds, and keeping it allocates). A StoreError becomes a fault
  /// Status with StatusCode::kStore (the loops take values, not exceptions)
  /// and undoes only the refused row. After a store fault (store_fault())
  /// every further row is refused without touching the store.
  template <typename Write>
  Status Row(Write&& write) {
    if (fault_) return Status::Fault(StatusCode::kStore, fault_->what());
    try {
      if (policy_ == FlushPolicy::kEveryFrame) {
        write();
      } else {
        pending_.emplace_back(std::forward<Write>(write));
        if (static_cast<int>(pending_.size()) >= kGroupCommitFrames) Flush();
      }
    } catch (const StoreError& e) {
      Note(e);
      return Status::Fault(StatusCode::kStore, e.what());
    }
    return Status::Ok();
  }
  /// Writes and commits pending rows now. A store fault rolls the whole
  /// group back; a refused row (e.g. a constraint) is undone alone and
  /// thrown after the rest commit. Throws StoreError.
  void Flush();
  /// Records `e` as the writer's store fault when it is one (full, damaged,
  /// read-only, locked, I/O): the first one wins.
  void Note(const StoreError& e);
  /// The first store fault met, if any: the writer must stop.
  const std::optional<StoreError>& store_fault() const { return fault_; }
  /// The writer's last word after a store fault (marking its record cut
  /// short, or removing an empty one): runs `write`, and when the store
  /// refuses it, checkpoints and tries once more. A full WAL is the usual
  /// cause: once a checkpoint has copied all of it into the database, the
  /// next write starts the WAL again from its beginning instead of growing
  /// the file. PASSIVE never waits on readers. Never throws; false when
  /// both attempts failed.
  template <typename Write>
  bool LastWord(Write&& write) noexcept {
    for (int attempt = 0; attempt < 2; ++attempt) {
      try {
        if (attempt > 0) db_.Exec("PRAGMA wal_checkpoint(PASSIVE)");
        write();
        return true;
      } catch (const StoreError&) {
      }
    }
    return false;
  }

 private:
  Connection& db_;
  FlushPolicy policy_;
  std::vector<std::function<void()>> pending_;
  std::optional<StoreError> fault_;
};

}  // namespace bc::db
