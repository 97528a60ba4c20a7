#include "app/console/rig_worker.hpp"

#include "app/cli.hpp"
#include "app/services.hpp"
#include "drivers/sim/expert_teleop.hpp"
#include "drivers/sim/sim_world.hpp"
#include "engine/clock.hpp"
#include "engine/judge.hpp"
#include "engine/safety.hpp"

namespace bc::app::console {

/// A simulated episode on the wall clock (the operator drives it in real
/// time). The clock is declared first: the world keeps a reference to it.
struct RigWorker::SimScene {
  SimScene(double offset, std::uint64_t seed) : world(offset, seed, clock) {}
  WallClock clock;
  sim::SimWorld world;
};

RigWorker::RigWorker(RigOptions options)
    : hardware_(std::move(options.hardware)),
      store_(options.db_path),
      seed_(options.seed),
      keyboard_(std::move(options.gamepad)) {
  if (hardware_) current_arm_ = hardware_->arm.get();
  thread_ = std::thread([this] { Run(); });
}

RigWorker::~RigWorker() { Shutdown(); }

void RigWorker::Shutdown() {
  quit_ = true;
  stop_ = true;
  abort_ = true;
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

RigStatus RigWorker::Status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

bool RigWorker::CopyFrame(Frame& out, std::uint64_t& version) const {
  std::lock_guard lock(mutex_);
  if (!have_frame_) return false;
  out = frame_;
  version = status_.frame_version;
  return true;
}

std::string RigWorker::ArmDescription() const {
  return hardware_ ? hardware_->arm->Describe() : "sim AL5D, wall clock";
}

std::string RigWorker::CameraDescription() const {
  return hardware_ ? hardware_->camera->Describe() : "sim wrist camera 64x64";
}

void RigWorker::SetPlacement(double offset) {
  std::lock_guard lock(mutex_);
  placement_ = offset;
  placement_changed_ = true;
}

bool RigWorker::Submit(const Job& job) {
  {
    std::lock_guard lock(mutex_);
    if (job_ || status_.job != RigJob::kIdle || status_.awaiting_score) return false;
    job_ = job;
    status_.estopped = false;
    status_.notice.clear();
  }
  wake_.notify_all();
  return true;
}

bool RigWorker::StartRecording(double offset, bool expert) {
  if (expert && hardware_) return false;
  return Submit({expert ? Job::kExpert : Job::kRecord, offset, 0, true});
}

void RigWorker::StopRecording(bool keep, bool rerecord) {
  {
    std::lock_guard lock(mutex_);
    if (status_.job != RigJob::kRecording) return;
    rerecord_ = rerecord;
  }
  keyboard_.Press(keep ? kButtonStop : kButtonDiscard);
}

bool RigWorker::StartTrial(std::int64_t model_id, double offset, bool paced) {
  return Submit({Job::kTrial, offset, model_id, paced});
}

void RigWorker::AbortTrial() {
  abort_ = true;
  wake_.notify_all();
}

void RigWorker::Score(bool success) {
  {
    std::lock_guard lock(mutex_);
    score_ = success;
  }
  wake_.notify_all();
}

bool RigWorker::Home() { return Submit({Job::kHome, placement_, 0, true}); }

void RigWorker::EmergencyStop() {
  {
    std::lock_guard arm_lock(arm_mutex_);
    if (current_arm_ != nullptr) current_arm_->EmergencyStop();
  }
  // The loops then end: a demo through the teleop's e-stop button (cut short
  // after an emergency stop), a trial through its abort flag.
  keyboard_.Halt();
  keyboard_.Press(kButtonEStop);
  abort_ = true;
  {
    std::lock_guard lock(mutex_);
    status_.estopped = true;
    rerecord_ = false;
  }
  wake_.notify_all();
}

void RigWorker::SetArm(Arm* arm) {
  std::lock_guard lock(arm_mutex_);
  current_arm_ = arm;
}

std::uint64_t RigWorker::NextSeed() { return DeriveSeed(seed_, seed_index_++); }

void RigWorker::Publish(const Frame* frame, const Joints* joints) {
  std::lock_guard lock(mutex_);
  if (frame != nullptr) {
    frame_ = *frame;
    have_frame_ = true;
    ++status_.frame_version;
  }
  status_.joints_ok = joints != nullptr;
  if (joints != nullptr) status_.joints = *joints;
}

void RigWorker::Run() {
  auto next = std::chrono::steady_clock::now();
  while (!quit_) {
    std::optional<Job> job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait_until(lock, next, [&] { return quit_.load() || job_.has_value(); });
      if (quit_) break;
      job = job_;
    }
    if (job) {
      RunJob(*job);
      std::lock_guard lock(mutex_);
      job_.reset();
      status_.job = RigJob::kIdle;
      if (rerecord_ && job->kind == Job::kRecord && !quit_) {
        rerecord_ = false;
        job_ = job;  // discard-and-re-record: the next demo starts right away
      }
      continue;
    }
    PreviewTick();
    next += std::chrono::milliseconds(kTickMs);
    const auto now = std::chrono::steady_clock::now();
    if (next < now) next = now;
  }
  SetArm(nullptr);
}

void RigWorker::PreviewTick() {
  Frame frame;
  Joints joints{};
  if (hardware_) {
    bc::Status read = hardware_->arm->Read(joints);
    // A dropped arm is reconnected while idle, once a second: the next
    // connect recovers without restarting the station.
    const auto now = std::chrono::steady_clock::now();
    if (!read && hardware_->reconnect && now - last_reconnect_ >= std::chrono::seconds(1)) {
      last_reconnect_ = now;
      if (hardware_->reconnect()) read = hardware_->arm->Read(joints);
    }
    const bc::Status grab = hardware_->camera->Grab(frame);
    Publish(grab ? &frame : nullptr, read ? &joints : nullptr);
    if (!read || !grab) {
      std::lock_guard lock(mutex_);
      status_.fault = !read ? read.what() : grab.what();
    }
    return;
  }
  bool rebuild;
  double offset;
  {
    std::lock_guard lock(mutex_);
    rebuild = placement_changed_ || preview_ == nullptr;
    placement_changed_ = false;
    offset = placement_;
  }
  if (rebuild) {
    SetArm(nullptr);
    preview_ = std::make_unique<SimScene>(offset, DeriveSeed(seed_, 0xfeedull));
    SetArm(&preview_->world.arm());
  }
  preview_->world.arm().Read(joints);
  preview_->world.camera().Grab(frame);
  Publish(&frame, &joints);
}

void RigWorker::RunJob(const Job& job) {
  stop_ = false;
  abort_ = false;
  {
    std::lock_guard lock(mutex_);
    status_.ticks = 0;
    status_.closures = 0;
    status_.job = job.kind == Job::kTrial ? RigJob::kTrial : RigJob::kRecording;
    if (job.kind == Job::kHome) status_.job = RigJob::kIdle;
  }
  try {
    switch (job.kind) {
      case Job::kRecord:
        Record(job);
        break;
      case Job::kExpert:
        Expert(job);
        break;
      case Job::kTrial:
        Trial(job);
        break;
      case Job::kHome:
        HomeArm();
        break;
    }
  } catch (const std::exception& e) {
    std::lock_guard lock(mutex_);
    status_.fault = e.what();
  }
  if (hardware_) {
    SetArm(hardware_->arm.get());
  } else if (preview_) {
    SetArm(&preview_->world.arm());
  }
}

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
  options.on_tick = [this](const FrameRecord& f) {
    Publish(&f.frame, &f.joints);
    std::lock_guard lock(mutex_);
    status_.ticks = f.index + 1;
  };
  RecordResult r;
  std::unique_ptr<SimScene> scene;
  if (hardware_) {
    DemoInfo info = BaseDemo(job.offset, hardware_->driver);
    info.config = hardware_->config;
    info.notes = keyboard_.Describe();
    WallClock clock;
    r = RecordDemoToStore(store_, *hardware_->arm, *hardware_->camera, keyboard_, clock, info,
                          options, &stop_);
  } else {
    const std::uint64_t seed = NextSeed();
    SetArm(nullptr);
    scene = std::make_unique<SimScene>(job.offset, seed);
    SetArm(&scene->world.arm());
    DemoInfo info = BaseDemo(job.offset, "sim");
    info.seed = seed;
    info.config = scene->world.ConfigJson();
    info.notes = keyboard_.Describe();
    r = RecordDemoToStore(store_, scene->world.arm(), scene->world.camera(), keyboard_,
                          scene->clock, info, options, &stop_);
    SetArm(nullptr);
  }
  std::lock_guard lock(mutex_);
  status_.last_demo = r.info;
  status_.last_demo_end = std::chrono::steady_clock::now();
  if (!r.status) status_.fault = r.status.what();
  ++status_.store_version;
}

