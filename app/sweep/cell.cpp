#include "app/sweep/cell.hpp"

#include <algorithm>
#include <cmath>

#include "app/common/error.hpp"
#include "app/common/progress.hpp"
#include "app/services/benches.hpp"
#include "app/services/rehearsal.hpp"
#include "app/services/training.hpp"
#include "app/services/trials.hpp"
#include "app/sweep/experiment.hpp"
#include "app/sweep/plan.hpp"
#include "app/sweep/rules.hpp"
#include "reports/table1.hpp"

namespace bc::app {
namespace {

/// A trial that needs no rerun: scored (an aborted or e-stopped one is run again).
bool Finished(const TrialInfo& t) { return IsScored(t.outcome); }

}  // namespace

CellEnd RunCell(const db::Store& demos, db::Store& store, const ExperimentConfig& config,
                std::int64_t experiment_id, db::CellClaim& claim, ProgressView& view,
                ExperimentOutcome& outcome, const std::atomic<bool>* stop, const ExtraHold& hold,
                int train_threads) {
  const auto renew = [&](bool force = false) {
    return claim.Renew(force) && (!hold || hold(force));
  };
  RequireRig(config, experiment_id);  // a shard worker never holds the rehearsal's one arm
  const db::ExperimentCell& cell = claim.cell();
  ExperimentProgress& p = view.p();
  view.StartCell(cell);
  const double train_units = TrainUnits(config, cell.demo_count);
  std::optional<ModelRecord> model;
  if (cell.model_id) {
    model = store.GetModel(*cell.model_id);
    view.Passed(train_units, 0.0);
  } else {
    TrainRequest req = CellTrainRequest(config, cell);
    req.experiment_id = experiment_id;
    req.cell = &claim;
    req.demo_store = &demos;
    req.threads = train_threads;
    std::atomic<bool> cancel{false};
    bool lost = false;
    const double start = view.Elapsed();
    try {
      TrainedModel m = TrainAndStore(
          store, req,
          [&](const nn::TrainProgress& tp) {
            view.Training(tp, view.Elapsed() - start, train_units);
            if (Stopped(stop)) cancel = true;
            if (!renew()) lost = cancel = true;
          },
          &cancel);
      model = std::move(m.record);
    } catch (const nn::TrainingCancelled&) {
      return lost ? CellEnd::kLost : CellEnd::kStopped;
    } catch (const db::StoreError&) {
      if (!renew(true)) return CellEnd::kLost;  // taken over: its holder stores the model
      throw;
    }
    ++outcome.models_trained;
    view.Passed(train_units, view.Elapsed() - start);
  }

  const std::vector<TrialInfo> existing = store.ListTrials(experiment_id);
  const auto plan = TrialPlan(config, cell.seed);
  const sim::Bench& bench = config.bench;  // every trial on the experiment's bench
  reports::SuccessCount success;
  for (std::size_t k = 0; k < plan.size(); ++k) {
    if (Stopped(stop)) return CellEnd::kStopped;
    if (!renew()) return CellEnd::kLost;
    p.trial = static_cast<int>(k) + 1;
    const auto done = std::find_if(existing.begin(), existing.end(), [&](const TrialInfo& t) {
      return t.model_id == model->id && t.seed == plan[k].seed && t.offset == plan[k].offset &&
             Finished(t);
    });
    TrialOutcome result;
    if (done != existing.end()) {
      result = done->outcome;
      view.Passed(1.0, 0.0);
    } else {
      const double start = view.Elapsed();
      SimTrialRequest req;
      req.model_id = model->id;
      req.offset = plan[k].offset;
      req.seed = plan[k].seed;
      req.experiment_id = experiment_id;
      req.bench = bench;
      if (config.rig != nullptr) {
        const TrialResult r = RunRehearsalTrialAndStore(store, *config.rig, *model, req, {}, stop);
        if (r.info.id == 0) {
          if (Stopped(stop)) return CellEnd::kStopped;
          throw CliError("rehearsal: " + r.status.what() +
                         "; resume the experiment when the arm is ready");
        }
        result = r.info.outcome;
      } else {
        result = RunSimTrialAndStore(store, *model, req, stop).info.outcome;
      }
      ++outcome.trials_run;
      view.Passed(1.0, view.Elapsed() - start);
    }
    if (std::abs(plan[k].offset) >= 1.0) success.Add(result);
    p.eta_seconds = view.Eta(0.0);
    view.Report("trials");
  }
  if (Stopped(stop)) return CellEnd::kStopped;  // the last trial may have been aborted
  if (!renew(true) || !claim.Finish()) return CellEnd::kLost;
  p.message = "count " + std::to_string(cell.demo_count) + " " + std::string(ToString(cell.rep)) +
              " seed " + std::to_string(cell.seed) + ": model " + std::to_string(model->id) +
              "  MSE x1e-3 train " + MilliMse(model->train_mse.overall) + " test " +
              MilliMse(model->test_mse.overall) + "  success " + std::to_string(success.successes) +
              "/" + std::to_string(success.trials);
  view.Report("trials");
  return CellEnd::kDone;
}

}  // namespace bc::app
