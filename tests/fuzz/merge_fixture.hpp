#pragma once
// A small main store and shards of it for the `db merge` fuzz target
// (FuzzMerge) and its seed corpus (tests/data/fuzz/merge/): four demos of 24
// frames, one experiment of one cell, a model of a tiny network (its MSEs
// computed on the main store's frames) and two trials of eight steps. Built
// from fixed values, so every build makes the same records; stored with 1 KiB
// pages so a shard is a few tens of KB.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "db/record_check.hpp"
#include "db/sqlite.hpp"
#include "db/store.hpp"
#include "engine/behaviour.hpp"
#include "engine/nn/metrics.hpp"
#include "engine/nn/network.hpp"
#include "engine/nn/split.hpp"
#include "engine/trial_rules.hpp"

namespace bc::fuzz {

inline HyperParams MergeHyper() {
  HyperParams h;
  h.history = 2;
  h.conv1 = h.conv2 = h.conv3 = h.conv4 = 2;
  h.feature = 4;
  h.hidden = 4;
  h.epochs = 1;
  return h;
}

/// The plan of the fixture's one cell, as the sweep's rules would give it.
class MergeRules final : public db::ExperimentRules {
 public:
  std::optional<db::CellPlan> Plan(const ExperimentRecord&, const db::ExperimentCell& cell,
                                   const std::vector<DemoInfo>* demos) const override {
    db::CellPlan p;
    p.trials = {{-1.0, 11}, {1.0, 12}};
    p.bench = "bench:1";
    p.driver = "sim";
    p.steps = 8;
    p.hyper = MergeHyper();
    p.hyper.seed = cell.seed;
    if (demos != nullptr) {
      std::vector<nn::DemoKey> keys;
      for (const DemoInfo& d : *demos) keys.push_back({d.id, d.offset});
      const nn::DemoSplit split = nn::SplitDemos(keys, 0);
      p.train = nn::SampleTrainingSet(split, keys, cell.demo_count, 0);
      p.val = split.val;
      p.test = split.test;
    }
    return p;
  }
};

/// Smaller pages and no WAL: the file alone is the store.
inline void Compact(const std::string& path) {
  db::Connection c(path, db::OpenMode::kReadWrite);
  c.Exec("PRAGMA journal_mode = DELETE");
  c.Exec("PRAGMA page_size = 1024");
  c.Exec("VACUUM");
}

inline void RemoveStore(const std::string& path) {
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
    std::filesystem::remove(path + suffix);
  }
}

/// Makes the main store at `path`: demos, bench, experiment 1 and its cell.
inline void MakeMergeMain(const std::string& path) {
  RemoveStore(path);
  {
    db::Store s(path);
    s.RecordBench("bench:1", R"({"id":"bench:1"})");
    for (int d = 0; d < 4; ++d) {
      DemoInfo info;
      info.offset = d % 2 == 0 ? -1.0 : 1.0;
      info.placement = PlacementLabel(info.offset);
      info.driver = "sim";
      info.operator_name = "expert";
      info.started_ms = 1'700'000'000'000 + d;
      info.seed = static_cast<std::uint64_t>(d);
      info.bench = "bench:1";
      auto w = s.BeginDemo(info, db::FlushPolicy::kBatched);
      for (int i = 0; i < 24; ++i) {
        FrameRecord f;
        f.index = i;
        f.t_ms = i * kTickMs;
        for (std::size_t b = 0; b < f.frame.rgb.size(); ++b) {
          f.frame.rgb[b] =
              static_cast<std::uint8_t>((b * 7 + static_cast<std::size_t>(i * 13 + d)) % 251);
        }
        for (int j = 0; j < kJointCount; ++j) f.joints[j] = 0.01 * (i + j) * (d + 1);
        (void)w->Append(f);
      }
      info.status = DemoStatus::kComplete;
      info.ended_ms = info.started_ms + 2400;
      (void)w->Finish(info);
    }
    ExperimentRecord e;
    e.name = "fuzz";
    e.config_json = R"({"fuzz":1})";
    e.status = "running";
    db::ExperimentCell cell;
    cell.number = 1;
    cell.demo_count = 2;
    cell.rep = ActionRep::kDelta;
    s.CreateExperiment(e, {cell});
  }
  Compact(path);
}