void RigWorker::Expert(const Job& job) {
  const std::uint64_t seed = NextSeed();
  VirtualClock clock;
  sim::SimWorld world(job.offset, seed, clock);
  sim::ExpertTeleop expert(world, seed);
  DemoInfo info = BaseDemo(job.offset, "sim");
  info.operator_name = "expert-sim";
  info.seed = seed;
  info.config = world.ConfigJson();
  info.notes = expert.Describe();
  RecordOptions options;
  options.on_tick = [this](const FrameRecord& f) {
    Publish(&f.frame, &f.joints);
    std::lock_guard lock(mutex_);
    status_.ticks = f.index + 1;
  };
  SetArm(&world.arm());
  const RecordResult r =
      RecordDemoToStore(store_, world.arm(), world.camera(), expert, clock, info, options, &stop_);
  SetArm(nullptr);
  std::lock_guard lock(mutex_);
  status_.last_demo = r.info;
  status_.last_demo_end = std::chrono::steady_clock::now();
  ++status_.store_version;
}

void RigWorker::Trial(const Job& job) {
  const ModelRecord model = store_.GetModel(job.model_id);
  TrialOptions options;
  const auto start = std::chrono::steady_clock::now();
  {
    std::lock_guard lock(mutex_);
    status_.trial_steps = options.steps;
  }
  options.on_step = [&](const TrialStep& step, const Frame& frame, int closures) {
    Publish(&frame, &step.joints);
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
  if (hardware_) {
    OperatorJudge judge([this] {
      std::unique_lock lock(mutex_);
      status_.awaiting_score = true;
      score_.reset();
      wake_.wait(lock, [&] { return score_.has_value() || quit_.load(); });
      status_.awaiting_score = false;
      return score_.value_or(false);
    });
    TrialInfo info;
    info.offset = job.offset;
    info.placement = PlacementLabel(job.offset);
    info.driver = hardware_->driver;
    info.notes = hardware_->config;  // which calibration (hash) drove the arm
    WallClock clock;
    r = RunTrialAndStore(store_, model, *hardware_->arm, *hardware_->camera, clock, judge, info,
                         options, &abort_);
  } else {
    SimTrialRequest req;
    req.model_id = job.model_id;
    req.offset = job.offset;
    req.seed = NextSeed();
    req.options = options;
    r = RunSimTrialAndStore(store_, model, req, &abort_);
  }
  std::lock_guard lock(mutex_);
  status_.last_trial = r.info;
  if (!r.status) status_.fault = r.status.what();
  ++status_.store_version;
}

void RigWorker::HomeArm() {
  if (!hardware_) {
    std::lock_guard lock(mutex_);
    placement_changed_ = true;  // a fresh scene: the sim arm is back at its start pose
    return;
  }
  Arm& arm = *hardware_->arm;
  WallClock clock;
  for (int tick = 0; tick < 60 && !abort_; ++tick) {
    clock.WaitNextTick();
    Joints now{};
    if (!arm.Read(now)) now = sim::kStartPose;  // never driven yet: the first move sets it
    const Joints next = SafetyClamp(sim::kStartPose, now, arm.Limits());
    const bc::Status w = arm.Write(next);
    if (!w) {
      arm.EmergencyStop();
      std::lock_guard lock(mutex_);
      status_.fault = w.what();
      return;
    }
    Publish(nullptr, &next);
    if (next == sim::kStartPose) return;
  }
}

}  // namespace bc::app::console
