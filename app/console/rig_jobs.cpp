// The rig worker's jobs, on its thread (rig_worker.hpp): recording a demo by
// keyboard, gamepad or the scripted expert, a series of trials with its
// placement waits and scoring, and moving the arm home.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>

#include "app/console/rig_worker.hpp"
#include "app/console/sim_scene.hpp"
#include "app/services/benches.hpp"
#include "app/services/provenance.hpp"
#include "app/services/recording.hpp"
#include "app/services/replay.hpp"
#include "app/services/trials.hpp"
#include "app/sweep/console_work.hpp"
#include "drivers/sim/expert_teleop.hpp"
#include "drivers/sim/sim_world.hpp"
#include "engine/clock.hpp"
#include "engine/homing.hpp"
#include "engine/judge.hpp"
#include "engine/safety.hpp"
#include "engine/trial_rules.hpp"

namespace bc::app::console {

namespace {
DemoInfo BaseDemo(double offset, const std::string& driver) {
  DemoInfo info;
  info.offset = offset;
  info.placement = PlacementLabel(offset);
  info.driver = driver;
  info.operator_name = "console";
  return info;
}
}  // namespace

void RigWorker::Record(const Job& job) {
  keyboard_.Reset();
  RecordOptions options;
  ClosureDetector closures;
  std::function<std::optional<GroundTruth>()> truth;  // the simulator's; none on the arm
  options.on_tick = [this, &closures, &truth](const FrameRecord& f) {
    Publish(&f.frame, &f.joints);
    const bool closed = closures.Update(f.joints[kGripper]);
    const std::optional<GroundTruth> now = closed && truth ? truth() : std::nullopt;
    std::lock_guard lock(mutex_);
    status_.ticks = f.index + 1;
    if (!closed) return;
    ++status_.closures;
    if (now && IsCentred(*now)) ++status_.centred_closures;
  };
  RecordResult r;
  if (hardware_) {
    if (!Engage(*hw_arm_)) return;
    DemoInfo info = BaseDemo(job.offset, hardware_->driver);
    info.clock = "wall";
    info.config = hardware_->config;
    if (hardware_->place_scene) {
      info.seed = NextSeed();
      info.bench = RecordBench(store_, job.bench.value());
      info.config = hardware_->place_scene(job.offset, info.seed, job.bench.value());
    }
    info.notes = keyboard_.Describe();
    WallClock clock;
    r = RecordDemoToStore(store_, *hw_arm_, *hardware_->camera, keyboard_, clock, info, options,
                          &stop_);
  } else {
    const std::uint64_t seed = NextSeed();
    auto scene = std::make_unique<SimScene>(job.offset, seed, std::make_unique<WallClock>(),
                                            job.bench.value());
    if (!Engage(scene->arm)) return;
    {
      std::lock_guard lock(mutex_);
      status_.centred_closures = 0;
    }
    truth = [&world = scene->world]() -> std::optional<GroundTruth> { return world.Truth(); };
    DemoInfo info = BaseDemo(job.offset, "sim");
    info.clock = "wall";  // the operator drives the simulator in real time
    info.seed = seed;
    info.bench = RecordBench(store_, scene->world.options().bench);  // the scene's bench
    info.config = scene->world.ConfigJson();
    info.notes = keyboard_.Describe();
    r = RecordDemoToStore(store_, scene->arm, scene->world.camera(), keyboard_, *scene->clock, info,
                          options, &stop_);
    EndSimJob(std::move(scene));
  }
  if (r.info.id != 0) {
    // Who drove it is known only now: the keys, the gamepad or both.
    try {
      store_.SetDemoSource(r.info.id, keyboard_.Source());
      r.info.source = keyboard_.Source();
    } catch (const db::StoreError& e) {
      if (r.status) r.status = bc::Status::Fault(StatusCode::kStore, e.what());
    }
  }
  std::lock_guard lock(mutex_);
  status_.last_demo = r.info;
  status_.last_demo_closures = status_.closures;
  status_.last_demo_centred = status_.centred_closures;
  status_.last_demo_end = std::chrono::steady_clock::now();
  if (!r.status) SetFaultLocked(r.status);
  ++status_.store_version;
}

void RigWorker::Expert(const Job& job) {
  const std::uint64_t seed = NextSeed();
  auto scene = std::make_unique<SimScene>(job.offset, seed, std::make_unique<SharedVirtualClock>(),
                                          job.bench.value());
  if (!Engage(scene->arm)) return;
  sim::ExpertTeleop expert(scene->world, seed);
  DemoInfo info = BaseDemo(job.offset, "sim");
  info.operator_name = "expert-sim";
  info.source = kSourceSimOperator;
  info.clock = "virtual";
  info.seed = seed;
  info.bench = RecordBench(store_, scene->world.options().bench);  // the scene's bench
  info.config = scene->world.ConfigJson();
  info.notes = expert.Describe();
  RecordOptions options;
  ClosureDetector closures;
  {
    std::lock_guard lock(mutex_);
    status_.centred_closures = 0;
  }
  options.on_tick = [this, &closures, &world = scene->world](const FrameRecord& f) {
    Publish(&f.frame, &f.joints);
    keyboard_.PollGamepad();  // the expert reads no teleop: the gamepad's e-stop still stops it
    const bool closed = closures.Update(f.joints[kGripper]);
    const bool centred = closed && IsCentred(world.Truth());
    std::lock_guard lock(mutex_);
    status_.ticks = f.index + 1;
    status_.closures += closed;
    status_.centred_closures += centred;
  };
  const RecordResult r = RecordDemoToStore(store_, scene->arm, scene->world.camera(), expert,
                                           *scene->clock, info, options, &stop_);
  EndSimJob(std::move(scene));
  std::lock_guard lock(mutex_);
  status_.last_demo = r.info;
  status_.last_demo_closures = status_.closures;
  status_.last_demo_centred = status_.centred_closures;
  status_.last_demo_end = std::chrono::steady_clock::now();
  if (!r.status) SetFaultLocked(r.status);
  ++status_.store_version;
}

void RigWorker::Series(const Job& job) {
  {
    std::lock_guard lock(mutex_);
    status_.series_total = job.count;
    status_.series_run = 0;
    status_.series = {};
    status_.series_offset = job.offset;
  }
  for (int i = 0; i < job.count; ++i) {
    if (i > 0 && hardware_ && !AwaitPlacement()) break;
    bool faulted = false;
    const std::optional<TrialOutcome> outcome = Trial(job, faulted);
    if (!outcome) break;
    {
      std::lock_guard lock(mutex_);
      status_.series.Add(*outcome);
      ++status_.series_run;
    }
    // `a` ends the series with its trial, a stop or a fault for good.
    if (faulted || abort_ || latched_ || quit_) break;
  }
}

bool RigWorker::AwaitPlacement() {
  std::unique_lock lock(mutex_);
  status_.awaiting_placement = true;
  continue_ = false;
  const auto done = [&] { return continue_ || abort_ || quit_ || latched_; };
  while (!done()) {
    // The live view and the gamepad's e-stop while the operator places the plant.
    lock.unlock();
    keyboard_.PollGamepad();
    Frame frame;
    Joints joints{};
    const bool read = hw_arm_->Read(joints).ok();
    const bool grab = hardware_->camera->Grab(frame).ok();
    Publish(grab ? &frame : nullptr, read ? &joints : nullptr);
    lock.lock();
    wake_.wait_for(lock, std::chrono::milliseconds(kTickMs), done);
  }
  status_.awaiting_placement = false;
  const bool go = continue_ && !abort_ && !quit_ && !latched_;
  continue_ = false;
  return go;
}

std::optional<TrialOutcome> RigWorker::Trial(const Job& job, bool& faulted) {
  const ModelRecord model = store_.GetModel(job.model_id);
  TrialOptions options;
  options.estop = &estop_;
  const auto start = std::chrono::steady_clock::now();
  {
    std::lock_guard lock(mutex_);
    status_.trial_steps = options.steps;
  }
  options.on_step = [&](const TrialStep& step, const Frame& frame, int closures) {
    Publish(&frame, &step.joints);
    keyboard_.PollGamepad();
    {
      std::lock_guard lock(mutex_);
      status_.ticks = step.index + 1;
      status_.closures = closures;
    }
    // The sim runs on a virtual clock; pacing it to the wall clock lets the
    // operator watch the 10 s trial as it would happen on the arm.
    if (sim() && job.paced) {
      std::this_thread::sleep_until(start + std::chrono::milliseconds(kTickMs) * (step.index + 1));
    }
  };
  TrialResult r;
  TrialInfo info;
  info.offset = job.offset;
  info.placement = PlacementLabel(job.offset);
  // A trial of a model of the console's work belongs to that experiment.
  info.experiment_id = ConsoleExperimentOf(store_, model);
  if (hardware_) {
    if (!Engage(*hw_arm_)) return std::nullopt;
    OperatorJudge judge([this] {
      std::unique_lock lock(mutex_);
      status_.awaiting_score = true;
      score_.reset();
      const auto answered = [&] { return score_.has_value() || quit_.load(); };
      while (!answered()) {
        lock.unlock();
        keyboard_.PollGamepad();
        lock.lock();
        wake_.wait_for(lock, std::chrono::milliseconds(kTickMs), answered);
      }
      status_.awaiting_score = false;
      return score_.value_or(false);
    });
    info.driver = hardware_->driver;
    info.clock = "wall";             // steps are committed by a writer thread, off the loop
    info.notes = hardware_->config;  // which calibration (hash) drove the arm
    if (hardware_->place_scene) {
      info.seed = job.seed.value_or(NextSeed());
      const sim::Bench bench = BenchOfModel(store_, model);
      info.bench = RecordBench(store_, bench);
      hardware_->place_scene(job.offset, info.seed, bench);
    }
    WallClock clock;
    r = RunTrialAndStore(store_, model, *hw_arm_, *hardware_->camera, clock, judge, info, options,
                         &abort_);
  } else {
    // The worker builds the sim trial's scene itself (as RunSimTrialAndStore
    // does) so that the stop reaches its arm through a component.
    info.seed = job.seed ? *job.seed : NextSeed();
    info.driver = "sim";
    info.clock = "virtual";  // paced for the operator to watch, but never late
    // On the bench the model was taught on, as `bcstation trial` does.
    const sim::Bench bench = BenchOfModel(store_, model);
    info.bench = RecordBench(store_, bench);
    auto scene = std::make_unique<SimScene>(job.offset, info.seed,
                                            std::make_unique<SharedVirtualClock>(), bench);
    if (!Engage(scene->arm)) return std::nullopt;
    GroundTruthJudge judge([&world = scene->world] { return world.Truth(); });
    r = RunTrialAndStore(store_, model, scene->arm, scene->world.camera(), *scene->clock, judge,
                         info, options, &abort_);
    EndSimJob(std::move(scene));
  }
  std::lock_guard lock(mutex_);
  status_.last_trial = r.info;
  if (!r.status) SetFaultLocked(r.status);
  ++status_.store_version;
  if (r.info.id == 0) return std::nullopt;  // nothing stored: the trial never ran
  faulted = !r.status;
  return r.info.outcome;
}

void RigWorker::HomeArm() {
  if (!hardware_) {
    std::lock_guard lock(mutex_);
    placement_changed_ = true;  // a fresh scene: the sim arm is back at its start pose
    return;
  }
  ArmComponent& arm = *hw_arm_;
  if (!Engage(arm)) return;
  auto fail = [this](const std::string& why) {
    std::lock_guard lock(mutex_);
    status_.fault = "home: " + why;
  };
  bool confirmed = false;
  {
    std::lock_guard lock(mutex_);
    std::swap(confirmed, bring_up_confirmed_);
  }
  if (hardware_->needs_bring_up && hardware_->needs_bring_up()) {
    if (!confirmed || !hardware_->bring_up)
      return fail("servos off; Home asks before they come up");
    const bc::Status up = hardware_->bring_up([this] { return latched_.load() || abort_.load(); });
    if (up.code() == StatusCode::kEstop || latched_) return;
    if (!up) return fail(up.what());
  }
  WallClock clock;
  const HomeResult h = DriveTo(
      arm, clock, sim::kStartPose, 60,
      [this] {
        keyboard_.PollGamepad();
        return abort_.load();
      },
      [this](const Joints& next) { Publish(nullptr, &next); });
  if (h.cancelled || abort_ || latched_) return;  // stopped: the latch already holds the arm
  if (!h.status) return fail(h.status.what());
  // What it reached, read back (QP: the commanded pulse, not a measured angle).
  if (!h.arrived) Publish(nullptr, &h.reached);
  std::lock_guard lock(mutex_);
  char buf[160];
  if (h.worst_rad <= kArrivedRad) {
    std::snprintf(
        buf, sizeof buf,
        "home: at the start pose (commanded pulses read back, within %.2f rad; not measured)",
        kArrivedRad);
  } else {
    std::snprintf(buf, sizeof buf,
                  "home: NOT at the start pose: %s %.2f rad off (commanded pulses read back)",
                  std::string(kJointNames[h.worst_joint]).c_str(), h.worst_rad);
  }
  status_.notice = buf;
}

void RigWorker::Replay(const Job& job) {
  const std::int64_t demo_id = job.model_id;
  const ReplayableDemo d = LoadReplayable(store_, demo_id);
  const DemoInfo& demo = d.demo;
  const auto on_tick = [this](const ReplayTick& t) {
    Publish(&t.frame, &t.read);
    std::lock_guard lock(mutex_);
    status_.ticks = t.index + 1;
  };
  ReplayReport r;
  if (hardware_) {
    if (!Engage(*hw_arm_)) return;
    std::string config = hardware_->config;
    if (hardware_->place_scene) {
      // A rehearsal: the plant where the demo had it.
      config = hardware_->place_scene(demo.offset, demo.seed, d.bench);
    }
    r = ReplayOnArm(store_, d, *hw_arm_, *hardware_->camera, hardware_->driver, config, {}, &abort_,
                    on_tick);
  } else {
    // The demo's own scene, on the wall clock for the operator to watch.
    auto scene =
        std::make_unique<SimScene>(demo.offset, demo.seed, std::make_unique<WallClock>(), d.bench);
    if (!Engage(scene->arm)) return;
    sim::SimWorld& world = scene->world;
    r = ReplayOnArm(
        store_, d, scene->arm, world.camera(), "sim", world.ConfigJson(),
        [&world] { return std::optional<GroundTruth>(world.Truth()); }, &abort_, on_tick);
    EndSimJob(std::move(scene));
  }
  std::lock_guard lock(mutex_);
  ++status_.store_version;
  char buf[200];
  std::snprintf(buf, sizeof buf, "replay %lld of demo %lld %s: RMS %.3f rad, image diff %.1f",
                static_cast<long long>(r.info.id), static_cast<long long>(demo_id),
                r.info.status.c_str(), r.compare.rms_rad, r.compare.image_mean);
  status_.notice = buf;
  if (r.info.status != "complete" && !latched_) status_.fault = "replay: " + r.info.fault;
}

}  // namespace bc::app::console
