#pragma once
// What `db check` found: health of the file and a census of its records.
#include <map>
#include <string>
#include <vector>

#include "db/experiment_cell.hpp"
#include "engine/records.hpp"

namespace bc::db {

/// Result of Store::Check(). `healthy` is false exactly when `problems` is
/// non-empty: a failed integrity_check or foreign_key_check, a model whose
/// weights blob fails its size or checksum, a frame (demo or trial step)
/// whose checksum does not match, or a cell and its model that disagree.
/// Cut-short, interrupted and late records, claimed and stale cells and
/// frames without a checksum are listed but keep the store healthy: keeping them,
/// marked, is the design (DESIGN.md "Nothing is deleted by a crash").
struct CheckReport {
  bool healthy = true;
  std::vector<std::string> problems;
  std::string integrity;  ///< integrity_check's answer, "ok" when sound
  int foreign_key_violations = 0;

  int demos = 0, frames = 0, models = 0, trials = 0, experiments = 0;
  std::map<std::string, int> demos_by_status;     ///< "complete" -> n ...
  std::map<std::string, int> demos_by_placement;  ///< "left" -> n ...
  std::map<std::string, int> trials_by_outcome;   ///< "success" -> n ...

  /// status recording, but the writer process is gone (killed mid-demo).
  std::vector<DemoInfo> interrupted_demos;
  /// status cut_short: ended early by a driver fault (`fault` says why).
  std::vector<DemoInfo> cut_short_demos;
  /// outcome running, but the writer process is gone.
  std::vector<TrialInfo> interrupted_trials;
  /// aborted, e-stopped, or a failure with reason fault.
  std::vector<TrialInfo> cut_short_trials;
  /// Excluded by the operator, with why (kept; no new training, pool or
  /// export takes them).
  std::vector<DemoInfo> excluded_demos;
  /// Demos and trials whose loop ran late (late_ticks > 0, with the worst
  /// tick when measured): the record is kept and sound, but its timing is
  /// not what the 10 Hz loop asked. Listed, not problems.
  std::vector<DemoInfo> late_demos;
  std::vector<TrialInfo> late_trials;

  /// Frames (demo and trial-step) stored under schema 1, without a checksum:
  /// not verified.
  int unverified_frames = 0;
  int cells = 0;
  std::map<std::string, int> cells_by_status;  ///< "pending" -> n ...
  /// Claimed by a holder that still counts as alive.
  std::vector<ExperimentCell> claimed_cells;
  /// Claimed, but the holder is gone (ClaimStale): the next run takes it over.
  std::vector<ExperimentCell> stale_claims;
};

}  // namespace bc::db
