#include "app/services/recording.hpp"

#include "app/common/cost_meter.hpp"
#include "app/common/error.hpp"
#include "app/services/benches.hpp"
#include "app/services/provenance.hpp"
#include "app/services/timed.hpp"
#include "drivers/sim/sim_world.hpp"
#include "engine/clock.hpp"
#include "engine/queued_sink.hpp"

namespace bc::app {

std::vector<DemoInfo> CollectSimDemos(db::Store& store, int count, const PlacementPlan& plan,
                                      std::uint64_t seed,
                                      const std::function<void(const CollectProgress&)>& progress,
                                      const std::atomic<bool>* stop, const sim::Bench& bench,
                                      int camera_latency_ms, sim::SimOperator op) {
  if (count < 1) throw CliError("--count must be at least 1");
  const CostScope cost(Cost::kPool);
  const std::string bench_id = RecordBench(store, bench);
  sim::SimOptions options;
  options.bench = bench;
  options.camera_latency_ms = camera_latency_ms;
  std::vector<DemoInfo> out;
  for (int i = 0; i < count; ++i) {
    if (stop != nullptr && stop->load()) break;
    const std::uint64_t demo_seed = DeriveSeed(seed, static_cast<std::uint64_t>(i));
    VirtualClock clock;
    sim::SimWorld world(plan.OffsetFor(i), demo_seed, clock, options);
    const std::unique_ptr<Teleop> expert = sim::MakeSimOperator(op, world, demo_seed);
    DemoInfo info;
    info.bench = bench_id;
    info.offset = world.offset();
    info.placement = PlacementLabel(info.offset);
    info.start_pose = world.StartPose();
    info.operator_name = sim::SimOperatorDemoName(op);
    info.source = op == sim::SimOperator::kScripted ? kSourceSimScripted : kSourceSimOperator;
    info.clock = "virtual";
    info.driver = "sim";
    info.started_ms = UnixMsNow();
    info.seed = demo_seed;
    info.config = world.ConfigJson();
    info.notes = expert->Describe();
    // Simulated demos are regenerated from their seed: batch the commits.
    auto writer = store.BeginDemo(info, db::FlushPolicy::kBatched);
    info.id = writer->id();
    TimedCamera camera(world.camera(), Cost::kPoolRender);
    TimedDemoSink sink(*writer);
    RecordResult r = RecordDemo(world.arm(), camera, *expert, clock, info, sink, {}, stop);
    if (writer->store_fault()) {
      // The writer has recorded the cause on this demo (or removed it when
      // it kept no frame); the store takes nothing more, so stop here.
      const db::StoreError fault = *writer->store_fault();
      writer.reset();
      throw db::StoreError(fault.what() + std::string("; stopped after ") +
                               std::to_string(out.size()) + " of " + std::to_string(count) +
                               " demos, which are kept",
                           fault.problem());
    }
    out.push_back(r.info);
    if (CostMeter* meter = ActiveCostMeter()) ++meter->demos;
    if (progress) progress({i + 1, count, r.info});
  }
  return out;
}

RecordResult RecordDemoToStore(db::Store& store, Arm& arm, Camera& camera, Teleop& teleop,
                               Clock& clock, DemoInfo info, const RecordOptions& options,
                               const std::atomic<bool>* stop) {
  Joints start{};
  if (arm.Read(start)) info.start_pose = start;
  info.started_ms = UnixMsNow();
  if (info.clock.empty()) info.clock = clock.IsVirtual() ? "virtual" : "wall";
  auto writer = store.BeginDemo(info, db::FlushPolicy::kEveryFrame);
  info.id = writer->id();
  RecordResult r;
  if (clock.IsVirtual()) {
    // Nothing waits on the simulator's ticks: commit in the loop.
    r = RecordDemo(arm, camera, teleop, clock, info, *writer, options, stop);
  } else {
    // The 10 Hz loop never waits on the store's write lock: a writer thread
    // commits what the loop hands over.
    QueuedDemoSink queued(*writer);
    r = RecordDemo(arm, camera, teleop, clock, info, queued, options, stop);
    r.info.frame_count = queued.written();  // handed over and stored
  }
  r.info.id = info.id;
  return r;
}

}  // namespace bc::app
