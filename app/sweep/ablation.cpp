#include "app/sweep/ablation.hpp"

#include <algorithm>
#include <set>
#include <string>

#include "app/services/report_data.hpp"
#include "app/sweep/console_work.hpp"
#include "app/sweep/experiment.hpp"

namespace bc::app {

std::vector<reports::AblationArm> LoadAblation(const db::Store& store) {
  std::vector<ExperimentRecord> sweeps = store.ListExperiments();
  std::sort(sweeps.begin(), sweeps.end(),
            [](const ExperimentRecord& a, const ExperimentRecord& b) { return a.id < b.id; });
  std::vector<reports::AblationArm> arms;
  for (const ExperimentRecord& e : sweeps) {
    if (IsConsoleWork(e)) continue;
    const ExperimentConfig config = ExperimentConfig::FromJson(e.config_json);
    reports::AblationArm arm;
    arm.experiment_id = e.id;
    arm.bench = config.bench.Id();
    // Who recorded the pool, read from its demos (a sweep stored before the
    // operator was chosen says nothing, and its pool may predate the
    // human-like operator): one name, or "mixed".
    std::set<std::string> ops;
    for (const std::int64_t id : config.demo_ids) {
      const auto op = sim::SimOperatorOfDemo(store.GetDemo(id));
      ops.insert(op ? sim::SimOperatorName(*op) : "other");
    }
    arm.op = ops.size() == 1 ? *ops.begin() : ops.empty() ? "-" : "mixed";
    arm.status = e.status;
    arm.seeds = static_cast<int>(config.seeds.size());
    arm.rows = reports::BuildTable1(LoadReportData(store, e.id));
    arms.push_back(std::move(arm));
  }
  return arms;
}

}  // namespace bc::app
