#include "db/cell_claim.hpp"

#include <utility>

#include "db/rows.hpp"

namespace bc::db {

CellClaim::CellClaim(Connection& db, ExperimentCell cell, std::uint64_t token)
    : db_(db), cell_(std::move(cell)), token_(token), renewed_ms_(cell_.heartbeat_ms) {}

CellClaim::~CellClaim() {
  if (finished_) return;
  try {
    Statement st(db_,
                 "UPDATE experiment_cells SET status = 'pending', heartbeat_ms = ?"
                 " WHERE id = ? AND status = 'claimed' AND claim_token = ?");
    st.AddAll(NowMs(), cell_.id, token_).Run();
  } catch (const StoreError&) {
    // The claim stays; the next run takes it over once this process is gone.
  }
}

bool CellClaim::Renew(bool force) {
  const std::int64_t now = NowMs();
  if (!force && now - renewed_ms_ < kClaimHeartbeatMs) return true;
  Statement st(db_,
               "UPDATE experiment_cells SET heartbeat_ms = ?"
               " WHERE id = ? AND status = 'claimed' AND claim_token = ?");
  st.AddAll(now, cell_.id, token_).Run();
  if (db_.Changes() == 0) return false;
  renewed_ms_ = now;
  cell_.heartbeat_ms = now;
  return true;
}

bool CellClaim::Finish() {
  if (finished_) db_.Fail("cell " + std::to_string(cell_.number) + " already finished");
  Statement st(db_,
               "UPDATE experiment_cells SET status = 'done', heartbeat_ms = ?"
               " WHERE id = ? AND status = 'claimed' AND claim_token = ? AND model_id IS NOT NULL");
  st.AddAll(NowMs(), cell_.id, token_).Run();
  if (db_.Changes() == 0) return false;
  finished_ = true;
  cell_.status = CellStatus::kDone;
  return true;
}

}  // namespace bc::db
