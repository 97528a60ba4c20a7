// `bcstation experiment --sim [...]`: the paper's sweep, resumable, with a
// progress view, ending with Table I.
#include "app/sweep/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>

#include "app/cli/cli.hpp"
#include "app/cli/flags.hpp"
#include "app/common/error.hpp"
#include "app/common/inputs.hpp"
#include "app/common/interrupt.hpp"
#include "app/common/limits.hpp"
#include "app/common/progress.hpp"
#include "app/services/rehearsal.hpp"
#include "app/services/report_data.hpp"
#include "app/sweep/plan.hpp"
#include "app/sweep/progress.hpp"
#include "engine/shell_text.hpp"
#include "reports/format.hpp"

namespace bc::app {
namespace {

/// Cells at once by default: two where there are two cores (each trains on
/// one thread; no thread then waits on another), else one.
int DefaultJobs() { return std::thread::hardware_concurrency() >= 2 ? 2 : 1; }

struct ExperimentArgs {
  std::string db = kDefaultDb;
  ArmChoice arm;
  bool quick = false;
  std::vector<int> counts;
  std::vector<std::string> reps;
  std::vector<std::uint64_t> seeds;
  std::vector<double> offsets;
  // Empty unless given; a given value has passed its range check.
  std::optional<int> trials, gen_trials, pool, epochs, patience, min_steps;
  std::uint64_t pool_seed = 0;
  std::optional<std::int64_t> resume;
  /// Empty unless given: a new sweep's default, and with --resume the stored bench.
  std::optional<std::string> bench;
  std::string sim_operator = "human-like";
  bool quiet = false;
  int jobs = DefaultJobs();
};

ExperimentConfig ConfigFrom(const ExperimentArgs& a) {
  ExperimentConfig c = a.quick ? ExperimentConfig::Quick() : ExperimentConfig{};
  if (!a.counts.empty()) c.counts = a.counts;
  if (!a.reps.empty()) {
    c.reps.clear();
    for (const std::string& r : a.reps) {
      const auto rep = ParseActionRep(r);
      if (!rep) throw CliError("--reps '" + r + "': use delta, position");
      c.reps.push_back(*rep);
    }
  }
  if (!a.seeds.empty()) c.seeds = a.seeds;
  if (!a.offsets.empty()) c.offsets = a.offsets;
  if (a.trials) c.trials = *a.trials;
  if (a.gen_trials) c.gen_trials = *a.gen_trials;
  if (a.epochs) c.epochs = *a.epochs;
  if (a.patience) c.patience = *a.patience;
  if (a.min_steps) c.min_steps = *a.min_steps;
  if (a.pool) {
    c.pool = *a.pool;
  } else if (!a.counts.empty()) {
    // Enough demos that 80% cover the largest count.
    const int max_count = *std::max_element(c.counts.begin(), c.counts.end());
    c.pool = std::max(c.pool, static_cast<int>(std::ceil(max_count / 0.8)));
  }
  c.pool_seed = a.pool_seed;
  if (a.bench) c.bench = ParseBench(*a.bench);
  c.sim_operator = *sim::ParseSimOperator(a.sim_operator);  // checked by the option
  c.Validate();
  return c;
}

void RunExperimentCommand(ExperimentArgs& a) {
  RequireArm(a.arm, "experiment", "hardware trials are run from the console");
  const std::optional<std::int64_t>& resume = a.resume;
  ExperimentConfig config = resume ? ExperimentConfig{} : ConfigFrom(a);
  config.driver = a.arm.arm;
  db::Store store = db::Store::OpenForWriting(a.db);
  std::unique_ptr<rehearsal::RehearsalRig> rig;
  if (a.arm.rehearsing()) {
    rig = OpenRehearsal(a.arm.rehearsal);
    config.rig = rig.get();
    std::printf("%s; one arm: one cell at a time (--jobs 1)\n", rig->Describe().c_str());
  }
  if (resume) {
    // "no experiment N", or a resume on another bench, before anything else.
    const ExperimentRecord stored = store.GetExperiment(*resume);
    if (a.bench) {
      RequireSameBench(ExperimentConfig::FromJson(stored.config_json), *resume,
                       ParseBench(*a.bench));
    }
  }
  const std::atomic<bool>& stop = InstallInterruptFlag();
  ProgressLine line(!a.quiet);
  const ExperimentOutcome out = RunExperiment(
      store, config, resume, [&](const ExperimentProgress& p) { ShowExperimentProgress(p, line); },
      &stop, a.jobs);
  line.Done();
  if (!out.complete && !out.stopped) {
    // Nothing left to take: the other runs of this experiment hold the rest.
    std::printf(
        "experiment %lld: this run's share done in %s (%d models, %d trials); %d cell(s) still "
        "held by other runs (bcstation db check --db %s lists them)\n",
        static_cast<long long>(out.id), Duration(out.seconds).c_str(), out.models_trained,
        out.trials_run, out.cells_held_elsewhere, ShellWord(a.db).c_str());
    return;
  }
  if (!out.complete) {
    std::printf(
        "experiment %lld interrupted after %s (%d models, %d trials this run); resume "
        "with: bcstation experiment %s --resume %lld --db %s\n",
        static_cast<long long>(out.id), Duration(out.seconds).c_str(), out.models_trained,
        out.trials_run, rig ? "--arm rehearsal" : "--sim", static_cast<long long>(out.id),
        ShellWord(a.db).c_str());
    ExitCode() = 130;
    return;
  }
  std::printf("experiment %lld complete in %s (%d models trained, %d trials run by this call)\n\n",
              static_cast<long long>(out.id), Duration(out.seconds).c_str(), out.models_trained,
              out.trials_run);
  std::fputs(reports::RenderReport(LoadReportData(store, out.id), reports::Format::kTable).c_str(),
             stdout);
}

/// An option that stays empty unless given, so no value stands for "not given".
template <typename T>
CLI::Option* AddOptional(CLI::App& cmd, const std::string& name, std::optional<T>& target,
                         const std::string& help) {
  return cmd.add_option_function<T>(
      name, [&target](const T& v) { target = v; }, help);
}

/// The sweep's settings, shared by `experiment` and `experiment plan`; returns them
/// so `--resume` can exclude them.
std::vector<CLI::Option*> AddSweepSettings(CLI::App& cmd, ExperimentArgs& a) {
  std::vector<CLI::Option*> settings;
  settings.push_back(
      cmd.add_flag("--quick", a.quick, "Counts 2,4, short training, few trials (under a minute)"));
  settings.push_back(cmd.add_option("--counts", a.counts, "Demo counts (default 2,4,8,16,32,64)")
                         ->delimiter(',')
                         ->check(IntIn(1, kMaxCount, kMaxCountWhy)));
  settings.push_back(
      cmd.add_option("--reps", a.reps, "Representations (default delta,position)")->delimiter(','));
  settings.push_back(
      cmd.add_option("--seeds", a.seeds, "Model seeds, one model per seed and cell (default 0,1,2)")
          ->delimiter(',')
          ->check(Seed()));
  settings.push_back(
      AddOptional(cmd, "--trials", a.trials, "Trials per model at left/right (default 20)")
          ->check(IntIn(0, kMaxTrials)));
  settings.push_back(cmd.add_option("--offsets", a.offsets,
                                    "Intermediate placements (default -0.5,-0.25,0.25,0.5)")
                         ->delimiter(',')
                         ->check(RealBetween(-1.0, 1.0)));
  settings.push_back(
      AddOptional(cmd, "--gen-trials", a.gen_trials, "Trials per model and offset (default 2)")
          ->check(IntIn(0, kMaxTrials)));
  settings.push_back(
      AddOptional(cmd, "--pool", a.pool, "Demos in the pool (default 80: 64 to train on)")
          ->check(IntIn(kMinPool, kMaxDemos, kMaxDemosWhy)));
  settings.push_back(
      cmd.add_option("--pool-seed", a.pool_seed, "Seed of the split, the draws and new demos")
          ->check(Seed()));
  settings.push_back(
      AddOptional(cmd, "--epochs", a.epochs, "The most epochs per model (default 100)")
          ->check(IntIn(1, kMaxEpochs)));
  settings.push_back(AddOptional(cmd, "--patience", a.patience,
                                 "Stop a model once its validation MSE has not improved by 0.5% "
                                 "in this many epochs (default 10; 0: every epoch)")
                         ->check(IntIn(0, kMaxEpochs)));
  settings.push_back(
      AddOptional(cmd, "--min-steps", a.min_steps, "Adam steps at least per model (default 300)")
          ->check(IntIn(0, kMaxMinSteps)));
  settings.push_back(cmd.add_option("--operator", a.sim_operator,
                                    "Who records the pool: human-like (default) or scripted (the "
                                    "earlier scripted expert)")
                         ->check(SimOperatorName()));
  return settings;
}

/// `experiment plan`: the experiment, its pool and cells stored, nothing trained.
void RunPlanCommand(const ExperimentArgs& a) {
  if (!a.arm.sim) throw CliError("experiment plan makes a simulated sweep and needs --sim");
  ExperimentConfig config = ConfigFrom(a);
  db::Store store = db::Store::OpenForWriting(a.db);
  const std::atomic<bool>& stop = InstallInterruptFlag();
  ProgressLine line(!a.quiet);
  const ExperimentRecord record = PlanExperiment(
      store, config,
      [&] {
        line.Update("experiment plan: recording the demo pool on " + config.bench.Id() + "...");
      },
      &stop);
  line.Done();
  const std::size_t cells = store.ListExperimentCells(record.id).size();
  std::printf(
      "experiment %lld planned: %zu cells, a pool of %zu demos on %s\n"
      "work on it with: bcstation experiment work --db %s --experiment %lld --shard SHARD.db\n"
      "or write a Slurm job: bcstation experiment slurm --db %s --experiment %lld\n",
      static_cast<long long>(record.id), cells, config.demo_ids.size(), config.bench.Id().c_str(),
      ShellWord(a.db).c_str(), static_cast<long long>(record.id), ShellWord(a.db).c_str(),
      static_cast<long long>(record.id));
}

}  // namespace

void AddExperimentCommand(CLI::App& app) {
  // Shared with the callback, which CLI11 keeps until parsing is done.
  auto a = std::make_shared<ExperimentArgs>();
  CLI::App* cmd = app.add_subcommand(
      "experiment",
      "The delta-vs-position sweep over demo counts, with trials (resumable); plan, work and "
      "slurm run it on a cluster");
  AddDbOption(*cmd, a->db);
  cmd->add_flag("--sim", a->arm.sim, "The simulator on a virtual clock (= --arm sim)");
  AddArmOptions(*cmd, a->arm);
  const std::vector<CLI::Option*> settings = AddSweepSettings(*cmd, *a);
  // Not among `settings`: a resume may name its bench, and is refused when it differs.
  AddOptional(*cmd, "--bench", a->bench,
              "randomised or bench:SEED, of the pool and every trial (default bench:1; with "
              "--resume only the stored one)");
  CLI::Option* resume =
      AddOptional(*cmd, "--resume", a->resume,
                  "Resume experiment ID where it stopped, with the settings it was started with")
          ->check(RecordId());
  // A resumed sweep keeps its stored settings; a setting given with --resume
  // would be silently ignored, so it is refused.
  for (CLI::Option* o : settings) resume->excludes(o);
  cmd->add_option("--jobs", a->jobs,
                  "Cells worked on at once, each on its own thread (default 2 on two or more "
                  "cores; results do not depend on it)")
      ->check(IntIn(1, 64));
  cmd->add_flag("--quiet", a->quiet, "No progress line");
  cmd->callback([a, cmd] {
    if (cmd->get_subcommands().empty()) RunExperimentCommand(*a);
  });

  auto p = std::make_shared<ExperimentArgs>();
  CLI::App* plan = cmd->add_subcommand(
      "plan",
      "Create the sweep (pool recorded or reused, cells stored) without working on it; prints "
      "its id and cell count");
  AddDbOption(*plan, p->db);
  plan->add_flag("--sim", p->arm.sim, "Simulated arm and expert (required)");
  AddSweepSettings(*plan, *p);
  AddOptional(*plan, "--bench", p->bench,
              "randomised or bench:SEED, of the pool and every trial (default bench:1)");
  plan->add_flag("--quiet", p->quiet, "No progress line");
  plan->callback([p] { RunPlanCommand(*p); });
}

}  // namespace bc::app