/// Eight steps of a trial; `close` puts one closure at step 6, centred and settled.
inline std::vector<TrialStep> MergeSteps(bool close) {
  std::vector<TrialStep> steps;
  for (int i = 0; i < 8; ++i) {
    TrialStep& s = steps.emplace_back();
    s.index = i;
    s.t_ms = i * kTickMs;
    s.joints[kBase] = 0.1;
    s.joints[kGripper] = close && i >= 6 ? 1.0 : 0.2;
    s.command = s.joints;
    s.truth = GroundTruth{32.0, 32.0, 1.0, std::nullopt};
  }
  return steps;
}

/// Makes a shard of `main` at `path`; with `done`, its cell holds the model
/// and both trials. `damage` runs on the finished shard (SQL), if given.
inline void MakeMergeShard(const std::string& main, const std::string& path, bool done,
                           const std::string& damage = "") {
  RemoveStore(path);
  {
    const db::Store m = db::Store::OpenReadOnly(main);
    db::Store s(path);
    db::ShardInfo info;
    info.uuid = "fuzz-shard";
    info.experiment_id = 1;
    info.main_path = main;
    info.host = "fuzz";
    info.pid = 1;
    std::vector<std::int64_t> pool;
    for (const DemoInfo& d : m.ListDemos()) pool.push_back(d.id);
    s.InitShard(m, info, pool);
    if (done) {
      auto claim = s.ClaimCell(1);
      const db::CellPlan plan =
          MergeRules().Plan(s.GetExperiment(1), claim->cell(), nullptr).value();
      const std::vector<DemoInfo> rows = m.ListDemos();
      const db::CellPlan split =
          MergeRules().Plan(s.GetExperiment(1), claim->cell(), &rows).value();
      ModelRecord model;
      model.hyper = plan.hyper;
      model.experiment_id = 1;
      model.train_demo_ids = *split.train;
      model.val_demo_ids = *split.val;
      model.test_demo_ids = *split.test;
      model.norm.std.fill(1.0);
      const nn::NetShape shape = nn::NetShape::From(model.hyper);
      model.weights.resize(static_cast<std::size_t>(nn::ParamLayout(shape).total));
      std::uint32_t x = 12345;
      for (float& w : model.weights) {
        x = x * 1664525u + 1013904223u;
        w = static_cast<float>(x >> 8) / 16777216.0f - 0.5f;
      }
      std::vector<nn::DemoData> data;
      for (const DemoInfo& d : rows) {
        nn::DemoData& dd = data.emplace_back();
        dd.id = d.id;
        dd.offset = d.offset;
        for (const FrameRecord& f : m.LoadFrames(d.id)) {
          dd.frames.push_back(f.frame);
          dd.joints.push_back(f.joints);
        }
      }
      nn::Evaluator eval(shape, model.hyper.history);
      auto mse = [&](const std::vector<std::int64_t>& ids) {
        std::vector<const nn::DemoData*> set;
        for (std::int64_t id : ids) {
          for (const nn::DemoData& d : data) {
            if (d.id == id) set.push_back(&d);
          }
        }
        return eval.Evaluate(model.weights, model.rep, model.norm, set);
      };
      model.train_mse = mse(model.train_demo_ids);
      model.val_mse = mse(model.val_demo_ids);
      model.test_mse = mse(model.test_demo_ids);
      const std::int64_t model_id = s.InsertModel(model, claim.get());
      for (std::size_t k = 0; k < plan.trials.size(); ++k) {
        TrialInfo t;
        t.model_id = model_id;
        t.experiment_id = 1;
        t.offset = plan.trials[k].offset;
        t.placement = PlacementLabel(t.offset);
        t.seed = plan.trials[k].seed;
        t.driver = "sim";
        t.scorer = "auto";
        t.bench = "bench:1";
        auto w = s.BeginTrial(t);
        const std::vector<TrialStep> steps = MergeSteps(k == 0);
        for (const TrialStep& st : steps) (void)w->AppendStep(st);
        const TrialScore score = ScoreTrial(steps);
        t.outcome = score.outcome;
        t.reason = score.reason;
        t.closures = score.closures;
        t.rule = SuccessRule{};
        t.judgement = score.judgement;
        t.behaviour = MeasureBehaviour(steps);
        (void)w->Finish(t);
      }
      claim->Finish();
    }
  }
  if (!damage.empty()) {
    db::Connection c(path, db::OpenMode::kReadWrite);
    c.Exec(damage);
  }
  Compact(path);
}

}  // namespace bc::fuzz
