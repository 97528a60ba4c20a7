// `bcstation trial --model ID --sim [--placement P] [--count N]`: timed closed-loop
// trials in the simulator, each stored and scored.
#include <cstdio>
#include <memory>

#include "app/cli/cli.hpp"
#include "app/cli/flags.hpp"
#include "app/common/error.hpp"
#include "app/common/inputs.hpp"
#include "app/common/interrupt.hpp"
#include "app/common/limits.hpp"
#include "app/common/progress.hpp"
#include "app/services/provenance.hpp"
#include "app/services/recording.hpp"
#include "app/services/rehearsal.hpp"
#include "app/services/trials.hpp"
#include "reports/table1.hpp"

namespace bc::app {
namespace {

struct TrialArgs {
  std::string db = kDefaultDb;
  std::int64_t model = 0;
  ArmChoice arm;
  std::string placement = "alternate";
  int count = 1;
  std::uint64_t seed = 0;
  bool frames = false;
  std::string bench;  ///< empty: the bench of the model's demos
  int camera_latency_ms = 0;
};

void RunTrials(TrialArgs& a) {
  RequireArm(a.arm, "trial",
             "run trials on the real arm from the console (bcstation console --arm ssc32 ...)");
  const PlacementPlan plan = ParsePlacementPlan(a.placement);
  const std::optional<sim::Bench> bench =
      a.bench.empty() ? std::nullopt : std::optional<sim::Bench>(ParseBench(a.bench));
  db::Store store = db::Store::OpenForWriting(a.db, db::Store::IfMissing::kRefuse);
  const ModelRecord model = store.GetModel(a.model);
  std::unique_ptr<rehearsal::RehearsalRig> rig;
  if (a.arm.rehearsing()) {
    a.arm.rehearsal.camera_latency_ms = a.camera_latency_ms;
    rig = OpenRehearsal(a.arm.rehearsal);
    std::printf("%s\n", rig->Describe().c_str());
  }
  reports::SuccessCount tally;
  const std::atomic<bool>& interrupted = InstallInterruptFlag();
  for (int i = 0; i < a.count && !interrupted; ++i) {
    SimTrialRequest req;
    req.model_id = a.model;
    req.offset = plan.OffsetFor(i);
    req.seed = DeriveSeed(a.seed ^ 0x7472696131ull, static_cast<std::uint64_t>(i));
    req.store_frames = a.frames;
    req.bench = bench;
    req.camera_latency_ms = a.camera_latency_ms;
    const TrialResult r =
        rig ? RunRehearsalTrialAndStore(
                  store, *rig, model, req,
                  [](const std::string& l) { std::printf("  %s\n", l.c_str()); }, &interrupted)
            : RunSimTrialAndStore(store, model, req, &interrupted);
    const TrialInfo& t = r.info;
    if (t.id == 0) {  // never started: the arm could not be made ready
      std::fprintf(stderr, "bcstation: trial: %s\n", r.status.what().c_str());
      ExitCode() = 1;
      break;
    }
    tally.Add(t.outcome);
    const GroundTruth last =
        r.steps.empty() || !r.steps.back().truth ? GroundTruth{} : *r.steps.back().truth;
    std::printf(
        "trial %lld: model %lld %s  %-7s closures %zu at %s  -> %s%s%s  (final centre %+.1f px, "
        "visible %.0f%%)\n",
        static_cast<long long>(t.id), static_cast<long long>(a.model),
        std::string(ToString(model.rep)).c_str(), t.placement.c_str(), t.closures.size(),
        ClosureTimes(t).c_str(), std::string(ToString(t.outcome)).c_str(),
        t.reason == FailureReason::kNone ? "" : " ", std::string(ToString(t.reason)).c_str(),
        last.centre_x - kImageCentrePx, 100.0 * last.visible);
    if (!t.fault.empty()) std::printf("  fault: %s\n", t.fault.c_str());
    if (rig) {
      std::printf("  late ticks %d, worst period %.1f ms\n", r.late_ticks,
                  t.worst_period_ms.value_or(0.0));
    }
    std::fflush(stdout);
  }
  if (rig) {
    for (const std::string& e : rig->board().Events()) std::printf("  wire: %s\n", e.c_str());
  }
  const std::string excluded = tally.Excluded();
  std::printf("success %d/%d%s\n", tally.successes, tally.trials,
              excluded.empty() ? "" : ("  (" + excluded + ", not counted)").c_str());
}

}  // namespace

void AddTrialCommands(CLI::App& app) {
  // Shared with the callbacks, which CLI11 keeps until parsing is done.
  auto t = std::make_shared<TrialArgs>();
  CLI::App* trial = app.add_subcommand("trial", "Run timed 10 s closed-loop trials of a model");
  AddDbOption(*trial, t->db);
  trial->add_option("--model", t->model, "Model id")->required()->check(RecordId());
  trial->add_flag("--sim", t->arm.sim, "In the simulator, scored from ground truth (= --arm sim)");
  AddArmOptions(*trial, t->arm);
  trial->add_option("--placement", t->placement, "left, right, alternate or OFFSET in [-1,1]")
      ->default_val("alternate");
  trial->add_option("--count", t->count, "Number of trials")->check(IntIn(1, kMaxTrials));
  trial->add_option("--seed", t->seed, "Base seed of the trial scenes")->check(Seed());
  trial->add_flag("--frames", t->frames, "Store each step's frame with the trial");
  trial->add_option("--bench", t->bench,
                    "randomised or bench:SEED (default: the bench of the model's demos)");
  trial
      ->add_option("--camera-latency", t->camera_latency_ms,
                   "ms the sim camera's frame lags the arm, 0..100 (100: one tick; default 0)")
      ->check(IntIn(0, 100));
  trial->callback([t] { RunTrials(*t); });
}

}  // namespace bc::app
