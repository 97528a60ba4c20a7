#include "db/group_commit.hpp"

namespace bc::db {

GroupCommit::~GroupCommit() {
  try {
    Flush();
  } catch (const StoreError&) {
    // Rolled back; the writer's destructor records what happened.
  }
}

void GroupCommit::Note(const StoreError& e) {
  if (!fault_ && e.IsStoreFault()) fault_ = e;
}

void GroupCommit::Flush() {
  if (pending_.empty()) return;
  std::vector<std::function<void()>> rows;
  rows.swap(pending_);
  try {
    if (fault_) throw *fault_;
    std::optional<StoreError> refused;
    Transaction tx(db_);  // BEGIN IMMEDIATE: waits for the lock, then writes at once
    for (const auto& row : rows) {
      // A savepoint per row lets a refused row be undone without losing the
      // group it belongs to.
      db_.Exec("SAVEPOINT bc_row");
      try {
        row();
        db_.Exec("RELEASE bc_row");
      } catch (const StoreError& e) {
        if (e.IsStoreFault()) throw;  // the transaction rolls the group back
        db_.Exec("ROLLBACK TO bc_row; RELEASE bc_row");
        if (!refused) refused = e;
      }
    }
    tx.Commit();
    if (refused) throw *refused;
  } catch (const StoreError& e) {
    Note(e);
    throw;
  }
}

}  // namespace bc::db
