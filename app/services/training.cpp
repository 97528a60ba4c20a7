#include "app/services/training.hpp"

#include <unistd.h>

#include <algorithm>
#include <map>
#include <memory>
#include <set>

#include "app/common/cost_meter.hpp"
#include "app/common/error.hpp"
#include "app/services/provenance.hpp"
#include "engine/nn/policy.hpp"
#include "engine/nn/split.hpp"
#include "engine/recorder.hpp"

namespace bc::app {

std::vector<nn::DemoData> LoadDemoData(const db::Store& store,
                                       const std::vector<std::int64_t>& ids) {
  std::vector<nn::DemoData> out;
  out.reserve(ids.size());
  for (std::int64_t id : ids) {
    const DemoInfo info = store.GetDemo(id);
    nn::DemoData d;
    d.id = id;
    d.offset = info.offset;
    for (FrameRecord& f : store.LoadFrames(id)) {
      d.frames.push_back(f.frame);
      d.joints.push_back(f.joints);
    }
    out.push_back(std::move(d));
  }
  return out;
}

TrainingDemos ChooseTrainingDemos(const std::vector<DemoInfo>& listed, const TrainRequest& request,
                                  const std::string& where) {
  std::vector<DemoInfo> demos;
  std::set<std::string> drivers;
  const std::set<std::int64_t> pool(request.demo_ids.begin(), request.demo_ids.end());
  for (const DemoInfo& d : listed) {
    if (d.status != DemoStatus::kComplete || d.frame_count < 2) continue;
    if (!pool.empty() && pool.count(d.id) == 0) continue;
    if (pool.empty() && d.excluded) continue;
    if (!request.driver.empty() && d.driver != request.driver) continue;
    drivers.insert(d.driver);
    demos.push_back(d);
  }
  if (drivers.size() > 1) {
    throw CliError("the store holds complete demos of several drivers; choose one with --driver");
  }
  std::vector<nn::DemoKey> keys;
  for (const DemoInfo& d : demos) keys.push_back({d.id, d.offset});
  TrainingDemos out;
  try {
    out.split = nn::SplitDemos(keys, request.split_seed);
    out.train = nn::SampleTrainingSet(out.split, keys, request.demos, request.split_seed);
  } catch (const std::invalid_argument& e) {
    throw CliError(std::string(e.what()) + " (" + std::to_string(demos.size()) +
                   " complete demos in " + where + ")");
  }
  return out;
}

TrainedModel TrainAndStore(db::Store& store, const TrainRequest& request,
                           const nn::ProgressFn& progress, const std::atomic<bool>* cancel) {
  const db::Store& source = request.demo_store != nullptr ? *request.demo_store : store;
  const TrainingDemos chosen = ChooseTrainingDemos(source.ListDemos(), request, source.path());
  const nn::DemoSplit& split = chosen.split;
  const std::vector<std::int64_t>& train_ids = chosen.train;

  std::optional<CostScope> loading(Cost::kTrainLoad);
  std::vector<nn::DemoData> train = LoadDemoData(source, train_ids);
  std::vector<nn::DemoData> val = LoadDemoData(source, split.val);
  std::vector<nn::DemoData> test = LoadDemoData(source, split.test);
  loading.reset();
  nn::TrainSet set;
  set.split_seed = split.seed;
  for (const auto& d : train) set.train.push_back(&d);
  for (const auto& d : val) set.val.push_back(&d);
  for (const auto& d : test) set.test.push_back(&d);

  nn::TrainOptions options;
  options.rep = request.rep;
  options.hyper.seed = request.seed;
  options.hyper.epochs = request.epochs;
  options.hyper.patience = request.patience;
  options.min_steps = request.min_steps;
  options.threads = request.threads;
  options.background = request.background;
  options.mode = request.iid_batches ? nn::BatchMode::kIid : nn::BatchMode::kFrameSharing;
  ModelRecord m;
  nn::TrainStats stats;
  try {
    const CostScope cost(Cost::kTrain);
    m = nn::Train(set, options, progress, cancel, &stats);
  } catch (const std::invalid_argument& e) {
    throw CliError(e.what());
  }
  if (CostMeter* meter = ActiveCostMeter()) {
    meter->windows += stats.step_windows;
    meter->AddTrainSample({stats.step_seconds, static_cast<double>(stats.step_windows),
                           stats.eval_seconds, static_cast<double>(stats.eval_windows)});
    ++meter->models;
  }
  m.train_demo_ids = train_ids;
  m.val_demo_ids = split.val;
  m.test_demo_ids = split.test;
  m.split_seed = split.seed;
  m.code_version = CodeVersion();
  m.created_ms = UnixMsNow();
  m.experiment_id = request.experiment_id;
  TrainedModel out;
  {
    const CostScope cost(Cost::kModelStore);
    if (request.supersede && request.cell == nullptr && m.experiment_id) {
      const db::Store::CellModel stored = store.InsertCellModel(m);
      out.id = stored.id;
      out.superseded = stored.superseded;
    } else {
      out.id = store.InsertModel(m, request.cell);
    }
  }
  m.id = out.id;
  out.record = std::move(m);
  return out;
}

}  // namespace bc::app
