#include "app/sweep/slurm.hpp"

#include <stdexcept>

namespace bc::app {
namespace {

/// `text` with sbatch's filename-pattern character escaped (`%` as `%%`), so
/// that a folder holding a `%` is a folder, not a replacement symbol.
std::string SbatchFilename(const std::string& text) {
  std::string out;
  for (char c : text) {
    out += c;
    if (c == '%') out += '%';
  }
  return out;
}

}  // namespace

std::optional<std::string> ScriptUnsafe(const std::string& text) {
  for (unsigned char c : text) {
    if (c == '\n') return "a newline";
    if (c < 0x20 || c == 0x7f) return "a control character";
  }
  return std::nullopt;
}

std::string SlurmScript(const SlurmRequest& r) {
  for (const auto& [what, value] : {std::pair<const char*, const std::string&>{"binary", r.binary},
                                    {"main store", r.main_path},
                                    {"shards folder", r.shards}}) {
    if (const auto bad = ScriptUnsafe(value)) {
      throw std::invalid_argument(std::string("the ") + what + "'s path holds " + *bad);
    }
  }
  const std::string id = std::to_string(r.experiment_id);
  const std::string cells = std::to_string(r.cells);
  const std::string name = "bcstation-exp" + id;
  // Only values the station made or checked go on #SBATCH lines (ids,
  // numbers, the --time and --partition patterns): sbatch parses those lines
  // itself, outside the shell's quoting. Every path is a single-quoted word.
  std::string s;
  s += "#!/bin/bash\n";
  s +=
      "# bcstation experiment " + id + " on Slurm: " + cells + " cells as one job array, each an\n";
  s += "# `experiment work --cell K` into its own shard, then a merge of the shards into\n";
  s += "# the main store and Table I (docs/cluster.md).\n";
  s += "# Submit it from a node that sees these paths:   bash THIS_SCRIPT\n";
  s += "# (`sbatch THIS_SCRIPT` works too: that job submits the array and the merge.)\n";
  s += "#SBATCH --job-name=" + name + "\n";
  s += "#SBATCH --cpus-per-task=" + std::to_string(r.cpus) + "\n";
  s += "#SBATCH --time=" + r.time + "\n";
  if (!r.partition.empty()) s += "#SBATCH --partition=" + r.partition + "\n";
  s += "set -euo pipefail\n";
  s += "BCSTATION=" + ShellQuote(r.binary) + "\n";
  s += "MAIN=" + ShellQuote(r.main_path) + "\n";
  s += "SHARDS=" + ShellQuote(r.shards) + "\n";
  s += "LOGS=" + ShellQuote(SbatchFilename(r.shards + "/logs")) + "  # as an sbatch filename\n";
  s += "EXPERIMENT=" + id + "\n\n";
  // Which stage: the merge job, an array task, or the submitter (`bash
  // FILE`, or `sbatch FILE`, whose job then submits the two from inside).
  s += "if [[ \"${BC_STAGE:-}\" != merge && -z \"${SLURM_ARRAY_TASK_ID:-}\" ]]; then\n";
  s += "  if ! command -v sbatch >/dev/null; then\n";
  s += "    echo \"sbatch is not on PATH here: run 'bash $0' on a node that submits Slurm "
       "jobs\" >&2\n";
  s += "    exit 2\n";
  s += "  fi\n";
  s += "  self=$0\n";
  s += "  [[ $self == /* ]] || self=./$self\n";
  s += "  mkdir -p -- \"$SHARDS/logs\"\n";
  s += "  cells=$(sbatch --parsable --array=1-" + cells +
       " --output=\"$LOGS/%x-%A_%a.out\" \"$self\")\n";
  s += "  merge=$(sbatch --parsable --dependency=afterany:\"${cells%%;*}\" --job-name=" + name +
       "-merge --cpus-per-task=1 \\\n";
  s += "          --output=\"$LOGS/" + name +
       "-merge-%j.out\" --export=ALL,BC_STAGE=merge \"$self\")\n";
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
