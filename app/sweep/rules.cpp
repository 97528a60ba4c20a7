#include "app/sweep/rules.hpp"

#include "app/sweep/console_work.hpp"
#include "app/sweep/plan.hpp"
#include "engine/trial_runner.hpp"

namespace bc::app {

TrainRequest CellTrainRequest(const ExperimentConfig& config, const db::ExperimentCell& cell) {
  TrainRequest req;
  req.rep = cell.rep;
  req.demos = cell.demo_count;
  req.seed = cell.seed;
  req.split_seed = config.pool_seed;
  req.epochs = config.epochs;
  req.patience = config.patience;
  req.min_steps = config.min_steps;
  req.driver = config.driver;
  req.demo_ids = config.demo_ids;
  return req;
}

std::optional<db::CellPlan> SweepRules::Plan(const ExperimentRecord& experiment,
                                             const db::ExperimentCell& cell,
                                             const std::vector<DemoInfo>* demos) const {
  if (IsConsoleWork(experiment)) return std::nullopt;  // the operator's choices, nothing planned
  const ExperimentConfig config = ExperimentConfig::FromJson(experiment.config_json);
  db::CellPlan plan;
  for (const TrialPlanItem& t : TrialPlan(config, cell.seed))
    plan.trials.push_back({t.offset, t.seed});
  plan.bench = config.bench.Id();
  plan.driver = config.driver;
  plan.steps = TrialOptions{}.steps;
  const TrainRequest req = CellTrainRequest(config, cell);
  plan.hyper.seed = cell.seed;
  plan.hyper.epochs = config.epochs;
  plan.hyper.patience = config.patience;
  plan.split_seed = config.pool_seed;
  if (demos != nullptr) {
    const TrainingDemos chosen = ChooseTrainingDemos(*demos, req, "the store");
    plan.split_seed = chosen.split.seed;
    plan.train = chosen.train;
    plan.val = chosen.split.val;
    plan.test = chosen.split.test;
  }
  return plan;
}

}  // namespace bc::app
