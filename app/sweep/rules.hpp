#pragma once
// The sweep's settings read for the record checks (db/record_check.hpp):
// what a cell of an experiment must hold, derived again from the stored
// config_json by the same code that plans and runs it (TrialPlan,
// ChooseTrainingDemos, the trainer's hyper-parameters).
#include "app/services/training.hpp"
#include "app/sweep/experiment.hpp"
#include "db/record_check.hpp"

namespace bc::app {

/// The training request of an experiment cell's model (RunCell trains it;
/// the checks derive its split from it). Leaves the stores, claim and
/// threads to the caller.
TrainRequest CellTrainRequest(const ExperimentConfig& config, const db::ExperimentCell& cell);

class SweepRules final : public db::ExperimentRules {
 public:
  /// Throws CliError when the stored settings are malformed; empty for
  /// console work (app/sweep/console_work.hpp).
  std::optional<db::CellPlan> Plan(const ExperimentRecord& experiment, const db::ExperimentCell& cell,
                    const std::vector<DemoInfo>* demos) const override;
};

}  // namespace bc::app
