// The 10 Hz loops on the wall clock while training takes every core (issue
// 22; bcstation bench --only loop). The recording loop (each frame committed
// to a store as the console records it) and a closed-loop trial run in the
// simulator behind a WallClock, beside a training job on every core. The
// run is made twice, side by side on the same machine: "before", training
// and loop at the scheduling they inherit; "after", the trainer's threads
// behind every normal thread (SCHED_BATCH nice 19, nn::TrainOptions::
// background) and the loop at SCHED_FIFO where permitted (LoopPriority).
// Between them, "trainers_lowered": the trainer lowered but the loop at normal
// priority, which is what a user without the right to real-time scheduling
// gets. It measures; it asserts nothing.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <optional>
#include <thread>
#include <vector>

#include "app/bench/bench.hpp"
#include "app/services/benches.hpp"
#include "app/services/recording.hpp"
#include "app/services/trials.hpp"
#include "drivers/sim/sim_world.hpp"
#include "engine/clock.hpp"
#include "engine/judge.hpp"
#include "engine/nn/network.hpp"
#include "engine/nn/policy.hpp"
#include "engine/nn/synthetic.hpp"
#include "engine/nn/thread_priority.hpp"
#include "engine/nn/trainer.hpp"
#include "engine/trial_runner.hpp"

