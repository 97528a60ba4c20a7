#pragma once
// The sbatch script of `experiment slurm` (docs/cluster.md): one array task
// per cell, each an `experiment work --cell K` into its own shard, and a
// merge job that waits for the whole array (afterany, so one failed cell
// does not hold back the others) and then prints Table I.
#include <cstdint>
#include <optional>
#include <string>

#include "engine/shell_text.hpp"

namespace bc::app {

struct SlurmRequest {
  std::string binary;     ///< absolute path of bcstation as the nodes see it
  std::string main_path;  ///< absolute path of the main store
  std::string shards;     ///< absolute folder of the shards and logs
  std::int64_t experiment_id = 0;
  int cells = 0;
  std::string partition;  ///< empty: the cluster's default
  std::string time = "02:00:00";
  int cpus = 2;  ///< per task: the trainer's threads
};

/// The script's text. Run as `bash SCRIPT` (or as a plain `sbatch SCRIPT`
/// job) it submits itself twice (the array, then the merge); as an array
/// task or the merge job it is that stage's body. Paths are single-quoted
/// for the shell and never written on an #SBATCH line; a path that cannot
/// be written safely (ScriptUnsafe) throws std::invalid_argument.
std::string SlurmScript(const SlurmRequest& r);

/// Why `text` cannot go into the script ("a newline", "a control
/// character"), or nothing when it can: any other byte is safe inside a
/// single-quoted word.
std::optional<std::string> ScriptUnsafe(const std::string& text);

}  // namespace bc::app
