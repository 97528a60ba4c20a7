#pragma once
// The station's SQLite store: typed read/write of engine records
// (DESIGN.md "Records"). The only SQL in the tree lives behind this API.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "db/check_report.hpp"
#include "db/demo_writer.hpp"
#include "db/sqlite.hpp"
#include "db/store_error.hpp"
#include "db/trial_writer.hpp"
#include "engine/records.hpp"

namespace bc::db {

/// One connection to one store file. Not thread-safe: one Store per thread
/// (the console trains on its own Store). Non-copyable, movable; writers it
/// hands out must not outlive it. Every failure throws StoreError
/// "<file>: <problem>". Times are stored as given (Unix ms, t_ms).
class Store {
 public:
  /// Opens `path`, creating and migrating it as needed. Refuses (file left
  /// unchanged) a non-SQLite file, another application's database and a
  /// schema newer than kSchemaVersion.
  explicit Store(const std::string& path);
  /// For read-mostly commands: a missing file is StoreError
  /// "<file>: no such store" and is never created.
  static Store OpenExisting(const std::string& path);

  Store(Store&&) noexcept = default;
  Store& operator=(Store&&) noexcept = default;
  ~Store() = default;

  const std::string& path() const { return path_; }

  // Demos. frame_count is the number of frames stored.
  /// Inserts `info` with status recording and writer_pid = getpid(); the
  /// writer appends its frames, committing as `flush` says.
  std::unique_ptr<DemoWriter> BeginDemo(const DemoInfo& info,
                                        FlushPolicy flush = FlushPolicy::kEveryFrame);
  std::vector<DemoInfo> ListDemos() const;                          ///< by id
  DemoInfo GetDemo(std::int64_t id) const;                          ///< "no demo 12"
  std::vector<FrameRecord> LoadFrames(std::int64_t demo_id) const;  ///< by index
  void SetDemoStatus(std::int64_t id, DemoStatus s);

  // Models. Weights are float32 in host (little-endian) order with their
  // element count and an FNV-1a checksum.
  std::int64_t InsertModel(const ModelRecord& m);  ///< returns the new id
  /// With weights; a blob whose size or checksum is wrong is StoreError.
  ModelRecord GetModel(std::int64_t id) const;
  std::vector<ModelRecord> ListModels() const;  ///< by id, weights left empty

  // Trials. step_count is the number of steps stored.
  /// Inserts `info` (with its closures, if any) as outcome running and
  /// writer_pid = getpid(); the writer commits as `flush` says.
  std::unique_ptr<TrialWriter> BeginTrial(const TrialInfo& info,
                                          FlushPolicy flush = FlushPolicy::kEveryFrame);
  TrialInfo GetTrial(std::int64_t id) const;  ///< "no trial 12"
  /// By id; only those of `experiment_id` when given.
  std::vector<TrialInfo> ListTrials(std::optional<std::int64_t> experiment_id = {}) const;
  std::vector<TrialStep> LoadTrialSteps(std::int64_t trial_id) const;  ///< by index

  // Experiments.
  std::int64_t CreateExperiment(const ExperimentRecord& e);  ///< returns the new id
  void UpdateExperiment(const ExperimentRecord& e);          ///< all fields, by e.id
  ExperimentRecord GetExperiment(std::int64_t id) const;     ///< "no experiment 12"
  std::vector<ExperimentRecord> ListExperiments() const;     ///< by id

  /// integrity_check, foreign_key_check, weight blobs, census, and the demos
  /// and trials cut short (see CheckReport). Reads only.
  CheckReport Check() const;

 private:
  Store(const std::string& path, bool create);

  std::string path_;
  std::unique_ptr<Connection> db_;
};

/// True when `pid` names a live process (kill(pid, 0) does not fail with
/// ESRCH). A `recording` demo or `running` trial whose writer is not alive
/// was interrupted.
bool WriterAlive(std::int64_t pid);

}  // namespace bc::db
