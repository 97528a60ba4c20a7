#include "db/group_commit.hpp"

namespace bc::db {

GroupCommit::~GroupCommit() {
  try {
    Flush();
  } catch (const StoreError&) {
    // Rolled back by SQLite when the connection closes; nothing to unwind.
  }
}

void GroupCommit::BeforeRow() {
  if (policy_ == FlushPolicy::kEveryFrame) return;
  if (!open_) {
    db_.Exec("BEGIN IMMEDIATE");
    open_ = true;
  }
  // A savepoint per row lets a failed row (e.g. a duplicate index) be undone
  // without losing the group it belongs to.
  db_.Exec("SAVEPOINT bc_row");
}

void GroupCommit::AfterRow() {
  if (!open_) return;
  db_.Exec("RELEASE bc_row");
  if (++pending_ >= kGroupCommitFrames) Flush();
}

void GroupCommit::AbortRow() noexcept {
  if (!open_) return;
  try {
    db_.Exec("ROLLBACK TO bc_row; RELEASE bc_row");
  } catch (const StoreError&) {
    // SQLite already rolled the whole group back (e.g. disk full).
    open_ = false;
    pending_ = 0;
  }
}

void GroupCommit::Flush() {
  if (!open_) return;
  open_ = false;
  pending_ = 0;
  db_.Exec("COMMIT");
}

}  // namespace bc::db
