// A sweep out on a cluster (docs/cluster.md): `experiment work` (one worker
// into its own shard), `experiment slurm` (the sbatch job array and its
// merge) and `db merge` (shards folded into the main store).
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <regex>
#include <set>
#include <utility>

#include "app/cli/cli.hpp"
#include "app/cli/flags.hpp"
#include "app/common/error.hpp"
#include "app/common/interrupt.hpp"
#include "app/common/output_file.hpp"
#include "app/sweep/progress.hpp"
#include "app/sweep/rules.hpp"
#include "app/sweep/slurm.hpp"
#include "app/sweep/work.hpp"
#include "db/store.hpp"

namespace bc::app {
namespace fs = std::filesystem;
namespace {

/// "1 model", "2 models".
std::string Count(int n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

/// "cell 3" or "cells 1, 2, 4".
std::string Cells(const std::vector<int>& cells) {
  std::string out;
  for (int c : cells) out += (out.empty() ? "" : ", ") + std::to_string(c);
  return (cells.size() == 1 ? "cell " : "cells ") + out;
}

struct WorkArgs {
  std::string db = kDefaultDb;
  std::int64_t experiment = 0;
  std::string shard, claims;
  std::optional<int> cell;
  bool quiet = false;
};

void RunWorkCommand(const WorkArgs& a) {
  WorkRequest r;
  r.main_path = a.db;
  r.experiment_id = a.experiment;
  r.shard_path = a.shard;
  r.cell = a.cell;
  r.claims = a.claims;
  const std::atomic<bool>& stop = InstallInterruptFlag();
  ProgressLine line(!a.quiet);
  const WorkOutcome out = RunWork(
      r, [&](const ExperimentProgress& p) { ShowExperimentProgress(p, line); }, &stop);
  line.Done();
  const std::string exp = "experiment " + std::to_string(a.experiment);
  if (out.nothing_left) {
    std::printf("%s: %s done already; nothing for this worker\n", exp.c_str(),
                a.cell ? ("cell " + std::to_string(*a.cell) + " is").c_str() : "every cell is");
    return;
  }
  std::printf("%s: %s into %s in %s (%s, %s)\n", exp.c_str(),
              out.done.empty() ? "no cell finished" : (Cells(out.done) + " done").c_str(),
              a.shard.c_str(), Duration(out.seconds).c_str(),
              Count(out.models_trained, "model").c_str(), Count(out.trials_run, "trial").c_str());
  if (!out.held.empty()) {
    std::printf("%s held by other workers\n", Cells(out.held).c_str());
  }
  if (out.stopped) {
    std::printf("interrupted; the same command goes on where this one stopped\n");
    ExitCode() = 130;
    return;
  }
  std::printf("merge with: bcstation db merge SHARDS... --into %s\n", ShellWord(a.db).c_str());
}

struct SlurmArgs {
  std::string db = kDefaultDb;
  std::int64_t experiment = 0;
  std::string partition, time = "02:00:00", shards, output;
  int cpus = 2;
  bool force = false;
};

std::string SelfPath() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw CliError("cannot find this bcstation binary's path (/proc/self/exe)");
  return std::string(buf, static_cast<std::size_t>(n));
}

void RunSlurmCommand(const SlurmArgs& a) {
  // Slurm's own time formats: M, M:S, H:M:S, D-H, D-H:M, D-H:M:S.
  static const std::regex time(R"(\d+(:\d{1,2}){0,2}|\d+-\d{1,2}(:\d{1,2}){0,2})");
  if (!std::regex_match(a.time, time)) {
    throw CliError("--time " + a.time + ": use Slurm's MINUTES, HH:MM:SS or D-HH:MM:SS");
  }
  static const std::regex partition(R"([A-Za-z0-9_.\-]+)");
  if (!a.partition.empty() && !std::regex_match(a.partition, partition)) {
    throw CliError("--partition " + a.partition + ": letters, digits, '_', '.' and '-' only");
  }
  const db::Store store = db::Store::OpenReadOnly(a.db);
  store.GetExperiment(a.experiment);  // "no experiment 12"
  const std::size_t cells = store.ListExperimentCells(a.experiment).size();
  if (cells == 0) {
    throw CliError("experiment " + std::to_string(a.experiment) +
                   " has no cells stored; run bcstation experiment --sim --resume " +
                   std::to_string(a.experiment) + " once to add them");
  }
  const fs::path main = fs::absolute(a.db).lexically_normal();
  SlurmRequest r;
  r.binary = SelfPath();
  r.main_path = main.string();
  r.experiment_id = a.experiment;
  r.cells = static_cast<int>(cells);
  r.partition = a.partition;
  r.time = a.time;
  r.cpus = a.cpus;
  r.shards = a.shards.empty() ? (main.parent_path() / (main.stem().string() + "-exp" +
                                                       std::to_string(a.experiment) + "-shards"))
                                    .string()
                              : fs::absolute(a.shards).lexically_normal().string();
  const std::string file =
      a.output.empty() ? "experiment-" + std::to_string(a.experiment) + ".sbatch" : a.output;
  // Every path the script or its submit line carries, by the flag it came from.
  for (const auto& [flag, path] : {std::pair<std::string, std::string>{"--db", r.main_path},
                                   {a.shards.empty() ? "--db" : "--shards", r.shards},
                                   {"-o", file},
                                   {"this bcstation binary's folder", r.binary}}) {
    if (const auto bad = ScriptUnsafe(path)) {
      throw CliError(flag + ": the path holds " + *bad +
                     ", which a Slurm script cannot carry safely; use another folder");
    }
  }
  WriteOutputFile(file, SlurmScript(r), {.replace = a.force, .store = a.db});
  fs::permissions(file, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                  fs::perm_options::add);
  std::printf("wrote %s: %zu cells as a job array, shards in %s\nsubmit with: bash %s\n",
              file.c_str(), cells, r.shards.c_str(), ShellWord(file).c_str());
}

struct MergeArgs {
  std::vector<std::string> shards;
  std::string into;
};

void RunMergeCommand(const MergeArgs& a) {
  db::Store store = db::Store::OpenForWriting(a.into, db::Store::IfMissing::kRefuse);
  const std::vector<db::ShardMerge> merged = store.MergeShards(a.shards, SweepRules());
  std::set<std::int64_t> experiments;
  for (const db::ShardMerge& m : merged) {
    experiments.insert(m.experiment_id);
    std::string line = m.shard + ": ";
    line += m.merged.empty() ? "nothing new"
                             : Cells(m.merged) + " merged (" + Count(m.models, "model") + ", " +
                                   Count(m.trials, "trial") + ")";
    if (!m.already.empty()) line += "; " + Cells(m.already) + " merged before";
    if (!m.elsewhere.empty()) {
      line += "; " + Cells(m.elsewhere) + " left out (done or worked on in " + a.into + ")";
    }
    if (!m.unfinished.empty()) line += "; " + Cells(m.unfinished) + " started there, not finished";
    std::printf("%s\n", line.c_str());
  }
  for (std::int64_t id : experiments) {
    const std::vector<db::ExperimentCell> cells = store.ListExperimentCells(id);
    const auto done = std::count_if(cells.begin(), cells.end(), [](const db::ExperimentCell& c) {
      return c.status == db::CellStatus::kDone;
    });
    std::printf("experiment %lld: %ld of %zu cells done%s\n", static_cast<long long>(id),
                static_cast<long>(done), cells.size(),
                done == static_cast<long>(cells.size()) ? ", complete" : "");
  }
}

}  // namespace

void AddClusterCommands(CLI::App& app) {
  CLI::App* experiment = app.get_subcommand("experiment");
  auto w = std::make_shared<WorkArgs>();
  CLI::App* work = experiment->add_subcommand(
      "work",
      "One cluster worker: claims cells of a planned experiment (or the one --cell), trains and "
      "runs their trials into its own shard; the main store is only read");
  AddDbOption(*work, w->db)->description("The main store (read-only)");
  work->add_option("--experiment", w->experiment, "The planned experiment")
      ->required()
      ->check(RecordId());
  work->add_option("--shard", w->shard, "This worker's store (made when missing)")->required();
  work->add_option_function<int>(
          "--cell", [w](const int& k) { w->cell = k; }, "Only cell K (a job array's task)")
      ->check(IntIn(1, 100000));
  work->add_option("--claims", w->claims,
                   "The workers' shared claims folder (default: beside the main store, "
                   "STORE-claims/experiment-ID)");
  work->add_flag("--quiet", w->quiet, "No progress line");
  work->callback([w] { RunWorkCommand(*w); });

  auto s = std::make_shared<SlurmArgs>();
  CLI::App* slurm = experiment->add_subcommand(
      "slurm", "Write an sbatch script: a job array over the experiment's cells and a merge job");
  AddDbOption(*slurm, s->db);
  slurm->add_option("--experiment", s->experiment, "The planned experiment")
      ->required()
      ->check(RecordId());
  slurm->add_option("--partition", s->partition, "Slurm partition (default: the cluster's)");
  slurm->add_option("--time", s->time, "Time limit per cell (default 02:00:00)");
  slurm->add_option("--cpus", s->cpus, "CPUs per cell (default 2)")->check(IntIn(1, 1024));
  slurm->add_option(
      "--shards", s->shards,
      "Folder of the shards and logs (default: beside the store, STORE-expID-shards)");
  slurm->add_option("-o,--output", s->output, "The script (default experiment-ID.sbatch)");
  slurm->add_flag("--force", s->force, "Replace an existing script");
  slurm->callback([s] { RunSlurmCommand(*s); });

  auto m = std::make_shared<MergeArgs>();
  CLI::App* merge = app.get_subcommand("db")->add_subcommand(
      "merge",
      "Fold workers' shards into the main store: finished cells with their models and trials, "
      "once (merging again changes nothing); shards of another experiment or pool are refused");
  merge->add_option("shards", m->shards, "Shard stores")->required();
  merge->add_option("--into", m->into, "The main store")->required();
  merge->callback([m] { RunMergeCommand(*m); });
}

}  // namespace bc::app
