#pragma once
// When a recording writer commits: after every frame, or in groups.
#include "db/sqlite.hpp"
#include "engine/status.hpp"

namespace bc::db {

/// How a DemoWriter / TrialWriter commits what it appends.
enum class FlushPolicy {
  /// Commit each frame/step (the default, for recording at 10 Hz): a killed
  /// process keeps every frame appended before the kill.
  kEveryFrame,
  /// Commit every kGroupCommitFrames frames, on Flush, Finish and when the
  /// writer is destroyed (bulk import, simulated collection as fast as the
  /// CPU allows). A killed process loses at most the frames since the last
  /// commit. While frames are pending the Store's connection is inside the
  /// writer's transaction: other writes through the same Store join it.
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

  /// Writes one row with `write()` under the policy. A StoreError becomes a
  /// fault Status (the loops take values, not exceptions) and undoes only
  /// this row; committed and pending rows stay.
  template <typename Write>
  Status Row(Write&& write) {
    try {
      BeforeRow();
      write();
      AfterRow();
    } catch (const StoreError& e) {
      AbortRow();
      return Status::Fault(e.what());
    }
    return Status::Ok();
  }
  /// Commits pending rows now. Throws StoreError.
  void Flush();

 private:
  void BeforeRow();          ///< opens the group transaction and a row savepoint when batched
  void AfterRow();           ///< releases the row; commits when the group is full
  void AbortRow() noexcept;  ///< rolls back to before the row
  Connection& db_;
  FlushPolicy policy_;
  int pending_ = 0;
  bool open_ = false;
};

}  // namespace bc::db
