#pragma once
// A run's hold on one experiment cell (made by Store::ClaimCell).
#include <cstdint>

#include "db/experiment_cell.hpp"
#include "db/sqlite.hpp"

namespace bc::db {

/// Holds one cell of an experiment: while held, no other run takes the cell
/// (unless the holder is judged gone, see ClaimStale). Every update is
/// guarded by the claim's token, so a claim that was taken over can no longer
/// change the cell, and the cell's model is stored through
/// Store::InsertModel(model, &claim) only while the claim is held.
///
/// Not thread-safe; must not outlive the Store that made it. Destroyed
/// without Finish (stopped, unwound by an exception), the claim is released:
/// the cell goes back to pending, keeping a model already stored, and the
/// next run takes it. A killed process leaves the claim, which the next run
/// takes over once the holder is judged gone.
class CellClaim {
 public:
  ~CellClaim();
  CellClaim(const CellClaim&) = delete;
  CellClaim& operator=(const CellClaim&) = delete;

  /// The cell as claimed (status claimed, this process as holder).
  const ExperimentCell& cell() const { return cell_; }
  std::uint64_t token() const { return token_; }

  /// Renews the heartbeat when kClaimHeartbeatMs has passed since the last
  /// renewal (always with `force`). False when the claim was taken over by
  /// another run: stop working on the cell. Throws StoreError.
  bool Renew(bool force = false);
  /// Marks the cell done; needs its model stored. False when the claim was
  /// taken over. Throws StoreError. Once only.
  bool Finish();

 private:
  friend class Store;
  CellClaim(Connection& db, ExperimentCell cell, std::uint64_t token);

  Connection& db_;
  ExperimentCell cell_;
  std::uint64_t token_;
  std::int64_t renewed_ms_;
  bool finished_ = false;
};

}  // namespace bc::db
