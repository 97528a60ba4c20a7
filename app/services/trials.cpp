#include "app/services/trials.hpp"

#include <memory>

#include "app/common/cost_meter.hpp"
#include "app/common/error.hpp"
#include "app/services/benches.hpp"
#include "app/services/provenance.hpp"
#include "engine/recorder.hpp"
#include "app/services/timed.hpp"
#include "drivers/sim/sim_world.hpp"
#include "engine/clock.hpp"
#include "engine/nn/policy.hpp"
#include "engine/queued_sink.hpp"
#include "engine/trial_rules.hpp"

namespace bc::app {

Status LearnedPolicy::Act(const Frame& newest, const Joints& current, Joints& target) {
  const CostScope cost(Cost::kTrialPolicy);
  return policy_.Step(newest, current, target);
}

TrialResult RunSimTrialAndStore(db::Store& store, const ModelRecord& model,
                                const SimTrialRequest& request, const std::atomic<bool>* abort) {
  const CostScope cost(Cost::kTrial);
  sim::SimOptions sim_options;
  sim_options.bench = request.bench ? *request.bench : BenchOfModel(store, model);
  sim_options.camera_latency_ms = request.camera_latency_ms;
  const std::string bench_id = RecordBench(store, sim_options.bench);
  VirtualClock clock;
  sim::SimWorld world(request.offset, request.seed, clock, sim_options);
  std::unique_ptr<LearnedPolicy> policy;
  try {
    policy = std::make_unique<LearnedPolicy>(model);
  } catch (const std::invalid_argument& e) {
    throw CliError("model " + std::to_string(model.id) + ": " + e.what());
  }
  GroundTruthJudge judge([&world] { return world.Truth(); });
  TrialInfo info;
  info.model_id = request.model_id;
  info.experiment_id = request.experiment_id;
  info.offset = world.offset();
  info.placement = PlacementLabel(info.offset);
  info.driver = "sim";
  info.clock = "virtual";
  info.started_ms = UnixMsNow();
  info.seed = request.seed;
  info.bench = bench_id;
  info.notes = "code " + CodeVersion();
  if (request.camera_latency_ms > 0) {
    info.notes += "; camera latency " + std::to_string(request.camera_latency_ms) + " ms";
  }
  auto writer = store.BeginTrial(info, db::FlushPolicy::kBatched);
  info.id = writer->id();
  TrialOptions options = request.options;
  options.store_frames = request.store_frames;
  TimedCamera camera(world.camera(), Cost::kTrialRender);
  TimedTrialSink sink(*writer);
  TrialResult r = RunTrial(world.arm(), camera, *policy, judge, clock, info, sink, options, abort);
  if (CostMeter* meter = ActiveCostMeter()) ++meter->trials;
  if (writer->store_fault()) {
    // Recorded on the trial (aborted, not scored) or removed; stop the caller.
    const db::StoreError fault = *writer->store_fault();
    writer.reset();
    throw fault;
  }
  r.info.id = info.id;
  return r;
}

TrialResult RunTrialAndStore(db::Store& store, const ModelRecord& model, Arm& arm, Camera& camera,
                             Clock& clock, Judge& judge, TrialInfo info,
                             const TrialOptions& options, const std::atomic<bool>* abort) {
  std::unique_ptr<LearnedPolicy> policy;
  try {
    policy = std::make_unique<LearnedPolicy>(model);
  } catch (const std::invalid_argument& e) {
    throw CliError("model " + std::to_string(model.id) + ": " + e.what());
  }
  info.model_id = model.id;
  info.started_ms = UnixMsNow();
  info.notes += (info.notes.empty() ? "code " : "; code ") + CodeVersion();
  if (info.clock.empty()) info.clock = clock.IsVirtual() ? "virtual" : "wall";
  auto writer = store.BeginTrial(info, db::FlushPolicy::kEveryFrame);
  info.id = writer->id();
  TrialResult r;
  if (clock.IsVirtual()) {
    r = RunTrial(arm, camera, *policy, judge, clock, info, *writer, options, abort);
  } else {
    // The 10 Hz loop never waits on the store's write lock (QueuedTrialSink).
    QueuedTrialSink queued(*writer);
    r = RunTrial(arm, camera, *policy, judge, clock, info, queued, options, abort);
    r.info.step_count = queued.written();  // handed over and stored
  }
  r.info.id = info.id;
  return r;
}

}  // namespace bc::app