namespace bc::app {

namespace {

using Steady = std::chrono::steady_clock;

double MsBetween(Steady::time_point a, Steady::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

/// A 10 Hz wall clock that notes when each tick began. Memory for `ticks`
/// ticks is allocated up front, so the loop does not allocate for it.
class TickLog final : public Clock {
 public:
  explicit TickLog(int ticks) { starts_.reserve(static_cast<std::size_t>(ticks) + 1); }
  std::int64_t NowMs() const override { return inner_.NowMs(); }
  bool WaitNextTick() override {
    const bool on_time = inner_.WaitNextTick();
    if (starts_.size() < starts_.capacity()) starts_.push_back(Steady::now());
    return on_time;
  }
  void Restart() override {
    inner_.Restart();
    starts_.clear();
  }
  bool IsVirtual() const override { return false; }
  int LateTicks() const override { return inner_.LateTicks(); }
  std::optional<double> WorstPeriodMs() const override { return inner_.WorstPeriodMs(); }
  const std::vector<Steady::time_point>& starts() const { return starts_; }
  int late() const { return inner_.LateTicks(); }

 private:
  WallClock inner_;
  std::vector<Steady::time_point> starts_;
};

/// A camera that notes when its last frame was taken: the frame's age is
/// the time from then to the end of the tick that acts on it.
class StampedCamera final : public Camera {
 public:
  explicit StampedCamera(Camera& inner) : inner_(inner) {}
  Status Grab(Frame& out) override {
    const Status s = inner_.Grab(out);
    grabbed_ = Steady::now();
    return s;
  }
  std::string Describe() const override { return inner_.Describe(); }
  Steady::time_point grabbed() const { return grabbed_; }

 private:
  Camera& inner_;
  Steady::time_point grabbed_{};
};

/// The operator's stick, scripted: the base swings slowly, nothing ends the
/// demo (it runs to its tick cap).
class SwingTeleop final : public Teleop {
 public:
  Status Poll(TeleopCommand& out) override {
    out = {};
    out.velocity[0] = 0.3 * std::sin(0.05 * tick_++);
    return {};
  }
  std::string Describe() const override { return "bench swing"; }

 private:
  int tick_ = 0;
};

/// An untrained cnn4-lstm: the same work per step as a trained one.
class NullTrialSink final : public TrialSink {
 public:
  Status AppendStep(const TrialStep&) override { return {}; }
  Status Finish(const TrialInfo&) override { return {}; }
};

/// Training on every core until destroyed, as the console's training worker
/// does (its thread lowered too when `background`).
class TrainingLoad {
 public:
  TrainingLoad(const nn::TrainSet& set, int threads, bool background) {
    thread_ = std::thread([this, &set, threads, background] {
      scheduling_ = background ? nn::LowerThisThreadForTraining() : nn::ThisThreadScheduling();
      ready_ = true;
      nn::TrainOptions o;
      o.threads = threads;
      o.background = background;
      o.min_steps = 1000000;  // one long run; cancelled at the end
      while (!cancel_) {
        try {
          nn::Train(
              set, o, [this](const nn::TrainProgress&) { ++batches_; }, &cancel_);
        } catch (const nn::TrainingCancelled&) {
        }
      }
    });
    // Measure only once training is under way.
    const auto until = Steady::now() + std::chrono::seconds(60);
    while ((!ready_ || batches_ < 3) && Steady::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  ~TrainingLoad() {
    cancel_ = true;
    thread_.join();
  }
  TrainingLoad(const TrainingLoad&) = delete;
  TrainingLoad& operator=(const TrainingLoad&) = delete;
  long batches() const { return batches_; }
  /// Written by the training thread before its first batch.
  std::string scheduling() const { return ready_ ? scheduling_ : std::string("not started"); }

 private:
  std::atomic<bool> cancel_{false};
  std::atomic<long> batches_{0};
  std::atomic<bool> ready_{false};  // scheduling_ is written
  std::string scheduling_;
  std::thread thread_;
};

double Percentile(std::vector<double> v, int pct) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, v.size() * static_cast<std::size_t>(pct) / 100)];
}

nlohmann::json Timing(const TickLog& clock, const std::vector<double>& ages,
                      const std::string& scheduling) {
  std::vector<double> periods;
  for (std::size_t i = 1; i < clock.starts().size(); ++i) {
    periods.push_back(MsBetween(clock.starts()[i - 1], clock.starts()[i]));
  }
  const double p99 = Percentile(periods, 99);
  // The clock counts a tick late when it starts more than 10 ms after it was
  // due, whether the work overran or the scheduler woke the loop late, once
  // for every tick slot it missed.
  const auto long_periods =
      std::count_if(periods.begin(), periods.end(), [](double ms) { return ms > 110.0; });
  return {
      {"ticks", clock.starts().size()},
      {"period_ms_p50", Percentile(periods, 50)},
      {"period_ms_p99", p99},
      {"period_ms_max", periods.empty() ? 0.0 : *std::max_element(periods.begin(), periods.end())},
      {"late_ticks", clock.late()},
      {"periods_over_110ms", long_periods},
      {"frame_age_ms_p50", Percentile(ages, 50)},
      {"frame_age_ms_p99", Percentile(ages, 99)},
      {"frame_age_ms_max", ages.empty() ? 0.0 : *std::max_element(ages.begin(), ages.end())},
      {"loop_scheduling", scheduling},
      {"goal_met", clock.late() == 0 && long_periods == 0 && std::abs(p99 - 100.0) <= 5.0}};
}

nlohmann::json RecordOnWallClock(db::Store& store, const std::string& bench_id, int ticks,
                                 bool realtime) {
  TickLog clock(ticks);
  sim::SimOptions so;
  so.bench = sim::Bench::FromSeed(sim::kDefaultBenchSeed);
  sim::SimWorld world(-1.0, 7, clock, so);
  StampedCamera camera(world.camera());
  SwingTeleop teleop;
  std::vector<double> ages;
  ages.reserve(static_cast<std::size_t>(ticks));
  RecordOptions options;
  options.max_ticks = ticks;
  options.realtime = realtime;
  options.on_tick = [&](const FrameRecord&) {
    if (ages.size() < ages.capacity()) ages.push_back(MsBetween(camera.grabbed(), Steady::now()));
  };
  DemoInfo info;
  info.bench = bench_id;
  info.offset = world.offset();
  info.placement = "left";
  info.operator_name = "bench";
  info.driver = "sim";
  info.seed = 7;
  info.config = world.ConfigJson();
  info.notes = "bench --only loop";
  const RecordResult r =
      RecordDemoToStore(store, world.arm(), camera, teleop, clock, info, options);
  nlohmann::json out = Timing(clock, ages, r.loop_scheduling);
  out["frames_stored"] = r.info.frame_count;
  // Frames go to the store through a writer thread: the loop only hands over.
  out["longest_append_ms"] = r.longest_append_ms;
  return out;
}

nlohmann::json TrialOnWallClock(const ModelRecord& model, int steps, bool realtime) {
  TrialOptions options;
  options.steps = steps;
  TickLog clock(options.steps);
  sim::SimOptions so;
  so.bench = sim::Bench::FromSeed(sim::kDefaultBenchSeed);
  sim::SimWorld world(1.0, 11, clock, so);
  StampedCamera camera(world.camera());
  LearnedPolicy policy(model);
  GroundTruthJudge judge([&world] { return world.Truth(); });
  NullTrialSink sink;
  std::vector<double> ages;
  ages.reserve(static_cast<std::size_t>(options.steps));
  options.realtime = realtime;
  options.on_step = [&](const TrialStep&, const Frame&, int) {
    if (ages.size() < ages.capacity()) ages.push_back(MsBetween(camera.grabbed(), Steady::now()));
  };
  TrialInfo info;
  info.offset = world.offset();
  info.driver = "sim";
  const TrialResult r = RunTrial(world.arm(), camera, policy, judge, clock, info, sink, options);
  return Timing(clock, ages, r.loop_scheduling);
}

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

}  // namespace

nlohmann::json BenchLoop(int record_ticks, int trial_steps, const std::string& dir) {
  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<nn::DemoData> demos;
  for (int i = 0; i < 8; ++i) demos.push_back(nn::MakeSyntheticDemo(i, i % 2 ? 0.7 : -0.7, 100, i));
  nn::TrainSet set;
  for (std::size_t i = 0; i < demos.size(); ++i) {
    (i < 6 ? set.train : i == 6 ? set.val : set.test).push_back(&demos[i]);
  }
  ModelRecord model;  // untrained weights: a trial step costs the same
  model.norm = nn::FitNormalisation(set.train, ActionRep::kDelta);
  model.weights = nn::InitParams(nn::NetShape::From(model.hyper), 1);

  db::Store store(dir + "/loop.db");
  const std::string bench_id = RecordBench(store, sim::Bench::FromSeed(sim::kDefaultBenchSeed));
  nlohmann::json out = {{"training_threads", threads},
                        {"record_ticks", record_ticks},
                        {"trial_steps", trial_steps},
                        {"goal", "no late tick and period p99 within 5 ms of 100 ms"},
                        {"load_average_start", LoadAverage()}};
  struct Phase {
    const char* name;
    bool lower_trainer, realtime_loop;
  };
  for (const Phase& ph : {Phase{"before", false, false}, Phase{"trainers_lowered", true, false},
                          Phase{"after", true, true}}) {
    nlohmann::json phase;
    {
      const TrainingLoad load(set, threads, ph.lower_trainer);
      const long warm = load.batches();
      phase["trainer_scheduling"] = load.scheduling();
      phase["record"] = RecordOnWallClock(store, bench_id, record_ticks, ph.realtime_loop);
      phase["trial"] = TrialOnWallClock(model, trial_steps, ph.realtime_loop);
      phase["training_batches"] = load.batches() - warm;  // while the loops ran
    }
    out[ph.name] = phase;
  }
  out["load_average_end"] = LoadAverage();
  return out;
}

}  // namespace bc::app
