#pragma once
// Shards: a cluster worker's own store (`experiment work --shard F.db`).
//
// SQLite on a shared file system must not take concurrent writers, so a
// worker never writes the main store. Its shard starts as a copy of one
// experiment's rows of the main store: the experiment, its cells (pending),
// the benches and the pool's demo rows without their frames (the frames stay
// in the main store, which the worker reads). The worker stores the models
// and trials of the cells it finishes there, under the shard's own cell
// claims. Store::MergeShards folds the finished cells back into the main
// store, with new model and trial ids and the cell's provenance.
#include <cstdint>
#include <string>
#include <vector>

namespace bc::db {

/// The one row of a shard's shard_info table.
struct ShardInfo {
  std::string uuid;  ///< the shard's own, random
  std::int64_t experiment_id = 0;
  std::string main_path;  ///< the main store, as the worker named it
  std::string host;       ///< where the shard was made
  std::int64_t pid = 0;
  std::int64_t created_ms = 0;
};

/// What one shard brought to a merge, as cell numbers.
struct ShardMerge {
  std::string shard;  ///< its path
  std::string uuid;
  std::int64_t experiment_id = 0;
  std::vector<int> merged;      ///< copied in now: model, split, trials, steps, closures
  std::vector<int> already;     ///< merged from this shard before: nothing changed
  std::vector<int> elsewhere;   ///< done or held in the main store by other work: left out
  std::vector<int> unfinished;  ///< started in the shard, not done: left for a worker
  int models = 0, trials = 0;   ///< copied in now
};

}  // namespace bc::db
