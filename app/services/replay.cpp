#include "app/services/replay.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/common/error.hpp"
#include "app/common/inputs.hpp"
#include "drivers/sim/sim_world.hpp"
#include "engine/homing.hpp"
#include "engine/queued_sink.hpp"
#include "engine/safety.hpp"

namespace bc::app {
namespace {

constexpr int kToStartTicks = 80;  ///< 8 s to reach the demo's start pose

/// Every tick to the store: at once on a virtual clock, through a writer
/// thread on the wall clock (the loop never waits on the store's lock).
class StoreReplaySink final : public ReplaySink {
 public:
  StoreReplaySink(db::Store& store, std::int64_t id, bool queued) : store_(store), id_(id) {
    if (queued) {
      queue_ = std::make_unique<WriteQueue<ReplayTick>>(
          kWriteQueueCapacity, [this](const ReplayTick& t) { return Write(t); });
    }
  }
  Status Append(const ReplayTick& tick) override {
    ticks.push_back(tick);
    return queue_ ? queue_->Push(tick) : Write(tick);
  }
  /// Waits for every tick handed over; the first failed write, or ok.
  Status Drain() { return queue_ ? queue_->Drain() : fault_; }
  std::vector<ReplayTick> ticks;  ///< as handed over, for the comparison

 private:
  Status Write(const ReplayTick& t) {
    try {
      store_.AppendReplayTick(id_, t);
      return Status::Ok();
    } catch (const db::StoreError& e) {
      fault_ = Status::Fault(StatusCode::kStore, e.what());
      return fault_;
    }
  }
  db::Store& store_;
  std::int64_t id_;
  Status fault_;
  std::unique_ptr<WriteQueue<ReplayTick>> queue_;
};

std::vector<Joints> JointsOf(const std::vector<FrameRecord>& frames) {
  std::vector<Joints> out;
  out.reserve(frames.size());
  for (const FrameRecord& f : frames) out.push_back(f.joints);
  return out;
}

/// The demo's scene, as its config JSON and fields say.
sim::SimOptions SceneOf(const ReplayableDemo& d) {
  const DemoInfo& demo = d.demo;
  sim::SimOptions o;
  o.bench = d.bench;
  o.start_pose = demo.start_pose;
  try {
    const nlohmann::json j = nlohmann::json::parse(demo.config);
    o.camera_latency_ms = j.at("camera").value("latency_ms", 0);
  } catch (const nlohmann::json::exception&) {
    // A demo without a simulator's config: the defaults.
  }
  return o;
}

void RequireSimulated(const DemoInfo& demo) {
  if (demo.driver != "sim" && demo.driver != kRehearsalDriver) {
    throw CliError("demo " + std::to_string(demo.id) + " was recorded on " + demo.driver +
                   ", not in the simulator: replay it with --arm ssc32");
  }
}

/// Runs the replay on `arm` from where it is (the caller has put it at the
/// demo's start pose) and stores it with its report.
ReplayReport RunAndStore(db::Store& store, const DemoInfo& demo,
                         const std::vector<FrameRecord>& frames, Arm& arm, Camera& camera,
                         Clock& clock, ReplayInfo info,
                         const std::function<std::optional<GroundTruth>()>& truth,
                         const std::function<std::optional<GroundTruth>(const Joints&)>& truth_at,
                         const std::atomic<bool>* stop,
                         const std::function<void(const ReplayTick&)>& on_tick) {
  info.demo_id = demo.id;
  info.clock = clock.IsVirtual() ? "virtual" : "wall";
  info.id = store.BeginReplay(info);
  StoreReplaySink sink(store, info.id, !clock.IsVirtual());
  sink.ticks.reserve(frames.size());  // no allocation in the loop's ticks
  const ReplayRun run = ReplayJoints(arm, camera, clock, JointsOf(frames), sink, stop, on_tick);
  const Status written = sink.Drain();
  ReplayReport r;
  r.info = info;
  r.info.frame_count = static_cast<int>(sink.ticks.size());
  r.info.status = run.complete && written ? "complete" : "cut_short";
  r.info.fault = !run.status ? run.status.what() : (!written ? written.what() : "");
  r.info.late_ticks = run.late_ticks;
  r.info.worst_period_ms = run.worst_period_ms;
  r.compare = CompareReplay(frames, sink.ticks);
  if (truth) r.end = truth();
  if (truth_at) r.demo_end = truth_at(frames.back().joints);
  r.info.report = ReplayReportJson(r);
  store.FinishReplay(r.info);
  r.info = store.GetReplay(info.id);
  return r;
}

nlohmann::json TruthJson(const GroundTruth& t) {
  return {{"centre_x_px", t.centre_x}, {"centre_y_px", t.centre_y}, {"visible", t.visible}};
}

}  // namespace

std::string ReplayReportJson(const ReplayReport& r) {
  const ReplayComparison& c = r.compare;
  nlohmann::json j = {{"frames", c.frames},
                      {"joint_rms_rad", c.joint_rms},
                      {"rms_rad", c.rms_rad},
                      {"max_rad", c.max_rad},
                      {"max_joint", kJointNames[c.max_joint]},
                      {"max_frame", c.max_frame},
                      {"image_mean", c.image_mean},
                      {"image_worst", c.image_worst},
                      {"image_worst_frame", c.image_worst_frame},
                      {"image_first", c.image_first},
                      {"image_last", c.image_last}};
  if (r.end) j["end"] = TruthJson(*r.end);
  if (r.demo_end) j["demo_end"] = TruthJson(*r.demo_end);
  return j.dump();
}

std::string RenderReplayReport(const ReplayReport& r) {
  const ReplayInfo& i = r.info;
  const ReplayComparison& c = r.compare;
  char buf[512];
  std::string out;
  std::snprintf(buf, sizeof buf, "replay %lld of demo %lld (%s, %s clock): %d frames, %s%s%s\n",
                static_cast<long long>(i.id), static_cast<long long>(i.demo_id), i.driver.c_str(),
                i.clock.c_str(), i.frame_count, i.status.c_str(), i.fault.empty() ? "" : ": ",
                i.fault.c_str());
  out += buf;
  if (i.clock == "wall")
    out += "  loop: " + LoopTiming(i.late_ticks.value_or(0), i.worst_period_ms) + "\n";
  std::snprintf(buf, sizeof buf,
                "  joint tracking (read back vs the demo's, %d frames): RMS %.4f rad, max %.4f rad "
                "(%s, frame %d)\n   per joint RMS:",
                c.frames, c.rms_rad, c.max_rad, std::string(kJointNames[c.max_joint]).c_str(),
                c.max_frame);
  out += buf;
  for (int j = 0; j < kJointCount; ++j) {
    std::snprintf(buf, sizeof buf, " %s %.4f", std::string(kJointNames[j]).c_str(), c.joint_rms[j]);
    out += buf;
  }
  std::snprintf(buf, sizeof buf,
                "\n  image difference (mean |replay - demo| per byte, 0..255): mean %.2f, worst "
                "%.2f (frame %d), first %.2f, last %.2f\n",
                c.image_mean, c.image_worst, c.image_worst_frame, c.image_first, c.image_last);
  out += buf;
  if (r.end) {
    std::snprintf(buf, sizeof buf, "  plant at the end: centre (%.1f, %.1f) px, %.0f%% visible",
                  r.end->centre_x, r.end->centre_y, 100.0 * r.end->visible);
    out += buf;
    if (r.demo_end) {
      std::snprintf(buf, sizeof buf,
                    "; at the demo's last pose in this scene (%.1f, %.1f) px, %.0f%% visible",
                    r.demo_end->centre_x, r.demo_end->centre_y, 100.0 * r.demo_end->visible);
      out += buf;
    }
    out += "\n";
  }
  return out;
}

ReplayableDemo LoadReplayable(const db::Store& store, std::int64_t demo_id) {
  ReplayableDemo d;
  d.demo = store.GetDemo(demo_id);  // "no demo 12"
  d.frames = store.LoadFrames(demo_id);
  if (d.frames.empty())
    throw CliError("demo " + std::to_string(demo_id) + " has no frames to replay");
  for (const FrameRecord& f : d.frames) {
    if (!AllFinite(f.joints)) {
      throw CliError("demo " + std::to_string(demo_id) + " frame " + std::to_string(f.index) +
                     ": joints are not finite; it cannot be replayed");
    }
  }
  d.bench = ParseBench(d.demo.bench.empty() ? "randomised" : d.demo.bench);
  return d;
}

ReplayReport ReplayInSim(db::Store& store, const ReplayableDemo& d,
                         std::optional<std::uint64_t> seed, const std::atomic<bool>* stop) {
  RequireSimulated(d.demo);
  VirtualClock clock;
  sim::SimWorld world(d.demo.offset, seed.value_or(d.demo.seed), clock, SceneOf(d));
  ReplayInfo info;
  info.driver = "sim";
  info.seed = world.seed();
  info.config = world.ConfigJson();
  return RunAndStore(
      store, d.demo, d.frames, world.arm(), world.camera(), clock, info,
      [&world] { return std::optional<GroundTruth>(world.Truth()); },
      [&world](const Joints& q) { return std::optional<GroundTruth>(world.TruthAt(q)); }, stop, {});
}

ReplayReport ReplayInRehearsal(db::Store& store, rehearsal::RehearsalRig& rig,
                               const ReplayableDemo& d, std::optional<std::uint64_t> seed,
                               const RigLog& log, const std::atomic<bool>* stop) {
  RequireSimulated(d.demo);
  rig.PlaceScene(d.demo.offset, seed.value_or(d.demo.seed), d.bench);
  if (const Status ready = ReadyArm(rig, stop, log, 15.0, d.frames.front().joints); !ready) {
    throw CliError("replay: the arm is not ready: " + ready.what());
  }
  ReplayInfo info;
  info.driver = kRehearsalDriver;
  info.seed = seed.value_or(d.demo.seed);
  info.config = rig.ConfigJson();
  WallClock clock;
  return RunAndStore(
      store, d.demo, d.frames, *rig.driver(), rig.camera(), clock, info,
      [&rig] { return std::optional<GroundTruth>(rig.Truth()); },
      [&rig](const Joints& q) { return std::optional<GroundTruth>(rig.TruthAt(q)); }, stop, {});
}

ReplayReport ReplayOnArm(db::Store& store, const ReplayableDemo& d, Arm& arm, Camera& camera,
                         const std::string& driver, const std::string& config,
                         const std::function<std::optional<GroundTruth>()>& truth,
                         const std::atomic<bool>* stop,
                         const std::function<void(const ReplayTick&)>& on_tick) {
  WallClock to_start;
  const HomeResult h = DriveTo(arm, to_start, d.frames.front().joints, kToStartTicks,
                               [stop] { return stop != nullptr && stop->load(); });
  if (h.cancelled) throw CliError("replay: interrupted on the way to the demo's start pose");
  if (!h.status) throw CliError("replay: on the way to the demo's start pose: " + h.status.what());
  if (h.worst_rad > kArrivedRad) {
    throw CliError("replay: the arm did not reach the demo's start pose (" +
                   std::string(kJointNames[h.worst_joint]) + " " + std::to_string(h.worst_rad) +
                   " rad off)");
  }
  ReplayInfo info;
  info.driver = driver;
  info.config = config;
  WallClock clock;
  return RunAndStore(store, d.demo, d.frames, arm, camera, clock, info, truth, {}, stop, on_tick);
}

}  // namespace bc::app
