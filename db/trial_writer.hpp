#pragma once
// Incremental, crash-safe recording of one trial (made by Store::BeginTrial).
#include <cstdint>
#include <optional>
#include <unordered_set>

#include "db/group_commit.hpp"
#include "db/sqlite.hpp"
#include "engine/sinks.hpp"

namespace bc::db {

/// Appends steps to a trial row created with outcome `running`. Same flush
/// policies as DemoWriter: by default one commit per step, no fsync (WAL,
/// NORMAL), every step survives a killed process; kBatched for bulk runs.
///
/// Not thread-safe; must not outlive the Store that made it. Destroyed
/// without Finish, the trial is marked aborted (not counted in k/n) with the fault
/// "trial ended without Finish".
///
/// Store faults (store_fault()) end the trial as for DemoWriter: later steps
/// are refused, and Finish (or the destructor) marks it aborted (not
/// scored) with "store write failed: <why>", or removes it when none of its
/// steps was committed.
class TrialWriter : public bc::TrialSink {
 public:
  ~TrialWriter() override;
  TrialWriter(const TrialWriter&) = delete;
  TrialWriter& operator=(const TrialWriter&) = delete;

  /// The new trial's id.
  std::int64_t id() const { return id_; }
  /// Commits pending rows now (a no-op with FlushPolicy::kEveryFrame).
  /// Throws StoreError.
  void Flush() { commits_.Flush(); }
  /// Stores one step (joints, command, optional truth and frame) and commits.
  Status AppendStep(const TrialStep& step) override;
  /// Ends the trial: takes ended_ms, outcome (not running), reason, scorer,
  /// closures, fault and notes from `final_info`, in one transaction. Once.
  Status Finish(const TrialInfo& final_info) override;
  /// The first store fault this writer met (see the class comment).
  const std::optional<StoreError>& store_fault() const { return commits_.store_fault(); }

 private:
  friend class Store;
  TrialWriter(Connection& db, std::int64_t id, FlushPolicy policy);
  void EndAfterStoreFault() noexcept;  ///< records the store fault once, or removes

  Connection& db_;
  std::int64_t id_;
  Statement insert_;
  GroupCommit commits_;  // after insert_: pending rows commit before it finalises
  bool finished_ = false;
  bool batched_ = false;
  std::unordered_set<int> batched_indices_;  // kBatched: indices appended so far
};

}  // namespace bc::db
