#include "app/slurm.hpp"

namespace bc::app {

std::string ShellQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string SlurmScript(const SlurmRequest& r) {
  const std::string id = std::to_string(r.experiment_id);
  const std::string name = "bcstation-exp" + id;
  std::string s;
  s += "#!/bin/bash\n";
  s += "# bcstation experiment " + id + " on Slurm: " + std::to_string(r.cells) +
       " cells as one job array, each an\n";
  s += "# `experiment work --cell K` into its own shard, then a merge of the shards into\n";
  s += "# the main store and Table I (docs/cluster.md).\n";
  s += "# Submit it from a node that sees these paths:   bash THIS_SCRIPT\n";
  s += "#SBATCH --job-name=" + name + "\n";
  s += "#SBATCH --cpus-per-task=" + std::to_string(r.cpus) + "\n";
  s += "#SBATCH --time=" + r.time + "\n";
  if (!r.partition.empty()) s += "#SBATCH --partition=" + r.partition + "\n";
  s += "#SBATCH --output=" + r.shards + "/logs/%x-%A_%a.out\n";
  s += "set -euo pipefail\n";
  s += "BCSTATION=" + ShellQuote(r.binary) + "\n";
  s += "MAIN=" + ShellQuote(r.main_path) + "\n";
  s += "SHARDS=" + ShellQuote(r.shards) + "\n";
  s += "EXPERIMENT=" + id + "\n\n";
  s += "if [[ -z \"${SLURM_JOB_ID:-}\" ]]; then\n";
  s += "  mkdir -p \"$SHARDS/logs\"\n";
  s += "  cells=$(sbatch --parsable --array=1-" + std::to_string(r.cells) + " \"$0\")\n";
  s += "  merge=$(sbatch --parsable --dependency=afterany:\"${cells%%;*}\" --job-name=" + name +
       "-merge --cpus-per-task=1 \\\n";
  s += "          --output=\"$SHARDS/logs/" + name +
       "-merge-%j.out\" --export=ALL,BC_STAGE=merge "
       "\"$0\")\n";
  s += "  echo \"experiment $EXPERIMENT: cells are job ${cells%%;*}, the merge is job "
       "${merge%%;*}\"\n";
  s += "  exit 0\n";
  s += "fi\n\n";
  s += "if [[ \"${BC_STAGE:-}\" == merge ]]; then\n";
  s += "  shopt -s nullglob\n";
  s += "  shards=(\"$SHARDS\"/cell-*.db)\n";
  s += "  if (( ${#shards[@]} == 0 )); then echo \"no shards in $SHARDS\" >&2; exit 1; fi\n";
  s += "  \"$BCSTATION\" db merge \"${shards[@]}\" --into \"$MAIN\"\n";
  s += "  exec \"$BCSTATION\" report --db \"$MAIN\" --experiment \"$EXPERIMENT\" --table table1\n";
  s += "fi\n\n";
  s += "exec \"$BCSTATION\" experiment work --db \"$MAIN\" --experiment \"$EXPERIMENT\" --quiet "
       "\\\n";
  s += "  --cell \"$SLURM_ARRAY_TASK_ID\" --shard \"$SHARDS/cell-$SLURM_ARRAY_TASK_ID.db\"\n";
  return s;
}

}  // namespace bc::app
