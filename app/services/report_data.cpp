#include "app/services/report_data.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <tuple>

#include "engine/trial_rules.hpp"

namespace bc::app {

namespace {
/// The models an experiment's report counts: each cell's model; for an
/// experiment stored before cells (schema 1), the oldest model per
/// (representation, seed, training-set size).
/// The whole store's: per cell the newest model nothing supersedes.
std::set<std::int64_t> CountedStoreModels(const db::Store& store) {
  std::map<std::tuple<ActionRep, std::uint64_t, std::size_t>, std::int64_t> newest;
  for (const ModelRecord& m : store.ListModels()) {  // by id: the newest last
    if (!m.superseded_by) newest[{m.rep, m.hyper.seed, m.train_demo_ids.size()}] = m.id;
  }
  std::set<std::int64_t> out;
  for (const auto& [cell, id] : newest) out.insert(id);
  return out;
}

std::set<std::int64_t> CountedModels(const db::Store& store, std::int64_t experiment_id) {
  std::set<std::int64_t> out;
  const std::vector<db::ExperimentCell> cells = store.ListExperimentCells(experiment_id);
  for (const db::ExperimentCell& c : cells) {
    if (c.model_id) out.insert(*c.model_id);
  }
  if (!cells.empty()) return out;
  std::set<std::tuple<ActionRep, std::uint64_t, std::size_t>> seen;
  for (const ModelRecord& m : store.ListModels()) {  // by id: the oldest first
    if (m.experiment_id == experiment_id &&
        seen.insert({m.rep, m.hyper.seed, m.train_demo_ids.size()}).second) {
      out.insert(m.id);
    }
  }
  return out;
}
}  // namespace

reports::ReportData LoadReportData(const db::Store& store,
                                   std::optional<std::int64_t> experiment_id) {
  reports::ReportData data;
  if (experiment_id) {
    const ExperimentRecord e = store.GetExperiment(*experiment_id);
    data.title = "experiment " + std::to_string(e.id) + (e.name.empty() ? "" : " (" + e.name + ")");
  } else {
    data.title = "all models and trials in " + store.path();
  }
  // An experiment counts one model per cell, and only that model's trials.
  const std::set<std::int64_t> counted =
      experiment_id ? CountedModels(store, *experiment_id) : CountedStoreModels(store);
  for (ModelRecord& m : store.ListModels()) {
    if (counted.count(m.id) != 0) data.models.push_back(std::move(m));
  }
  if (experiment_id) {
    for (TrialInfo& t : CountedTrials(store.ListTrials(experiment_id))) {
      if (counted.count(t.model_id) != 0) data.trials.push_back(std::move(t));
    }
  } else {
    for (TrialInfo& t : store.ListTrials()) {
      if (counted.count(t.model_id) != 0) data.trials.push_back(std::move(t));
    }
  }
  for (const TrialInfo& t : data.trials) {
    const std::vector<TrialStep> steps = store.LoadTrialSteps(t.id);
    if (!steps.empty() && steps.back().truth) {
      data.final_centre_dx[t.id] = steps.back().truth->centre_x - kImageCentrePx;
    }
    data.rescored[t.id] = reports::RescoreOverGrid(t, steps);
  }
  for (const ModelRecord& m : data.models) {
    for (const std::int64_t id : m.train_demo_ids) {
      if (data.demo_ends.count(id) != 0) continue;
      if (const auto last = store.LastJoints(id)) {
        data.demo_ends[id] = {store.GetDemo(id).offset, (*last)[kBase]};
      }
    }
  }
  return data;
}

std::optional<std::int64_t> DefaultReportScope(const db::Store& store) {
  const std::vector<ExperimentRecord> all = store.ListExperiments();
  if (all.empty()) return std::nullopt;
  return all.back().id;
}

std::vector<TrialInfo> CountedTrials(const std::vector<TrialInfo>& trials) {
  // Per scene: the newest scored trial, else the newest stopped one (kept so
  // the report lists it as not counted), never a running one.
  const auto rank = [](const TrialInfo& t) { return std::make_pair(IsScored(t.outcome), t.id); };
  std::map<std::tuple<std::int64_t, std::uint64_t, double>, const TrialInfo*> newest;
  for (const TrialInfo& t : trials) {
    if (t.outcome == TrialOutcome::kRunning) continue;
    const auto key = std::make_tuple(t.model_id, t.seed, t.offset);
    auto& slot = newest[key];
    if (slot == nullptr || rank(t) > rank(*slot)) slot = &t;
  }
  std::vector<TrialInfo> out;
  for (const auto& [key, t] : newest) out.push_back(*t);
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return out;
}

}  // namespace bc::app
