// The rig worker's thread and its controls (rig_worker.hpp): the job queue,
// the stop chain and its release, bring-up, the preview between jobs. The
// jobs themselves are in rig_jobs.cpp.
#include "app/console/rig_worker.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "app/console/sim_scene.hpp"
#include "app/services/benches.hpp"
#include "app/services/provenance.hpp"
#include "app/services/recording.hpp"
#include "app/services/trials.hpp"
#include "drivers/sim/expert_teleop.hpp"
#include "drivers/sim/sim_world.hpp"
#include "engine/clock.hpp"
#include "engine/judge.hpp"
#include "engine/safety.hpp"

namespace bc::app::console {

namespace {
bc::Status Refused(StatusCode code, std::string why) {
  return bc::Status::Fault(code, std::move(why));
}
}  // namespace

RigWorker::RigWorker(RigOptions options)
    : hardware_(std::move(options.hardware)),
      store_(options.db_path),
      seed_(options.seed),
      keyboard_(std::move(options.gamepad)) {
  if (hardware_) {
    hw_arm_ = std::make_unique<ArmComponent>(std::move(hardware_->arm));
    if (bc::Status s = hw_arm_->Configure(); !s) status_.fault = s.what();
    current_arm_ = hw_arm_.get();
  } else {
    // The simulator's arm exists from the start: a stop before the first
    // preview tick used to find none and report "the stop FAILED".
    preview_ = PreviewScene(placement_, bench_);
    current_arm_ = &preview_->arm;
  }
  // The gamepad's e-stop button is the console's Space: it latches. A held
  // button is not latched again on every poll.
  keyboard_.set_on_gamepad_estop([this] {
    if (!latched_) EmergencyStop();
  });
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
  return hw_arm_ ? hw_arm_->Describe() : "sim AL5D, wall clock";
}

std::string RigWorker::CameraDescription() const {
  return hardware_ ? hardware_->camera->Describe() : "sim wrist camera 64x64";
}

void RigWorker::SetPlacement(double offset) {
  std::lock_guard lock(mutex_);
  placement_ = offset;
  placement_changed_ = true;
}

void RigWorker::SetBench(const sim::Bench& bench) {
  std::lock_guard lock(mutex_);
  bench_ = bench;
  placement_changed_ = true;  // the preview shows the new bench
}

bc::Status RigWorker::Submit(const Job& job) {
  {
    std::lock_guard lock(mutex_);
    // Only ReleaseStop clears the latch; a job never does.
    if (latched_) return Refused(StatusCode::kEstop, kEstopRefusal);
    if (job_ || status_.job != RigJob::kIdle || status_.awaiting_score) {
      return Refused(StatusCode::kBusy, "the arm is busy");
    }
    job_ = job;
    status_.notice.clear();
  }
  wake_.notify_all();
  return bc::Status::Ok();
}

bc::Status RigWorker::StartRecording(double offset, bool expert) {
  if (expert && hardware_) {
    return Refused(StatusCode::kInactive, "the scripted expert records in the simulator only");
  }
  Job job{expert ? Job::kExpert : Job::kRecord, offset, 0, true, 1, std::nullopt, std::nullopt};
  {
    std::lock_guard lock(mutex_);
    job.bench = bench_;
  }
  return Submit(job);
}

void RigWorker::StopRecording(bool keep, bool rerecord) {
  {
    std::lock_guard lock(mutex_);
    if (status_.job != RigJob::kRecording) return;
    rerecord_ = rerecord;
  }
  keyboard_.Press(keep ? kButtonStop : kButtonDiscard);
}

bc::Status RigWorker::StartTrial(std::int64_t model_id, double offset, bool paced, int count,
                                 std::optional<std::uint64_t> seed) {
  return Submit({Job::kTrial, offset, model_id, paced, std::max(1, count), seed, std::nullopt});
}

void RigWorker::AbortTrial() {
  abort_ = true;
  wake_.notify_all();
}

void RigWorker::ContinueSeries() {
  {
    std::lock_guard lock(mutex_);
    if (!status_.awaiting_placement) return;
    continue_ = true;
  }
  wake_.notify_all();
}

void RigWorker::Score(bool success) {
  {
    std::lock_guard lock(mutex_);
    score_ = success;
  }
  wake_.notify_all();
}

bool RigWorker::NeedsBringUp() const {
  return hardware_ && hardware_->needs_bring_up && hardware_->needs_bring_up();
}

std::string RigWorker::BringUpQuestion() const {
  return "servos off: arm by hand near park (" + (hardware_ ? hardware_->park_text : "") +
         "), area clear? bring servos up one at a time, shoulder last? y/n";
}

bc::Status RigWorker::Home() {
  double offset;
  {
    std::lock_guard lock(mutex_);
    offset = placement_;
    if (!bring_up_confirmed_ && NeedsBringUp()) {
      return Refused(StatusCode::kInactive, "servos off: Home asks first; answer its question y");
    }
  }
  return Submit({Job::kHome, offset, 0, true, 1, std::nullopt, std::nullopt});
}

bc::Status RigWorker::StartReplay(std::int64_t demo_id) {
  if (NeedsBringUp()) {
    return Refused(StatusCode::kInactive, "servos off: h brings the arm up first, then P");
  }
  return Submit({Job::kReplay, 0.0, demo_id, true, 1, std::nullopt, std::nullopt});
}

bc::Status RigWorker::ConfirmBringUp() {
  {
    std::lock_guard lock(mutex_);
    if (latched_) return Refused(StatusCode::kEstop, "E-STOP latched: nothing moves");
    bring_up_confirmed_ = true;
  }
  const bc::Status s = Home();
  if (!s) {
    std::lock_guard lock(mutex_);
    bring_up_confirmed_ = false;
  }
  return s;
}

void RigWorker::EmergencyStop() {
  Joints held{};
  bc::Status stopped = Refused(StatusCode::kEstop, "no arm connected");
  bc::Status read = stopped;
  {
    // Latch first: a job about to engage its arm finds the latch, and the
    // component refuses every Write from here on.
    std::lock_guard arm_lock(arm_mutex_);
    latched_ = true;
    if (current_arm_ != nullptr) {
      stopped = current_arm_->Latch();
      read = current_arm_->Read(held);
    }
  }
  // Nothing queued reaches the arm: the keyboard's backlog is dropped, a demo
  // ends through the teleop's e-stop button (cut short after an emergency
  // stop), a trial or homing through the abort flag.
  keyboard_.Reset();
  keyboard_.Press(kButtonEStop);
  estop_ = true;
  abort_ = true;
  {
    std::lock_guard lock(mutex_);
    status_.estopped = true;
    ++status_.stops;
    rerecord_ = false;
    bring_up_confirmed_ = false;
    status_.held_ok = stopped.ok() && read.ok();
    status_.stop_failed = !stopped.ok();
    status_.held = held;
    status_.estop_fault = !stopped ? stopped.what() : !read ? read.what() : std::string();
    if (read) {
      status_.joints = held;
      status_.joints_ok = true;
    }
  }
  wake_.notify_all();
}

void RigWorker::SetFaultLocked(const bc::Status& s) {
  status_.fault = s.what();
  status_.fault_is_stop =
      s.code() == StatusCode::kEstop && status_.estopped && !status_.stop_failed;
}

bc::Status RigWorker::ReleaseStop() {
  {
    std::lock_guard lock(mutex_);
    if (!latched_) return bc::Status::Ok();
    if (job_ || status_.job != RigJob::kIdle) {
      return Refused(StatusCode::kBusy, "the stopped job is still ending; try again");
    }
    // A scene rebuild would move the sim arm back to the start pose: releasing
    // never moves the arm, so a placement chosen under the stop waits for Home.
    placement_changed_ = false;
    status_.estopped = false;
    status_.held_ok = false;
    status_.stop_failed = false;
    status_.estop_fault.clear();
    // A job's fault that only says the stop ended it goes with the stop.
    if (status_.fault_is_stop) status_.fault.clear();
    status_.fault_is_stop = false;
  }
  keyboard_.Reset();  // the e-stop button and anything pressed under the stop
  std::lock_guard arm_lock(arm_mutex_);
  latched_ = false;
  if (hw_arm_) hw_arm_->Release();
  if (current_arm_ != nullptr) current_arm_->Release();
  return bc::Status::Ok();
}

bc::Status RigWorker::Engage(ArmComponent& arm) {
  bc::Status s;
  {
    std::lock_guard lock(arm_mutex_);
    if (latched_) return Refused(StatusCode::kEstop, kEstopRefusal);
    s = arm.Activate();
    if (s) current_arm_ = &arm;
  }
  if (!s) {
    std::lock_guard lock(mutex_);
    SetFaultLocked(s);
  }
  return s;
}

void RigWorker::EndSimJob(std::unique_ptr<SimScene> scene) {
  scene->arm.Deactivate();
  // The job's scene is the preview from now on, whether the job ended or was
  // stopped: the pose shown (Station's joints, the live view) is where this
  // job left the arm, as a real arm stays. Keeping an older scene (one only
  // replaced under a stop) showed a stopped trial's pose through every later
  // trial until Home rebuilt the scene.
  std::lock_guard lock(arm_mutex_);
  preview_ = std::move(scene);
  current_arm_ = &preview_->arm;
}

std::unique_ptr<RigWorker::SimScene> RigWorker::PreviewScene(double offset,
                                                             const sim::Bench& bench) const {
  return std::make_unique<SimScene>(offset, DeriveSeed(seed_, 0xfeedull),
                                    std::make_unique<WallClock>(), bench);
}

void RigWorker::SetArm(ArmComponent* arm) {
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
      if (job_ && latched_) job_.reset();  // queued before the stop: it never starts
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
    keyboard_.PollGamepad();
    if (hardware_->place_scene) {  // a rehearsal: the preview's plant where the next demo's goes
      bool moved = false;
      double offset = 0.0;
      sim::Bench bench;
      {
        std::lock_guard lock(mutex_);
        std::swap(moved, placement_changed_);
        offset = placement_;
        bench = bench_;
      }
      if (moved) hardware_->place_scene(offset, seed_, bench);
    }
    bc::Status read = hw_arm_->Read(joints);
    // A dropped arm is recovered while idle, once a second: the next connect
    // brings it back without restarting the station (the latch, if any, stays).
    const auto now = std::chrono::steady_clock::now();
    if (hw_arm_->state() == ArmState::kFailed && now - last_reconnect_ >= std::chrono::seconds(1)) {
      last_reconnect_ = now;
      if (hw_arm_->Recover()) read = hw_arm_->Read(joints);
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
  sim::Bench bench;
  {
    std::lock_guard lock(mutex_);
    // A fresh scene puts the sim arm back at the start pose: not under a stop.
    rebuild = preview_ == nullptr || (placement_changed_ && !latched_);
    if (rebuild) placement_changed_ = false;
    offset = placement_;
    bench = bench_;
  }
  if (rebuild) {
    // The new scene is built first and swapped in under the arm's lock: a
    // stop always finds an arm to latch. (Unhooking the old one first left a
    // window, the scene's construction, in which a stop found no arm and
    // reported "the stop FAILED (no arm connected)".)
    auto scene = PreviewScene(offset, bench);
    std::unique_ptr<SimScene> old;
    {
      std::lock_guard lock(arm_mutex_);
      if (latched_) scene->arm.Latch();
      old = std::exchange(preview_, std::move(scene));
      current_arm_ = &preview_->arm;
    }
  }
  preview_->arm.Read(joints);
  preview_->world.camera().Grab(frame);
  Publish(&frame, &joints);
  keyboard_.PollGamepad();
}

void RigWorker::RunJob(const Job& job) {
  stop_ = false;
  abort_ = false;
  estop_ = false;
  {
    std::lock_guard lock(mutex_);
    status_.ticks = 0;
    status_.closures = 0;
    status_.centred_closures = -1;
    status_.job = job.kind == Job::kTrial ? RigJob::kTrial : RigJob::kRecording;
    if (job.kind == Job::kHome) status_.job = RigJob::kIdle;
    if (job.kind == Job::kReplay) status_.job = RigJob::kReplay;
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
        Series(job);
        break;
      case Job::kHome:
        HomeArm();
        break;
      case Job::kReplay:
        Replay(job);
        break;
    }
  } catch (const std::exception& e) {
    std::lock_guard lock(mutex_);
    status_.fault = e.what();
  }
  if (hw_arm_) {
    hw_arm_->Deactivate();
    SetArm(hw_arm_.get());
  } else if (preview_) {
    SetArm(&preview_->arm);
  }
}

}  // namespace bc::app::console
